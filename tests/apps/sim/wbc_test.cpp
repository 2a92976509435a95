// The whole-body controller closed-loop in MuJoCo on the Go1 at 1 kHz: it stands, tracks a
// body-pose command, recovers from a lateral push, and lifts a foot on three legs. MuJoCo's
// own contact simulation is the independent judge: wrong dynamics, Jacobians or signs make
// the robot sag, drift or fall.
#include "galileo/sim/wbc.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "testing/testing.hpp"

namespace galileo::sim {
namespace {

const std::vector<std::string> kFeet = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};

// A robot under the controller alone, holding its home pose.
class WbcTest : public ::testing::Test {
 protected:
  void load(const std::string& model, const std::vector<std::string>& feet) {
    feet_ = feet;
    const int nf = static_cast<int>(feet.size());
    char err[1000];
    m_ = mj_loadXML(testing::SourcePath(model).c_str(), nullptr, err, sizeof err);
    ASSERT_NE(m_, nullptr) << err;
    d_ = mj_makeData(m_);
    mj_resetDataKeyframe(m_, d_, mj_name2id(m_, mjOBJ_KEY, "home"));
    mj_forward(m_, d_);
    wbc_ = std::make_unique<WholeBodyController>(m_, feet_, WholeBodyController::Options{});
    double mass = 0;
    for (int b = 0; b < m_->nbody; ++b) mass += m_->body_mass[b];
    ref_.base_position = Eigen::Vector3d(d_->qpos[0], d_->qpos[1], d_->qpos[2]);
    ref_.joints = Eigen::Map<const Eigen::VectorXd>(d_->qpos + 7, m_->nq - 7);
    ref_.joint_velocities = Eigen::VectorXd::Zero(m_->nv - 6);
    ref_.stance.assign(nf, true);
    ref_.forces.assign(nf, Eigen::Vector3d(0, 0, mass * 9.81 / nf));
    ref_.foot_velocities.assign(nf, Eigen::Vector3d::Zero());
    ref_.foot_accelerations.assign(nf, Eigen::Vector3d::Zero());
    ref_.foot_positions.assign(nf, Eigen::Vector3d::Zero());
    // The keyframe is not exactly MuJoCo's soft-contact equilibrium: the robot settles onto
    // its feet first. Feet are measured from there.
    run(0.3);
    for (int f = 0; f < nf; ++f) home_feet_.push_back(foot(f));
    ref_.foot_positions = home_feet_;
  }
  void TearDown() override {
    wbc_.reset();
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  // One control tick: MuJoCo's position and velocity stage, the controller, the rest.
  void step() {
    mj_step1(m_, d_);
    const WholeBodyController::Summary s = wbc_->compute(d_, ref_, d_->ctrl);
    ASSERT_EQ(s.status, qp::DenseQp::Status::kSolved) << "t = " << d_->time << ": " << s.message;
    worst_us_ = std::max(worst_us_, s.solve_us);
    mj_step2(m_, d_);
    min_height_ = std::min(min_height_, d_->qpos[2]);
  }
  void run(double seconds) {
    const int n = static_cast<int>(std::lround(seconds / m_->opt.timestep));
    for (int i = 0; i < n && !HasFatalFailure(); ++i) step();
  }
  Eigen::Vector3d base() const { return {d_->qpos[0], d_->qpos[1], d_->qpos[2]}; }
  double orientation_error() const {
    const Eigen::Quaterniond q(d_->qpos[3], d_->qpos[4], d_->qpos[5], d_->qpos[6]);
    return Eigen::AngleAxisd(ref_.base_orientation * q.normalized().conjugate()).angle();
  }
  Eigen::Vector3d foot(int f) const {
    const int s = mj_name2id(m_, mjOBJ_SITE, feet_[f].c_str());
    return {d_->site_xpos[3 * s], d_->site_xpos[3 * s + 1], d_->site_xpos[3 * s + 2]};
  }

  std::vector<std::string> feet_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::unique_ptr<WholeBodyController> wbc_;
  WholeBodyController::Reference ref_;
  std::vector<Eigen::Vector3d> home_feet_;
  double worst_us_ = 0, min_height_ = 1e9;
};

class Go1Wbc : public WbcTest {
 protected:
  void SetUp() override { load("models/go1/go1.xml", kFeet); }
};

// The humanoid on the corners of its soles: four stance points on one body, of which the
// controller holds the first's translation and the body's rotation.
class HumanoidWbc : public WbcTest {
 protected:
  void SetUp() override {
    load("models/humanoid/humanoid.xml", {"l_sole_fl", "l_sole_fr", "l_sole_bl", "l_sole_br",
                                          "r_sole_fl", "r_sole_fr", "r_sole_bl", "r_sole_br"});
  }
};

TEST_F(Go1Wbc, StandsStill) {
  ASSERT_EQ(m_->opt.timestep, 0.001);
  run(2.0);
  std::printf("stand: base error %.2e m, orientation %.2e rad, slip %.2e m, slowest tick %.0f us\n",
              (base() - ref_.base_position).norm(), orientation_error(),
              (foot(0) - home_feet_[0]).head<2>().norm(), worst_us_);
  EXPECT_LT((base() - ref_.base_position).norm(), 1e-3);
  EXPECT_LT(orientation_error(), 1e-3);
  for (int f = 0; f < 4; ++f)
    EXPECT_LT((foot(f) - home_feet_[f]).head<2>().norm(), 1e-3) << kFeet[f];
}

TEST_F(HumanoidWbc, StandsStillOnItsSoleCorners) {
  run(2.0);
  std::printf("humanoid stand: base error %.2e m, orientation %.2e rad, slowest tick %.0f us\n",
              (base() - ref_.base_position).norm(), orientation_error(), worst_us_);
  EXPECT_LT((base() - ref_.base_position).norm(), 1e-3);
  EXPECT_LT(orientation_error(), 1e-3);
  for (int f = 0; f < 8; ++f) EXPECT_LT((foot(f) - home_feet_[f]).norm(), 1e-3) << feet_[f];
}

TEST_F(HumanoidWbc, StandsOnOneSoleAndLiftsTheOther) {
  // Move the pelvis over the left sole in 1 s, then lift the right sole's corners 5 cm.
  const double shift = home_feet_[0].y() - 0.5 * (home_feet_[0].y() + home_feet_[4].y());
  for (int k = 0; k < 20; ++k) {
    ref_.base_position.y() += shift / 20;
    run(0.05);
  }
  run(0.5);
  for (int f = 4; f < 8; ++f) {
    ref_.stance[f] = false;
    ref_.forces[f].setZero();
    ref_.foot_positions[f] = home_feet_[f] + Eigen::Vector3d(0, 0, 0.05);
  }
  for (int f = 0; f < 4; ++f) ref_.forces[f] *= 2;
  run(1.5);
  double slip = 0, swing = 0;
  for (int f = 0; f < 4; ++f) slip = std::max(slip, (foot(f) - home_feet_[f]).norm());
  for (int f = 4; f < 8; ++f) swing = std::max(swing, (foot(f) - ref_.foot_positions[f]).norm());
  std::printf("humanoid on one sole: swing error %.2e m, slip %.2e m, base error %.2e m\n", swing,
              slip, (base() - ref_.base_position).norm());
  EXPECT_LT(swing, 5e-3);
  EXPECT_LT(slip, 5e-3);
  EXPECT_LT((base() - ref_.base_position).norm(), 1e-2);  // measured 4.3 mm
}

TEST_F(Go1Wbc, TracksABodyPoseCommand) {
  run(0.5);
  ref_.base_position += Eigen::Vector3d(0.03, -0.02, -0.04);
  ref_.base_orientation = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) *
                          Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY());
  run(1.5);
  double slip = 0;
  for (int f = 0; f < 4; ++f) slip = std::max(slip, (foot(f) - home_feet_[f]).head<2>().norm());
  std::printf("pose: base error %.2e m, orientation %.2e rad, slip %.2e m\n",
              (base() - ref_.base_position).norm(), orientation_error(), slip);
  EXPECT_LT((base() - ref_.base_position).norm(), 2e-3);
  EXPECT_LT(orientation_error(), 1e-2);
  // The foot sites are the centres of 23 mm spheres that roll as the calves turn (0.2 rad
  // here: 4.6 mm); measured 4.5 mm.
  EXPECT_LT(slip, 8e-3);
}

