// The single_rigid_body plugin: its layout, free fall, and agreement with the full centroidal
// model in the home pose (where its constant inertia is exact), computed independently: the
// centroidal model's kinematics at the configuration against the rigid body's inertia from
// the home pose, rotated.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "galileo/legged/centroidal_model.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

const std::string kGo1 = "{model: " + testing::SourcePath("models/go1/go1.xml") +
                         ", feet: [FR_foot, FL_foot, RR_foot, RL_foot]}";
const std::string kHumanoid =
    "{model: " + testing::SourcePath("models/humanoid/humanoid.xml") +
    ", base: se3, feet: [{site: l_sole, type: flat, half_length: 0.13, half_width: 0.064},"
    " {site: r_sole, type: flat, half_length: 0.13, half_width: 0.064}]}";

TEST(SingleRigidBody, LayoutOfStateAndControl) {
  PluginHost host;
  const auto dyn = host.make_dynamics("single_rigid_body", Config::from_yaml_string(kGo1));
  EXPECT_EQ(dyn->nx(), 13 + 12);
  EXPECT_EQ(dyn->ndx(), 12 + 12);
  EXPECT_EQ(dyn->nu(), 12 + 12);
  EXPECT_EQ(dyn->state_names()[13], "FR_foot_x");
  EXPECT_EQ(dyn->control_names()[11], "RL_foot_fz");
  EXPECT_EQ(dyn->control_names()[12], "FR_foot_vx");
  const auto man = host.make_manifold(Config::from_yaml_string(dyn->default_manifold()),
                                      ManifoldContext{dyn->nx(), dyn->ndx()});
  EXPECT_EQ(man->name(), "euclidean(6) x r3xso3 x euclidean(12)");
  const auto flat = host.make_dynamics("single_rigid_body", Config::from_yaml_string(kHumanoid));
  EXPECT_EQ(flat->nu(), 2 * 6 + 2 * 3);
}

TEST(SingleRigidBody, FreeFallKeepsTheAngularMomentumAndMovesTheFeet) {
  PluginHost host;
  const auto dyn = host.make_dynamics("single_rigid_body", Config::from_yaml_string(kGo1));
  std::vector<double> x(dyn->nx(), 0.0), u(dyn->nu(), 0.0), xi(dyn->ndx());
  x[9] = 1;
  x[0] = 12.743448 * 0.5;  // 0.5 m/s forward
  for (int k = 0; k < 12; ++k) u[12 + k] = 0.1 * (k + 1);
  dyn->evaluate(0, x.data(), u.data(), xi.data(), nullptr);
  EXPECT_NEAR(xi[2], -12.743448 * 9.81, 1e-9);
  for (int k : {0, 1, 3, 4, 5, 9, 10, 11}) EXPECT_EQ(xi[k], 0.0) << k;
  EXPECT_NEAR(xi[6], 0.5, 1e-12);  // the CoM's velocity, body axes
  for (int k = 0; k < 12; ++k) EXPECT_EQ(xi[12 + k], u[12 + k]);
}

// In the home joint configuration, at any base orientation and for any forces, the rigid
// body's momentum rates and angular velocity equal the centroidal model's, with the feet and
// CoM where the full kinematics put them.
class VersusCentroidal : public ::testing::TestWithParam<std::string> {};

TEST_P(VersusCentroidal, AgreesInTheHomePose) {
  PluginHost host;
  const Config params = Config::from_yaml_string(GetParam());
  const auto srb = host.make_dynamics("single_rigid_body", params);
  const legged::CentroidalModel full = legged::CentroidalModel::from_config(params);
  const legged::RobotModel& r = full.robot();
  const int nj = r.num_joints(), nf = full.num_contacts(), nc = full.num_contact_inputs();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unif(-1, 1);
  for (int sample = 0; sample < 10; ++sample) {
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(unif(rng), unif(rng), unif(rng), unif(rng)).normalized();
    std::vector<double> xc(13 + nj), uc(nc + nj, 0.0), xic(12 + nj);
    for (int k = 0; k < 6; ++k) xc[k] = 10 * unif(rng);
    xc[6] = unif(rng), xc[7] = unif(rng), xc[8] = 0.5 + unif(rng);
    xc[9] = q.w(), xc[10] = q.x(), xc[11] = q.y(), xc[12] = q.z();
    std::copy(r.home.begin() + 7, r.home.end(), xc.begin() + 13);
    for (int k = 0; k < nc; ++k) uc[k] = 50 * unif(rng);
    full.evaluate(xc.data(), uc.data(), xic.data(), nullptr);

    legged::KinematicsData<double> kd(r);
    legged::compute_kinematics(r, xc.data() + 6, xc.data() + 9, xc.data() + 13, kd);
    std::vector<double> xs(13 + 3 * nf), us(nc + 3 * nf, 0.0), xis(12 + 3 * nf);
    std::copy(xc.begin(), xc.begin() + 6, xs.begin());
    const Eigen::Vector3d com = kd.base + kd.com;
    for (int k = 0; k < 3; ++k) xs[6 + k] = com[k];
    std::copy(xc.begin() + 9, xc.begin() + 13, xs.begin() + 9);
    for (int i = 0; i < nf; ++i) {
      const Eigen::Vector3d p = legged::contact_position(r, kd, i);
      for (int k = 0; k < 3; ++k) xs[13 + 3 * i + k] = p[k];
    }
    std::copy(uc.begin(), uc.begin() + nc, us.begin());
    srb->evaluate(0, xs.data(), us.data(), xis.data(), nullptr);

    for (int k = 0; k < 6; ++k) EXPECT_NEAR(xis[k], xic[k], 1e-9 * (1 + std::fabs(xic[k]))) << k;
    for (int k = 9; k < 12; ++k) EXPECT_NEAR(xis[k], xic[k], 1e-10) << "angular velocity " << k;
    // Linear: the CoM's velocity L / m against the base origin's v_b + w_b x c_b.
    const Eigen::Vector3d w_b(xic[9], xic[10], xic[11]), v_b(xic[6], xic[7], xic[8]);
    const Eigen::Vector3d c_b = kd.R[0].transpose() * kd.com;
    const Eigen::Vector3d v_com = v_b + w_b.cross(c_b);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(xis[6 + k], v_com[k], 1e-10) << "linear velocity " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, VersusCentroidal, ::testing::Values(kGo1, kHumanoid),
                         [](const auto& info) { return info.index == 0 ? "go1" : "humanoid"; });

}  // namespace
}  // namespace galileo
