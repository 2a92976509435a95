// MPC and whole-body control closed-loop in MuJoCo on the Go1: the MPC plans on the single
// rigid body at 50 Hz of simulated time from the measured state, the WBC tracks the plan at
// 1 kHz, MuJoCo simulates the full robot and its contacts. The Go1 must stand and trot in
// place without falling, lifting every foot.
#include <gtest/gtest.h>

#include "mpc.hpp"
#include "testing/testing.hpp"
#include "wbc.hpp"

namespace galileo::mpc {
namespace {

const std::vector<std::string> kFeet = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};

class Go1ClosedLoop : public ::testing::Test {
 protected:
  void start(std::vector<std::vector<std::string>> gait) {
    char err[1000];
    m_ = mj_loadXML(testing::SourcePath("models/go1/go1.xml").c_str(), nullptr, err, sizeof err);
    ASSERT_NE(m_, nullptr) << err;
    d_ = mj_makeData(m_);
    mj_resetDataKeyframe(m_, d_, mj_name2id(m_, mjOBJ_KEY, "home"));
    mj_forward(m_, d_);
    base_ = m_->jnt_bodyid[0];
    mass_ = 0;
    for (int b = 0; b < m_->nbody; ++b) mass_ += m_->body_mass[b];
    // The CoM in the base frame at home, to turn the planned CoM into a base reference.
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * base_);
    com_b_ = R.transpose() * (Eigen::Map<const Eigen::Vector3d>(d_->subtree_com + 3 * base_) -
                              Eigen::Map<const Eigen::Vector3d>(d_->xpos + 3 * base_));
    home_joints_ = Eigen::Map<const Eigen::VectorXd>(d_->qpos + 7, 12);
    wbc_ = std::make_unique<WholeBodyController>(m_, kFeet, WholeBodyController::Options{});
    Mpc::Options o;
    std::string feet = "[";
    for (const std::string& f : kFeet) feet += "{site: " + f + ", radius: 0.023},";
    feet.back() = ']';
    o.dynamics = Config::from_yaml_string("{type: single_rigid_body, model: " +
                                          testing::SourcePath("models/go1/go1.xml") + ", feet: " + feet + "}");
    o.gait = std::move(gait);
    o.phase_duration = 0.3;
    o.horizon_phases = 2;
    o.solver.tolerance = 1e-4;
    o.solver.constraint_tolerance = 1e-5;
    o.solver.max_iterations = 30;
    o.schedule = Config::from_yaml_string("{weights: {position: 1.0e4, orientation: 1.0e3}, reach: [0.25, 0.2, 0.15]}");
    mpc_ = std::make_unique<Mpc>(host_, o);
  }
  void TearDown() override {
    wbc_.reset();
    if (d_) mj_deleteData(d_);
    if (m_) mj_deleteModel(m_);
  }
  // The rigid body's state from MuJoCo: momentum about the CoM, CoM and base orientation, feet.
  std::vector<double> measure() {
    mj_subtreeVel(m_, d_);
    std::vector<double> x(13 + 12);
    for (int i = 0; i < 3; ++i) {
      x[i] = mass_ * d_->subtree_linvel[3 * base_ + i];
      x[3 + i] = d_->subtree_angmom[3 * base_ + i];
      x[6 + i] = d_->subtree_com[3 * base_ + i];
    }
    for (int i = 0; i < 4; ++i) x[9 + i] = d_->qpos[3 + i];
    for (int f = 0; f < 4; ++f) {
      const int s = mj_name2id(m_, mjOBJ_SITE, kFeet[f].c_str());
      for (int i = 0; i < 3; ++i) x[13 + 3 * f + i] = d_->site_xpos[3 * s + i];
    }
    return x;
  }
  void run(double seconds, const Mpc::Command& cmd) {
    const int n = static_cast<int>(std::lround(seconds / m_->opt.timestep));
    std::vector<double> x, u;
    std::vector<bool> stance;
    for (int i = 0; i < n; ++i) {
      mj_step1(m_, d_);
      if (tick_++ % 20 == 0) {
        const Mpc::Summary s = mpc_->update(d_->time, measure(), cmd);
        mpc_ms_ = std::max(mpc_ms_, 1e3 * s.solver.wall_time_s);
        if (!s.used && std::getenv("GALILEO_TEST_VERBOSE"))
          std::printf("t %.3f: MPC %s after %d iterations, violation %.1e, vx %.2f, z %.3f\n", d_->time,
                      to_string(s.solver.status).c_str(), s.solver.iterations,
                      s.solver.max_constraint_violation, d_->qvel[0], d_->qpos[2]);
      }
      ASSERT_TRUE(mpc_->sample(d_->time, &x, &u, &stance)) << "no plan at t = " << d_->time;
      WholeBodyController::Reference ref;
      const Eigen::Quaterniond q(x[9], x[10], x[11], x[12]);
      ref.base_orientation = q.normalized();
      ref.base_position = Eigen::Vector3d(x[6], x[7], x[8]) - ref.base_orientation * com_b_;
      ref.base_velocity = Eigen::Vector3d(x[0], x[1], x[2]) / mass_;
      // Feed-forward: the CoM's acceleration from the planned forces. (The angular velocity
      // by differencing the sampled plan was too rough: it doubled the tilt.)
      Eigen::Vector3d total = Eigen::Vector3d::Zero();
      for (int f = 0; f < 4; ++f) total += Eigen::Vector3d(u[3 * f], u[3 * f + 1], u[3 * f + 2]);
      ref.base_acceleration = total / mass_ + Eigen::Vector3d(0, 0, -9.81);
      ref.joints = home_joints_;
      ref.joint_velocities = Eigen::VectorXd::Zero(12);
      ref.stance = stance;
      for (int f = 0; f < 4; ++f) {
        ref.forces.emplace_back(u[3 * f], u[3 * f + 1], u[3 * f + 2]);
        ref.foot_positions.emplace_back(x[13 + 3 * f], x[14 + 3 * f], x[15 + 3 * f]);
        ref.foot_velocities.emplace_back(u[12 + 3 * f], u[13 + 3 * f], u[14 + 3 * f]);
        ref.foot_accelerations.emplace_back(Eigen::Vector3d::Zero());
      }
      const WholeBodyController::Summary w = wbc_->compute(d_, ref, d_->ctrl);
      ASSERT_EQ(w.status, DenseQp::Status::kSolved) << "t = " << d_->time << ": " << w.message;
      relaxed_ += w.torque_limits_relaxed;
      mj_step2(m_, d_);
      min_height_ = std::min(min_height_, d_->qpos[2]);
      const Eigen::Quaterniond qb(d_->qpos[3], d_->qpos[4], d_->qpos[5], d_->qpos[6]);
      max_tilt_ = std::max(max_tilt_, std::acos(std::min(1.0, (qb.normalized() * Eigen::Vector3d::UnitZ()).z())));
      for (int f = 0; f < 4; ++f) {
        const int s = mj_name2id(m_, mjOBJ_SITE, kFeet[f].c_str());
        lift_[f] = std::max(lift_[f], d_->site_xpos[3 * s + 2] - 0.023);
      }
    }
  }

