// The centroidal dynamics plugin: layout, physics at known states, and its momentum map.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "testing/testing.hpp"

namespace galileo {
namespace {

Config go1_params() {
  return Config::from_yaml_string(
      "{model: " + testing::SourcePath("models/go1/go1.xml") +
      ", feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
      " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]}");
}

TEST(Centroidal, LayoutOfStateAndControl) {
  PluginHost host;
  const auto dyn = host.make_dynamics("centroidal", go1_params());
  EXPECT_EQ(dyn->nx(), 6 + 7 + 12);
  EXPECT_EQ(dyn->ndx(), 6 + 6 + 12);
  EXPECT_EQ(dyn->nu(), 4 * 3 + 12);
  EXPECT_EQ(dyn->state_names()[13], "FR_hip_joint");
  EXPECT_EQ(dyn->control_names()[0], "FR_foot_fx");
  EXPECT_EQ(dyn->control_names()[12], "v_FR_hip_joint");
  const auto man = host.make_manifold(Config::from_yaml_string(dyn->default_manifold()),
                                      ManifoldContext{dyn->nx(), dyn->ndx()});
  EXPECT_EQ(man->name(), "euclidean(6) x r3xso3 x euclidean(12)");
}

// Go1 standing at home: forces that balance gravity about the CoM leave h' = 0, and with
// h = 0 and v_j = 0 the base does not move.
TEST(Centroidal, StandingStillIsAnEquilibrium) {
  PluginHost host;
  const auto dyn = host.make_dynamics("centroidal", go1_params());
  const double M = 12.743448, g = 9.81;
  std::vector<double> x(25, 0.0), u(24, 0.0), xi(24);
  const double home_base[7] = {0, 0, 0.2878, 1, 0, 0, 0};
  for (int i = 0; i < 7; ++i) x[6 + i] = home_base[i];
  for (int leg = 0; leg < 4; ++leg) {
    x[13 + 3 * leg + 1] = 0.9;
    x[13 + 3 * leg + 2] = -1.8;
  }
  // Vertical forces at the four feet with sum M g and zero moment about the CoM: least
  // squares on the moment equations (z forces only: two moment rows and one force row).
  auto data = dyn->create_data();
  std::vector<double> fz_probe(24, 0.0), out(24);
  Eigen::Matrix<double, 3, 4> A;
  for (int leg = 0; leg < 4; ++leg) {
    std::fill(fz_probe.begin(), fz_probe.end(), 0.0);
    fz_probe[3 * leg + 2] = 1.0;
    dyn->evaluate(0, x.data(), fz_probe.data(), out.data(), data.get());
    A(0, leg) = out[2] + M * g;  // the unit force's share of L'
    A(1, leg) = out[3];          // and of K'
    A(2, leg) = out[4];
  }
  const Eigen::Vector3d rhs(M * g, 0, 0);
  const Eigen::Vector4d fz = A.transpose() * (A * A.transpose()).ldlt().solve(rhs);
  for (int leg = 0; leg < 4; ++leg) u[3 * leg + 2] = fz[leg];
  dyn->evaluate(0, x.data(), u.data(), xi.data(), data.get());
  for (int i = 0; i < 24; ++i) EXPECT_NEAR(xi[i], 0.0, 1e-10) << "xi[" << i << "]";
  for (int leg = 0; leg < 4; ++leg) EXPECT_GT(fz[leg], 0.0) << "every foot pushes";
  EXPECT_NEAR(fz.sum(), M * g, 1e-9);
}

// A derivative pass along the controls alone (the configuration's dual parts zero) takes the
// kinematics' values from the doubles (CentroidalModel::kinematics): the values are the
// double evaluation's and the derivatives central differences', in first and second order,
// also right after a pass that moved the configuration.
TEST(Centroidal, ADerivativeAlongTheControlsAloneAgreesWithTheDoubles) {
  PluginHost host;
  const auto dyn = host.make_dynamics("centroidal", go1_params());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<double> x(25, 0.0), u(24), dir(24), xi(24), xp(24), xm(24);
  const double base[7] = {0.1, -0.2, 0.3, 0.9, 0.1, -0.3, 0.2};
  for (int i = 0; i < 7; ++i) x[6 + i] = base[i];
  for (int i = 0; i < 6; ++i) x[i] = U(rng);
  for (int j = 0; j < 12; ++j) x[13 + j] = 0.5 * U(rng);
  for (int i = 0; i < 24; ++i) u[i] = 10 * U(rng), dir[i] = U(rng);
  auto data = dyn->create_data();
  dyn->evaluate(0, x.data(), u.data(), xi.data(), data.get());
  const double h = 1e-6;
  std::vector<double> up(u), um(u);
  for (int i = 0; i < 24; ++i) up[i] += h * dir[i], um[i] -= h * dir[i];
  dyn->evaluate(0, x.data(), up.data(), xp.data(), data.get());
  dyn->evaluate(0, x.data(), um.data(), xm.data(), data.get());
  for (bool moved_before : {false, true}) {
    std::vector<Jet1> xj(25), uj(24), out(24);
    for (int i = 0; i < 25; ++i) xj[i] = Jet1(x[i]);
    for (int i = 0; i < 24; ++i) uj[i] = Jet1(u[i]), uj[i].v[0] = dir[i];
    if (moved_before) {  // a pass along a joint first fills the dual kinematics
      std::vector<Jet1> xk = xj;
      xk[13].v[1] = 1.0;
      dyn->evaluate(0, xk.data(), uj.data(), out.data(), data.get());
    }
    dyn->evaluate(0, xj.data(), uj.data(), out.data(), data.get());
    for (int i = 0; i < 24; ++i) {
      EXPECT_NEAR(out[i].a, xi[i], 1e-12 * (1 + std::fabs(xi[i]))) << i;
      EXPECT_NEAR(out[i].v[0], (xp[i] - xm[i]) / (2 * h), 1e-6 * (1 + std::fabs(xi[i]))) << i;
      EXPECT_EQ(out[i].v[1], 0.0) << i;
    }
  }
  // Second order: the same through Jet2.
  std::vector<Jet2> x2(25), u2(24), out2(24);
  for (int i = 0; i < 25; ++i) x2[i] = Jet2(x[i]);
  for (int i = 0; i < 24; ++i) {
    u2[i] = Jet2(u[i]);
    u2[i].a.v[0] = dir[i];
    u2[i].v[0] = Jet1(dir[i]);
  }
  dyn->evaluate(0, x2.data(), u2.data(), out2.data(), data.get());
  for (int i = 0; i < 24; ++i) {
    EXPECT_NEAR(out2[i].a.a, xi[i], 1e-12 * (1 + std::fabs(xi[i]))) << i;
    EXPECT_NEAR(out2[i].a.v[0], (xp[i] - xm[i]) / (2 * h), 1e-6 * (1 + std::fabs(xi[i]))) << i;
  }
}

// Without contact forces the CoM falls and the angular momentum is conserved.
TEST(Centroidal, FreeFallKeepsTheAngularMomentum) {
  PluginHost host;
  const auto dyn = host.make_dynamics("centroidal", go1_params());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unif(-1, 1);
  std::vector<double> x(25), u(24, 0.0), xi(24);
  for (double& v : x) v = unif(rng);
  x[9] = 1;                                        // a quaternion (normalized by the kinematics)
  for (int k = 12; k < 24; ++k) u[k] = unif(rng);  // joint rates do not matter
  dyn->evaluate(0, x.data(), u.data(), xi.data(), nullptr);
  EXPECT_NEAR(xi[0], 0.0, 1e-12);
  EXPECT_NEAR(xi[1], 0.0, 1e-12);
  EXPECT_NEAR(xi[2], -12.743448 * 9.81, 1e-9);
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(xi[i], 0.0, 1e-12);
  for (int k = 0; k < 12; ++k) EXPECT_DOUBLE_EQ(xi[12 + k], u[12 + k]) << "q_j' = v_j";
}

TEST(Centroidal, FlatFeetTakeWrenches) {
  PluginHost host;
  const auto dyn = host.make_dynamics(
      "centroidal", Config::from_yaml_string(
                        "{model: " + testing::SourcePath("models/humanoid/humanoid.xml") +
                        ", feet: [{site: l_sole, type: flat, half_length: 0.13, half_width: 0.064},"
                        " {site: r_sole, type: flat, half_length: 0.13, half_width: 0.064}]}"));
  EXPECT_EQ(dyn->nu(), 2 * 6 + 12);
  std::vector<double> x(25, 0.0), u(24, 0.0), xi(24);
  x[9] = 1;
  u[3] = 1.5;    // a pure torque at the left sole
  u[11] = -0.5;  // and at the right sole, about z
  dyn->evaluate(0, x.data(), u.data(), xi.data(), nullptr);
  EXPECT_NEAR(xi[3], 1.5, 1e-12);
  EXPECT_NEAR(xi[5], -0.5, 1e-12);
}

TEST(Centroidal, BadParametersAreLocatedErrors) {
  PluginHost host;
  const auto expect = [&](const std::string& yaml, const std::string& part) {
    try {
      host.make_dynamics("centroidal", Config::from_yaml_string(yaml, "p.yaml"));
      FAIL() << "expected an error for " << yaml;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect("{model: nowhere.xml, feet: [FR_foot]}", "does not exist");
  expect("{model: " + testing::SourcePath("models/go1/go1.xml") + ", feet: [FR_toe]}",
         "no site 'FR_toe'");
  expect("{model: " + testing::SourcePath("models/go1/go1.xml") +
             ", feet: [{site: FR_foot, type: hoof}]}",
         "'point' or 'flat'");
  expect("{model: " + testing::SourcePath("models/go1/go1.xml") + ", feet: [FR_foot], base: so3}",
         "r3xso3 or se3");
  expect("{model: " + testing::SourcePath("models/go1/go1.xml") +
             ", feet: [{site: FR_foot, body: FR_calf}]}",
         "a site or by a body, not both");
}

TEST(Centroidal, UrdfFeetArePointsOnBodies) {
  PluginHost host;
  const auto f = host.make_dynamics(
      "centroidal",
      Config::from_yaml_string(
          "{model: " + testing::SourcePath("tests/dynamics/data/biped.urdf") +
          ", feet: [{body: l_shank, offset: [0, 0, -0.3], name: l_foot, radius: 0.02},"
          " {body: r_shank, offset: [0, 0, -0.3]}]}"));
  const auto names = f->control_names();
  ASSERT_EQ(names.size(), 2u * 3 + 4);
  EXPECT_EQ(names[0], "l_foot_fx");
  EXPECT_EQ(names[3], "r_shank_fx");  // named after the body when no name is given
  EXPECT_EQ(f->state_names().size(), 13u + 4);
}

}  // namespace
}  // namespace galileo