TEST_F(Go1Wbc, RecoversFromALateralPush) {
  run(0.5);
  const int base_body = m_->jnt_bodyid[0];
  d_->xfrc_applied[6 * base_body + 1] = 60.0;  // N, for 0.1 s: 6 N s
  run(0.1);
  d_->xfrc_applied[6 * base_body + 1] = 0.0;
  const double pushed = std::fabs(d_->qvel[1]);
  run(2.0);
  std::printf("push: base speed after it %.2f m/s, lowest base %.3f m, base error %.2e m\n", pushed,
              min_height_, (base() - ref_.base_position).norm());
  EXPECT_GT(pushed, 0.05) << "the push did not move the base";
  EXPECT_GT(min_height_, 0.2) << "the base fell";
  EXPECT_LT((base() - ref_.base_position).norm(), 1e-2);
  EXPECT_LT(orientation_error(), 1e-2);
}

TEST_F(Go1Wbc, LiftsAFootOnThreeLegs) {
  // Shift the body away from the front-right foot, then lift it 6 cm.
  ref_.base_position += Eigen::Vector3d(-0.03, 0.03, 0);
  run(1.0);
  ref_.stance[0] = false;
  ref_.forces[0].setZero();
  ref_.foot_positions[0] = home_feet_[0] + Eigen::Vector3d(0, 0, 0.06);
  run(1.5);
  double slip = 0;
  for (int f = 1; f < 4; ++f) slip = std::max(slip, (foot(f) - home_feet_[f]).head<2>().norm());
  std::printf("lift: swing foot error %.2e m, slip %.2e m, base error %.2e m\n",
              (foot(0) - ref_.foot_positions[0]).norm(), slip,
              (base() - ref_.base_position).norm());
  EXPECT_LT((foot(0) - ref_.foot_positions[0]).norm(), 5e-3);
  EXPECT_LT(slip, 5e-3);
  EXPECT_LT((base() - ref_.base_position).norm(), 5e-3);
}