  PluginHost host_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int base_ = 1;
  double mass_ = 0;
  Eigen::Vector3d com_b_;
  Eigen::VectorXd home_joints_;
  std::unique_ptr<WholeBodyController> wbc_;
  std::unique_ptr<Mpc> mpc_;
  long tick_ = 0;
  double min_height_ = 1e9, max_tilt_ = 0, mpc_ms_ = 0;
  int relaxed_ = 0;  // WBC ticks whose torque limits were relaxed
  std::array<double, 4> lift_{};
};

TEST_F(Go1ClosedLoop, Stands) {
  start({{"FR_foot", "FL_foot", "RR_foot", "RL_foot"}});
  run(1.0, {});
  std::printf("stand: lowest base %.3f m, tilt %.3f rad, slowest MPC update %.0f ms, failures %d\n",
              min_height_, max_tilt_, mpc_ms_, mpc_->failures());
  EXPECT_GT(min_height_, 0.27);
  EXPECT_LT(max_tilt_, 0.02);
  EXPECT_EQ(mpc_->failures(), 0);
}

TEST_F(Go1ClosedLoop, TrotsInPlace) {
  start({{"FL_foot", "RR_foot"}, {"FR_foot", "RL_foot"}});
  run(2.0, {});
  std::printf("trot: lowest base %.3f m, tilt %.3f rad, lifts %.3f %.3f %.3f %.3f m, slowest MPC "
              "update %.0f ms, failures %d\n",
              min_height_, max_tilt_, lift_[0], lift_[1], lift_[2], lift_[3], mpc_ms_, mpc_->failures());
  EXPECT_GT(min_height_, 0.25) << "the base fell";
  EXPECT_LT(max_tilt_, 0.1);  // measured 0.056 rad
  for (int f = 0; f < 4; ++f) EXPECT_GT(lift_[f], 0.05) << kFeet[f] << " never lifted";
  EXPECT_EQ(mpc_->failures(), 0);
}

}  // namespace
}  // namespace galileo::mpc
