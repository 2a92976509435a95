// The receding-horizon MPC on the Go1's single rigid body: it replans from a disturbed
// state, a warm start from its own plan costs fewer iterations than a cold one and agrees
// with it where they overlap (with Ipopt the last multipliers save more), a trot plan lifts
// its swing feet and keeps a swing's region (also on the full kinematics), and a failed
// update keeps the last good plan and is counted; the real-time iteration's preparation and
// feedback; a measured joint beyond its limit on the full kinematics.
#include "galileo/mpc/mpc.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <map>
#include <memory>

#include "testing/testing.hpp"

namespace galileo::mpc {
namespace {

Mpc::Options go1_options(std::vector<std::vector<std::string>> gait) {
  Mpc::Options o;
  o.dynamics = Config::from_yaml_string(
      "{type: single_rigid_body, model: " + testing::SourcePath("models/go1/go1.xml") +
      ", feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
      " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]}");
  o.gait = std::move(gait);
  o.phase_duration = 0.3;
  o.horizon_phases = 2;
  o.solver.tolerance = 1e-6;
  o.solver.constraint_tolerance = 1e-6;
  o.solver.max_iterations = 200;
  return o;
}

const std::vector<std::vector<std::string>> kStand = {{"FR_foot", "FL_foot", "RR_foot", "RL_foot"}};
const std::vector<std::vector<std::string>> kTrot = {{"FL_foot", "RR_foot"},
                                                     {"FR_foot", "RL_foot"}};

// The rigid body's state at the Go1's home pose (from a one-phase stand the MPC plans).
std::vector<double> home_state(PluginHost& host) {
  const ProblemFile pf = testing::LoadProblem(
      "schedule: {type: gait, gait: stand, settle: 0, dynamics: {type: single_rigid_body, model: " +
          testing::SourcePath("models/go1/go1.xml") +
          ", feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
          " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]}}\n",
      host);
  return pf.problem.fixed_states.front().value;
}

TEST(Mpc, ReplansFromADisturbedStateAndWarmStartsFromItsPlan) {
  PluginHost host;
  std::vector<double> x = home_state(host);
  x[8] -= 0.02;        // 2 cm low
  x[1] = 12.74 * 0.1;  // drifting sideways at 0.1 m/s
  Mpc mpc(host, go1_options(kStand));
  const Mpc::Summary cold = mpc.update(0.0, x, {});
  ASSERT_TRUE(cold.used) << cold.solver.message;
  std::vector<double> xp, up;
  std::vector<bool> stance;
  ASSERT_TRUE(mpc.sample(0.5, &xp, &up, &stance));
  const double z_home = home_state(host)[8];
  EXPECT_NEAR(xp[8], z_home, 5e-3) << "the plan does not recover the height";
  EXPECT_LT(std::fabs(xp[1]), 0.05 * 12.74) << "the plan does not stop the drift";
  // Perfect tracking: 50 ms later the state is the plan's; replanning from there, warm.
  std::vector<double> x1, u1;
  ASSERT_TRUE(mpc.sample(0.05, &x1, &u1, &stance));
  std::vector<double> before;
  ASSERT_TRUE(mpc.sample(0.3, &before, &up, &stance));
  const Mpc::Summary warm = mpc.update(0.05, x1, {});
  ASSERT_TRUE(warm.used) << warm.solver.message;
  EXPECT_LT(warm.solver.iterations, cold.solver.iterations);
  std::vector<double> after;
  ASSERT_TRUE(mpc.sample(0.3, &after, &up, &stance));
  for (int i = 6; i < 9; ++i) EXPECT_NEAR(after[i], before[i], 2e-3) << "CoM coordinate " << i;
  std::printf("cold %d iterations %.0f ms (build %.0f ms), warm %d iterations %.0f ms\n",
              cold.solver.iterations, 1e3 * cold.solver.wall_time_s, 1e3 * cold.build_s,
              warm.solver.iterations, 1e3 * warm.solver.wall_time_s);
}

TEST(Mpc, ATrotPlanLiftsItsSwingFeetAndHoldsItsStanceFeet) {
  PluginHost host;
  Mpc mpc(host, go1_options(kTrot));
  const std::vector<double> x = home_state(host);
  const Mpc::Summary s = mpc.update(0.0, x, {0.2, 0.0, 0.0});
  ASSERT_TRUE(s.used) << s.solver.message;
  std::vector<double> xm, um;
  std::vector<bool> stance;
  ASSERT_TRUE(mpc.sample(0.15, &xm, &um, &stance));  // mid-phase of the first pair
  EXPECT_EQ(stance, (std::vector<bool>{false, true, true, false}));
  for (int f : {0, 3}) EXPECT_GT(xm[15 + 3 * f] - 0.023, 0.02) << "swing foot " << f;
  for (int f : {1, 2}) {
    EXPECT_NEAR(xm[13 + 3 * f], x[13 + 3 * f], 1e-6) << "stance foot " << f;
    EXPECT_NEAR(xm[15 + 3 * f], x[15 + 3 * f], 1e-6) << "stance foot " << f;
  }
  std::vector<double> xe;
  ASSERT_TRUE(mpc.sample(0.6, &xe, &um, &stance));
  EXPECT_GT(xe[0] / 12.74, 0.1) << "not moving forward at the commanded 0.2 m/s";
}

// At a phase boundary a plan is the next phase's, and its left limit the ending phase's: the
// forces of that phase's stance. The warm start of the next update takes each phase's end
// from the left limit; from the next phase's (stance feet unloaded) each real-time QP had to
// load them again, in 8 interior-point iterations instead of 5.
TEST(Mpc, APlanAtAPhaseBoundaryIsTheNextPhaseAndItsLeftLimitTheLast) {
  PluginHost host;
  Mpc mpc(host, go1_options(kTrot));
  ASSERT_TRUE(mpc.update(0.0, home_state(host), {0.2, 0.0, 0.0}).used);
  const double boundary = mpc.plan().phase_start[1];
  std::vector<double> x, u, x_left, u_left;
  std::vector<bool> stance, stance_left;
  ASSERT_TRUE(Mpc::sample(mpc.plan(), boundary, &x, &u, &stance));
  ASSERT_TRUE(Mpc::sample(mpc.plan(), boundary, &x_left, &u_left, &stance_left, true));
  EXPECT_EQ(stance_left, (std::vector<bool>{false, true, true, false}));
  EXPECT_EQ(stance, (std::vector<bool>{true, false, false, true}));
  // Forces first (3 per foot): the ending phase's stance feet carry the body at its end.
  for (int f = 0; f < 4; ++f) {
    if (stance_left[f])
      EXPECT_GT(u_left[3 * f + 2], 20.0) << "foot " << f;
    else
      EXPECT_EQ(u_left[3 * f + 2], 0.0) << "foot " << f;
    if (stance[f])
      EXPECT_GT(u[3 * f + 2], 20.0) << "foot " << f;
    else
      EXPECT_EQ(u[3 * f + 2], 0.0) << "foot " << f;
  }
}

TEST(Mpc, ChangesTheGaitAtTheNextPhaseBoundary) {
  PluginHost host;
  Mpc::Options o = go1_options(kTrot);
  o.horizon_phases = 4;
  Mpc mpc(host, std::move(o));
  // Asked at 0.35 s, inside the trot's second phase: the stand (0.5 s phases) starts at 0.6 s.
  mpc.set_gait(0.35, kStand, 0.5);
  const std::vector<bool> fl_rr = {false, true, true, false}, fr_rl = {true, false, false, true},
                          all = {true, true, true, true};
  Mpc::Plan p = mpc.horizon(0.4);
  ASSERT_EQ(p.phase_start.size(), 5u);
  const std::vector<double> starts = {0.4, 0.6, 1.1, 1.6, 2.1};
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(p.phase_start[k], starts[k], 1e-12) << k;
  EXPECT_EQ(p.stance[0], fr_rl);
  for (int k = 1; k < 4; ++k) EXPECT_EQ(p.stance[k], all) << k;
  // Phases are numbered by the gait clock (0.3 s trot phases 0 and 1 before 0.6 s): the
  // problem's phase names, which keep the same phase's name from one horizon to the next.
  EXPECT_EQ(p.first_number, 1);
  EXPECT_EQ(mpc.horizon(0.7).first_number, 2);
  EXPECT_EQ(mpc.horizon(1.15).first_number, 3);
  // Before the change: trot phases up to 0.6 s, then the stand.
  p = mpc.horizon(0.1);
  EXPECT_EQ(p.stance[0], fl_rr);
  EXPECT_EQ(p.stance[1], fr_rl);
  EXPECT_EQ(p.stance[2], all);
  EXPECT_NEAR(p.phase_start[3], 1.1, 1e-12);
  // A later change replaces the earlier one; a change on a boundary starts there.
  mpc.set_gait(0.3, kTrot, 0.25);
  p = mpc.horizon(0.3);
  EXPECT_EQ(p.stance[0], fl_rr);
  EXPECT_NEAR(p.phase_start[1], 0.55, 1e-12);
  EXPECT_THROW(mpc.set_gait(1.0, {{"FR_foot", "FL_fot"}}, 0.3), Error);
  EXPECT_THROW(mpc.set_gait(1.0, kStand, 0.0), Error);
}

// Keeps the initial point of each solve and returns it as the solution: the plan is then
// the guess the MPC wrote.
class GuessBackend final : public NlpBackend {
 public:
  std::string name() const override { return "guess"; }
  bool validate(const SolverOptions&, std::string*) const override { return true; }
  SolverSummary solve(Nlp& nlp, const SolverOptions&, NlpSolution* solution) override {
    const int n = nlp.num_variables(), m = nlp.num_constraints();
    solution->x.resize(n);
    nlp.initial_point(solution->x.data());
    solution->constraint_multipliers.assign(m, 0.0);
    solution->lower_bound_multipliers.assign(n, 0.0);
    solution->upper_bound_multipliers.assign(n, 0.0);
    guess.clear();
    for (int i = 0; i < n; ++i) guess[nlp.variable_name(i)] = solution->x[i];
    SolverSummary s;
    s.backend = name();
    s.status = SolverStatus::kSuccess;
    return s;
  }
  std::map<std::string, double> guess;  // by variable name
};

// The guess of an update: the last plan where it reaches, and where it does not (the phase a
// switch appends) the gait schedule's nominal one, as a first update's, whose guess is all
// nominal. (The plan's end state held over that phase took the trot 10-12 interior-point
// iterations at each switch instead of 5.)
TEST(Mpc, ThePhaseASwitchAppendsKeepsTheNominalGuess) {
  PluginHost host;
  const std::vector<double> x = home_state(host);
  const Mpc::Command walk{0.3, 0.0, 0.0};
  auto guess_at = [&](Mpc& mpc, double t) {
    const Mpc::Summary s = mpc.update(t, x, walk);
    EXPECT_TRUE(s.used) << s.solver.message;
    return static_cast<GuessBackend&>(*mpc.options().backend_instance).guess;
  };
  auto options = [] {
    Mpc::Options o = go1_options(kTrot);
    o.backend_instance = std::make_shared<GuessBackend>();
    return o;
  };
  Mpc shifted(host, options()), fresh(host, options());
  guess_at(shifted, 0.0);  // plans phases 0 and 1, up to 0.6 s
  // At 0.31 s: phase 1's remainder, which the plan reaches, and phase 2 (0.6-0.9 s), which it
  // does not.
  const std::map<std::string, double> a = guess_at(shifted, 0.31), b = guess_at(fresh, 0.31);
  ASSERT_EQ(a.size(), b.size());
  int appended = 0, kept_differ = 0;
  for (const auto& [name, value] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    if (name.rfind("phase 'phase2'", 0) == 0) {
      ++appended;
      EXPECT_NEAR(value, b.at(name), 1e-9) << name;
    } else {
      kept_differ += std::fabs(value - b.at(name)) > 1e-6;
    }
  }
  EXPECT_GT(appended, 0);
  // Phase 1 samples the first plan, which moved on from the state of 0.31 s.
  EXPECT_GT(kept_differ, 0);
}

// A swing keeps the region its plan aimed it at. The first plan lands the front right foot
// on a raised region ahead; the robot then measured 6 cm behind that plan would, from its
// nominal path alone, be re-aimed at the lower region mid-swing. The next plan lands it on
// the raised one still, where the first did. On the full kinematics too, whose feet MuJoCo's
// kinematics places (Options::feet_positions).
void swing_keeps_its_region(bool full_kinematics) {
  PluginHost host;
  Mpc::Options o = go1_options(kTrot);
  const std::string model_path = testing::SourcePath("models/go1/go1.xml");
  char err[1000];
  mjModel* m = mj_loadXML(model_path.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);
  const int fr = mj_name2id(m, mjOBJ_SITE, "FR_foot");
  std::vector<double> x0 = home_state(host);
  if (full_kinematics) {
    const std::string dynamics =
        "{type: centroidal, model: " + model_path +
        ", feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
        " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]}";
    o.dynamics = Config::from_yaml_string(dynamics);
    x0 = testing::LoadProblem(
             "schedule: {type: gait, gait: stand, settle: 0, dynamics: " + dynamics + "}\n", host)
             .problem.fixed_states.front()
             .value;
    o.feet_positions = [m, d](const std::vector<double>& x) {
      std::copy(x.begin() + 6, x.begin() + 6 + m->nq, d->qpos);
      mj_kinematics(m, d);
      std::vector<double> p;
      for (const char* site : {"FR_foot", "FL_foot", "RR_foot", "RL_foot"}) {
        const int id = mj_name2id(m, mjOBJ_SITE, site);
        p.insert(p.end(), d->site_xpos + 3 * id, d->site_xpos + 3 * id + 3);
      }
      return p;
    };
  }
  // Where the plan puts FR when it lands, at the second phase's start: its state (13-15), or
  // MuJoCo's kinematics of the plan's configuration.
  auto landing = [&](const Mpc& mpc) {
    std::vector<double> x, u;
    std::vector<bool> stance;
    EXPECT_TRUE(mpc.sample(mpc.plan().phase_start[1], &x, &u, &stance));
    if (!full_kinematics) return std::vector<double>{x[13], x[14], x[15]};
    std::copy(x.begin() + 6, x.begin() + 6 + m->nq, d->qpos);
    mj_kinematics(m, d);
    return std::vector<double>(d->site_xpos + 3 * fr, d->site_xpos + 3 * fr + 3);
  };
  // Flat ground up to 0.31 m, then 3 cm higher from 0.35 m on.
  const double lower_end = 0.31, upper_start = 0.35, height = 0.03, radius = 0.023;
  auto region = [](double h, double x0, double x1) {
    const std::string a = std::to_string(x0), b = std::to_string(x1);
    return "{height: " + std::to_string(h) + ", vertices: [[" + a + ", -1], [" + b + ", -1], [" +
           b + ", 1], [" + a + ", 1]]}";
  };
  o.schedule = Config::from_yaml_string(
      "{terrain: {margin: 0.02, regions: [" + region(0, -1, lower_end) + ", " +
      region(height, upper_start, 2) + "]}" +
      (full_kinematics ? ", weights: {joints: 300, feet: 1000}" : "") + "}");
  Mpc mpc(host, o);
  const Mpc::Command walk{0.3, 0.0, 0.0};
  const Mpc::Summary s0 = mpc.update(0.0, x0, walk);
  ASSERT_TRUE(s0.used) << s0.solver.message;
  const std::vector<double> first = landing(mpc);
  std::printf("first plan lands FR at x %.3f z %.3f\n", first[0], first[2]);
  ASSERT_GT(first[0], upper_start) << "the first plan should aim at the raised region";
  std::vector<double> x, u;
  std::vector<bool> stance;
  ASSERT_TRUE(mpc.sample(0.1, &x, &u, &stance));
  // 6 cm back: the rigid body's CoM and feet, the full kinematics' base (the feet with it).
  for (int i : full_kinematics ? std::vector<int>{6} : std::vector<int>{6, 13, 16, 19, 22})
    x[i] -= 0.06;
  const Mpc::Summary s = mpc.update(0.1, x, walk);
  ASSERT_TRUE(s.used) << s.solver.message;
  const std::vector<double> second = landing(mpc);
  std::printf("second plan lands FR at x %.3f z %.3f\n", second[0], second[2]);
  EXPECT_GT(second[0], upper_start);
  EXPECT_NEAR(second[2], height + radius, 1e-6);
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST(Mpc, ASwingKeepsTheRegionItsPlanAimedItAt) { swing_keeps_its_region(false); }
TEST(Mpc, ASwingKeepsTheRegionItsPlanAimedItAtOnTheFullKinematics) { swing_keeps_its_region(true); }

// The dual warm start: with Ipopt, each update after the first starts from the last one's
// multipliers (and a small initial barrier) besides its shifted plan. Over the same updates
// from the plans' own states it takes fewer iterations than the primal warm start alone, and
// plans the same motion.
TEST(Mpc, WithIpoptEachUpdateStartsFromTheLastOnesMultipliers) {
  PluginHost host;
  std::vector<double> x0 = home_state(host);
  x0[1] = 12.74 * 0.1;  // drifting sideways at 0.1 m/s
  struct Run {
    int iterations = 0;
    std::vector<double> com;
  };
  const auto run = [&](bool dual) {
    Mpc::Options o = go1_options(kTrot);
    o.backend = "ipopt";
    o.solver.hessian = HessianStrategy::kGaussNewton;
    o.dual_warm_start = dual;
    Mpc mpc(host, o);
    Run r;
    std::vector<double> x = x0, u;
    std::vector<bool> stance;
    for (int k = 0; k < 5; ++k) {
      const Mpc::Summary s = mpc.update(0.02 * k, x, {});
      EXPECT_TRUE(s.used) << k << ": " << s.solver.message;
      if (k > 0) r.iterations += s.solver.iterations;
      EXPECT_TRUE(mpc.sample(0.02 * (k + 1), &x, &u, &stance));
    }
    EXPECT_TRUE(mpc.sample(0.3, &r.com, &u, &stance));
    return r;
  };
  const Run dual = run(true), primal = run(false);
  EXPECT_LT(dual.iterations, primal.iterations);
  for (int i = 6; i < 9; ++i)
    EXPECT_NEAR(dual.com[i], primal.com[i], 2e-3) << "CoM coordinate " << i;
  std::printf(
      "Ipopt over 4 warm updates: %d iterations from the last multipliers too, %d from the plan "
      "alone\n",
      dual.iterations, primal.iterations);
}

TEST(Mpc, AFailedUpdateKeepsTheLastPlanAndIsCounted) {
  PluginHost host;
  Mpc mpc(host, go1_options(kStand));
  const std::vector<double> x = home_state(host);
  ASSERT_TRUE(mpc.update(0.0, x, {}).used);
  mpc.options().solver.max_iterations = 1;
  mpc.options().usable_violation = 1e-12;
  std::vector<double> far = x;
  far[8] += 0.1;  // 10 cm up: one iteration does not get there
  EXPECT_FALSE(mpc.update(0.1, far, {}).used);
  EXPECT_EQ(mpc.failures(), 1);
  ASSERT_TRUE(mpc.plan().valid);
  EXPECT_EQ(mpc.plan().t0, 0.0) << "the failed update replaced the plan";
}

// The real-time iteration as the simulation runs it (SimulationOptions::use_real_time_iteration).
Mpc::Options rti_options(std::vector<std::vector<std::string>> gait) {
  Mpc::Options o = go1_options(std::move(gait));
  o.solver.max_iterations = 1;
  o.solver.hessian = HessianStrategy::kGaussNewton;
  o.solver.backend_options = Config::from_yaml_string("{line_search: false}");
  o.usable_violation = 10.0;
  return o;
}

// Perfect prediction: a prepared update fed the predicted state is the whole update from it,
// bit for bit; fed another state, its plan starts there.
TEST(Mpc, APreparedUpdateIsTheWholeOneAndStartsAtTheMeasuredState) {
  PluginHost host;
  const std::vector<double> x = home_state(host);
  Mpc split(host, rti_options(kTrot)), whole(host, rti_options(kTrot));
  const Mpc::Command command{0.3, 0.0, 0.0};
  for (Mpc* m : {&split, &whole}) {
    ASSERT_TRUE(m->update(0.0, x, command).used);
    ASSERT_TRUE(m->update(0.02, x, command).used);
  }
  std::string why;
  ASSERT_TRUE(split.prepare(0.04, command, &why)) << why;
  std::vector<double> predicted, u;
  std::vector<bool> stance;
  ASSERT_TRUE(whole.sample(0.04, &predicted, &u, &stance));
  const Mpc::Summary fb = split.feedback(0.04, predicted, command);
  ASSERT_TRUE(fb.used) << fb.solver.message;
  EXPECT_TRUE(fb.prepared);
  EXPECT_GT(fb.prepare_s, 0.0);
  const Mpc::Summary up = whole.update(0.04, predicted, command);
  ASSERT_TRUE(up.used) << up.solver.message;
  EXPECT_FALSE(up.prepared);
  ASSERT_EQ(split.plan().dense.phases.size(), whole.plan().dense.phases.size());
  for (std::size_t p = 0; p < split.plan().dense.phases.size(); ++p) {
    EXPECT_EQ(split.plan().dense.phases[p].x, whole.plan().dense.phases[p].x) << "phase " << p;
    EXPECT_EQ(split.plan().dense.phases[p].u, whole.plan().dense.phases[p].u) << "phase " << p;
  }

  // The next update, measured 1 cm lower and slower than predicted.
  ASSERT_TRUE(split.prepare(0.06, command, &why)) << why;
  ASSERT_TRUE(split.sample(0.06, &predicted, &u, &stance));
  std::vector<double> measured = predicted;
  measured[8] -= 0.01;
  measured[0] -= 0.5;
  const Mpc::Summary moved = split.feedback(0.06, measured, command);
  ASSERT_TRUE(moved.used) << moved.solver.message;
  EXPECT_TRUE(moved.prepared);
  std::vector<double> start;
  ASSERT_TRUE(split.sample(0.06, &start, &u, &stance));
  for (std::size_t i = 0; i < start.size(); ++i)
    EXPECT_NEAR(start[i], measured[i], 1e-9) << "state " << i;
}

// What cannot be prepared is a whole update, and says why.
TEST(Mpc, WhatIsNotPreparedIsAWholeUpdate) {
  PluginHost host;
  const std::vector<double> x = home_state(host);
  Mpc mpc(host, rti_options(kTrot));
  std::string why;
  EXPECT_FALSE(mpc.prepare(0.0, {}, &why));
  EXPECT_NE(why.find("no plan yet"), std::string::npos) << why;
  EXPECT_FALSE(mpc.feedback(0.0, x, {}).prepared);
  ASSERT_TRUE(mpc.plan().valid);
  ASSERT_TRUE(mpc.prepare(0.02, {}, &why)) << why;
  EXPECT_FALSE(mpc.feedback(0.04, x, {}).prepared) << "fed back at another time";
  // A gait change after the preparation changes the horizon's phases.
  ASSERT_TRUE(mpc.prepare(0.06, {}, &why)) << why;
  mpc.set_gait(0.06, kStand, 0.3);
  EXPECT_FALSE(mpc.feedback(0.06, x, {}).prepared) << "the gait changed since";

  Mpc full_sqp(host, go1_options(kStand));
  ASSERT_TRUE(full_sqp.update(0.0, x, {}).used);
  EXPECT_FALSE(full_sqp.prepare(0.02, {}, &why));
  EXPECT_NE(why.find("max_iterations must be 1"), std::string::npos) << why;
  Mpc::Options o = rti_options(kStand);
  o.backend = "ipopt";
  o.solver.backend_options = Config::map();
  Mpc ipopt(host, std::move(o));
  ipopt.update(0.0, x, {});
  ASSERT_TRUE(ipopt.plan().valid);
  EXPECT_FALSE(ipopt.prepare(0.02, {}, &why));
  EXPECT_NE(why.find("ipopt has no preparation/feedback split"), std::string::npos) << why;
  EXPECT_FALSE(ipopt.prepare(0.04, {}, &why));
  EXPECT_NE(why.find("ipopt has no preparation/feedback split"), std::string::npos)
      << "asked again: " << why;
}

// On the full kinematics, a measured joint beyond its limit (MuJoCo's limits are soft) is
// planned from the limit, in a whole update and in a prepared one's feedback; the joints
// within their limits start where measured.
TEST(Mpc, AMeasuredJointBeyondItsLimitIsPlannedFromTheLimit) {
  PluginHost host;
  const std::string dynamics =
      "{type: centroidal, model: " + testing::SourcePath("models/go1/go1.xml") +
      ", feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
      " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]}";
  const ProblemFile home = testing::LoadProblem(
      "schedule: {type: gait, gait: stand, settle: 0, dynamics: " + dynamics + "}\n", host);
  std::vector<double> x = home.problem.fixed_states.front().value;
  const double limit = home.problem.phases[0].state_upper[13 + 2];  // FR_calf
  ASSERT_TRUE(std::isfinite(limit));
  x[13 + 2] = limit + 0.01;
  Mpc::Options o = rti_options(kStand);
  o.dynamics = Config::from_yaml_string(dynamics);
  Mpc mpc(host, o);
  const Mpc::Summary whole = mpc.update(0.0, x, {});
  ASSERT_TRUE(whole.used) << whole.solver.message;
  std::vector<double> start, u;
  std::vector<bool> stance;
  ASSERT_TRUE(mpc.sample(0.0, &start, &u, &stance));
  EXPECT_EQ(start[13 + 2], limit);
  EXPECT_NEAR(start[13 + 1], x[13 + 1], 1e-12);
  std::string why;
  ASSERT_TRUE(mpc.prepare(0.02, {}, &why)) << why;
  const Mpc::Summary fed = mpc.feedback(0.02, x, {});
  ASSERT_TRUE(fed.used) << fed.solver.message;
  EXPECT_TRUE(fed.prepared);
  ASSERT_TRUE(mpc.sample(0.02, &start, &u, &stance));
  EXPECT_EQ(start[13 + 2], limit);
}

}  // namespace
}  // namespace galileo::mpc