TEST_F(Go1Wbc, ClipsTorquesWhenTheirLimitsMakeTheQpInfeasible) {
  // With at most 1 N per foot the base falls, and keeping the feet still as it does needs
  // more than 0.01 N m at the joints: the QP is solved without the torque limits instead,
  // and the torques clipped to them.
  for (int a = 0; a < m_->nu; ++a) {
    m_->actuator_ctrlrange[2 * a] = -0.01;
    m_->actuator_ctrlrange[2 * a + 1] = 0.01;
  }
  WholeBodyController::Options o;
  o.max_force = 1.0;
  WholeBodyController weak(m_, kFeet, o);
  mj_step1(m_, d_);
  const WholeBodyController::Summary s = weak.compute(d_, ref_, d_->ctrl);
  EXPECT_EQ(s.status, qp::DenseQp::Status::kSolved) << s.message;
  EXPECT_TRUE(s.torque_limits_relaxed);
  double largest = 0;
  for (int a = 0; a < m_->nu; ++a) {
    EXPECT_LE(std::fabs(d_->ctrl[a]), 0.01 + 1e-15) << "actuator " << a;
    largest = std::max(largest, std::fabs(d_->ctrl[a]));
  }
  EXPECT_EQ(largest, 0.01) << "no torque was at its limit";
}

}  // namespace
}  // namespace galileo::sim
