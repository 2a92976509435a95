// The legged_feet running cost (dynamics/legged/plugin/legged_terms.cpp) as the gait schedule
// writes it for the full kinematics: its residuals are the feet's horizontal offsets from
// their targets, the feet where MuJoCo puts them at the same configuration; its derivatives
// agree with central differences; a mismatch of feet and targets and the rigid body are
// refused at their place.
#include <gtest/gtest.h>

#include <algorithm>
#include <mujoco/mujoco.h>

#include <cmath>
#include <random>

#include "galileo/core/error.hpp"
#include "galileo/core/manifold.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

const char* kFeet[] = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};

std::string schedule(const std::string& type, const std::string& weights) {
  return "schedule:\n  type: gait\n  gait: trot\n  settle: 0\n  weights: " + weights +
         "\n  dynamics:\n    type: " + type +
         "\n    model: " + testing::SourcePath("models/go1/go1.xml") +
         "\n    feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
         " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]\n";
}

TEST(LeggedFeet, ResidualsAreTheFeetsOffsetsWhereMujocoPutsThem) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(schedule("centroidal", "{feet: 4}"), host);
  const Phase& ph = pf.problem.phases.front();
  ASSERT_EQ(ph.running_costs.size(), 2u);
  const RunningCost& cost = *ph.running_costs[1].term;
  ASSERT_EQ(cost.num_residuals(), 8);

  char err[1000];
  mjModel* m =
      mj_loadXML(testing::SourcePath("models/go1/go1.xml").c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);
  mjData* dh = mj_makeData(m);  // at home
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> joint(-0.3, 0.3), unit(-1.0, 1.0);
  const std::vector<double> home = pf.problem.fixed_states.front().value;  // the state at home
  const std::vector<double> u(ph.dynamics->nu(), 0.0);
  std::vector<double> r_home(8);
  cost.residuals(0.0, home.data(), u.data(), r_home.data());  // sqrt(w) (p_home - target)
  std::copy(home.begin() + 6, home.begin() + 6 + m->nq, dh->qpos);
  mj_kinematics(m, dh);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> x = home;
    for (int j = 0; j < m->nq - 7; ++j) x[13 + j] += joint(rng);
    for (int i = 6; i < 9; ++i) x[i] += 0.1 * unit(rng);
    std::copy(x.begin() + 6, x.begin() + 6 + m->nq, d->qpos);
    mj_kinematics(m, d);
    std::vector<double> r(8);
    cost.residuals(0.0, x.data(), u.data(), r.data());
    // The residuals' change from home is sqrt(w) = 2 times the feet's horizontal
    // displacement in MuJoCo.
    for (int f = 0; f < 4; ++f) {
      const int site = mj_name2id(m, mjOBJ_SITE, kFeet[f]);
      for (int a = 0; a < 2; ++a)
        EXPECT_NEAR(r[2 * f + a] - r_home[2 * f + a],
                    2.0 * (d->site_xpos[3 * site + a] - dh->site_xpos[3 * site + a]), 1e-9)
            << "foot " << f << " axis " << a;
    }
    // The cost is half the residuals' squared norm; its derivative along a random direction
    // agrees with a central difference.
    double half = 0.0;
    for (double v : r) half += 0.5 * v * v;
    EXPECT_NEAR(cost.evaluate(0.0, x.data(), u.data()), half, 1e-12);
    std::vector<double> dir(x.size(), 0.0);
    for (int j = 13; j < static_cast<int>(x.size()); ++j) dir[j] = unit(rng);
    std::vector<Jet1> xj(x.size()), uj(u.size());
    for (std::size_t i = 0; i < x.size(); ++i) xj[i] = Jet1(x[i]), xj[i].v[0] = dir[i];
    for (std::size_t i = 0; i < u.size(); ++i) uj[i] = Jet1(u[i]);
    const Jet1 L = cost.evaluate(0.0, xj.data(), uj.data());
    const double h = 1e-6;
    std::vector<double> xp = x, xm = x;
    for (std::size_t i = 0; i < x.size(); ++i) xp[i] += h * dir[i], xm[i] -= h * dir[i];
    const double fd =
        (cost.evaluate(0.0, xp.data(), u.data()) - cost.evaluate(0.0, xm.data(), u.data())) /
        (2 * h);
    EXPECT_NEAR(L.v[0], fd, 1e-6 * (1.0 + std::fabs(fd))) << "trial " << trial;
  }
  mj_deleteData(dh);
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST(LeggedFeet, IsRefusedWhereItCannotApply) {
  PluginHost host;
  const auto error_of = [&](const std::string& text) {
    try {
      testing::LoadProblem(text, host);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string model = testing::SourcePath("models/go1/go1.xml");
  const std::string dyn =
      "{type: centroidal, model: " + model + ", feet: [{site: FR_foot, radius: 0.023}]}";
  const std::string head = "phases:\n  - dynamics: " + dyn + "\n    running_cost: ";
  std::string e =
      error_of(head + "{type: legged_feet, feet: [FR_foot], targets: [[0, 0], [1, 1]]}\n");
  EXPECT_NE(e.find("one target [x, y] per foot: 1 feet, 2 targets"), std::string::npos) << e;
  e = error_of(head + "{type: legged_feet, feet: [FR_foot], targets: [[0, 0]], weight: -1}\n");
  EXPECT_NE(e.find("must not be negative"), std::string::npos) << e;
  e = error_of("phases:\n  - dynamics: {type: single_rigid_body, model: " + model +
               ", feet: [{site: FR_foot, radius: 0.023}]}\n    running_cost: {type: legged_feet, "
               "feet: [FR_foot], "
               "targets: [[0, 0]]}\n");
  EXPECT_NE(e.find("legged_feet needs the phase's dynamics to be 'centroidal'"), std::string::npos)
      << e;
  // Written by the gait schedule only when the feet weigh something.
  const ProblemFile plain = testing::LoadProblem(schedule("centroidal", "{joints: 1}"), host);
  EXPECT_EQ(plain.problem.phases.front().running_costs.size(), 1u);
}

// Each legged_contact row says what it constrains, on both models: a trot's phases lay out
// a stance foot's velocity and friction rows and a swing foot's clearance row.
TEST(LeggedContact, NamesEveryRowByItsFootAndQuantity) {
  PluginHost host;
  for (const char* model : {"centroidal", "single_rigid_body"}) {
    SCOPED_TRACE(model);
    const ProblemFile pf = testing::LoadProblem(schedule(model, "{}"), host);
    ASSERT_GE(pf.problem.phases.size(), 2u);
    for (const Phase& ph : pf.problem.phases) {
      ASSERT_EQ(ph.path_constraints.size(), 1u);
      const PathConstraint& c = *ph.path_constraints[0].term;
      const std::vector<std::string> names = c.row_names();
      ASSERT_EQ(static_cast<int>(names.size()), c.size());
      for (const std::string& n : names)
        EXPECT_TRUE(n.rfind("FR_foot ", 0) == 0 || n.rfind("FL_foot ", 0) == 0 ||
                    n.rfind("RR_foot ", 0) == 0 || n.rfind("RL_foot ", 0) == 0)
            << n;
    }
    // The first trot phase: FL and RR in stance, FR and RL in swing.
    const std::vector<std::string> first =
        pf.problem.phases[0].path_constraints[0].term->row_names();
    auto has = [&](const std::string& n) {
      return std::find(first.begin(), first.end(), n) != first.end();
    };
    EXPECT_TRUE(has("FR_foot height above the swing profile (m)"));
    EXPECT_TRUE(has("FL_foot friction +x (N)") || has("FL_foot friction cone (N)"));
    EXPECT_EQ(has("FL_foot velocity x (m/s)"), std::string(model) == "centroidal");
  }
}

}  // namespace
}  // namespace galileo
