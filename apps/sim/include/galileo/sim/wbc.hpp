#pragma once

// The whole-body controller (docs/mpc.md): every control tick, one QP on MuJoCo's
// full rigid-body model, over x = (joint-space accelerations qdd (nv), stance-foot forces
// (3 each, world frame)):
//   floating base:   M_b qdd + h_b = sum J_i,b^T f_i                       (6 equalities)
//   stance feet:     J_i qdd + Jdot_i qd = 0                               (3 per stance foot;
//                    a second stance point on the same body, e.g. a sole's corners, holds
//                    the body's rotation instead, Jr qdd + Jrdot qd = 0, and more add none:
//                    their rows would repeat these)
//   friction:        |f_x|, |f_y| <= mu f_z,  0 <= f_z <= max_force         (5 per stance foot)
//   torque limits:   tau = M_j qdd + h_j - sum J_i,j^T f_i within ctrlrange  (one per actuator;
//                    if they make the QP infeasible it is solved without them, tau clipped)
// minimizing weighted task errors: base position and orientation (PD on the reference plus
// its feed-forward acceleration), swing feet (PD on their references), joint posture, the
// reference contact forces, and a small regularization. The joint rows then give the torques.
// Point feet (sites); MuJoCo's freejoint conventions: qvel = (world linear velocity, body
// angular velocity).

#include "galileo/sim/mujoco_fwd.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "galileo/qp/dense_qp.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::sim {

class WholeBodyController {
 public:
  struct Options {
    double friction = 0.7;
    /// N per stance point; NaN: twice the robot's weight (250 N for the Go1; a humanoid's
    /// sole corners need more than a quarter of its weight each on one foot).
    double max_force = kNaN;
    double w_base = 100.0, kp_base = 400.0, kd_base = 40.0;
    double w_orientation = 100.0, kp_orientation = 400.0, kd_orientation = 40.0;
    double w_swing = 100.0, kp_swing = 900.0, kd_swing = 60.0;
    double w_posture = 0.01, kp_posture = 100.0, kd_posture = 20.0;
    double w_force = 1e-3;
    double w_regularization = 1e-6;
  };
  /// What to track (world frame unless said otherwise).
  struct Reference {
    Eigen::Vector3d base_position = Eigen::Vector3d::Zero();
    Eigen::Vector3d base_velocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d base_acceleration = Eigen::Vector3d::Zero();
    Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
    Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();  ///< world frame
    Eigen::VectorXd joints, joint_velocities;                         ///< posture
    std::vector<bool> stance;                                         ///< per foot
    std::vector<Eigen::Vector3d> forces;                              ///< per foot
    std::vector<Eigen::Vector3d> foot_positions, foot_velocities, foot_accelerations;  ///< swing
  };
  struct Summary {
    qp::DenseQp::Status status = qp::DenseQp::Status::kInvalid;
    std::string message;
    double solve_us = 0.0;  ///< the whole tick: assembly and QP
    int qp_iterations = 0;
    /// The torque limits made the QP infeasible: it was solved without them and the torques
    /// clipped to the limits.
    bool torque_limits_relaxed = false;
  };

  /// `feet`: site names of the point feet, in the order of Reference's per-foot vectors.
  WholeBodyController(const mjModel* m, const std::vector<std::string>& feet, Options options);
  WholeBodyController(const WholeBodyController&) = delete;
  WholeBodyController& operator=(const WholeBodyController&) = delete;
  ~WholeBodyController();

  /// From the state in d (after mj_step1 or mj_forward), the actuator torques (m->nu, in
  /// actuator order) into ctrl; on a failed QP ctrl is left unchanged.
  Summary compute(const mjData* d, const Reference& ref, double* ctrl);

  int num_feet() const { return static_cast<int>(sites_.size()); }
  /// The QP's last accelerations and stance forces (in the order of the stance feet).
  const Eigen::VectorXd& solution() const { return x_; }
  Options& options() { return options_; }

 private:
  struct MaskProblem;  // the QP of one stance mask, sized on first use
  MaskProblem& problem_for(const std::vector<bool>& stance);
  // compute()'s steps.
  bool reference_fits(const Reference& ref, std::string* why) const;
  void model_at(const mjData* d, const std::vector<bool>& stance);
  void add_tasks(const mjData* d, const Reference& ref, MaskProblem* P);
  int add_stance(const Reference& ref, MaskProblem* P);
  void add_torque_limits(const Reference& ref, int ns, MaskProblem* P);
  void solve_into(int ns, MaskProblem* P, Summary* sum, double* ctrl);

  const mjModel* m_;
  mjData* scratch_;  // for Jdot qd by a finite difference
  Options options_;
  std::vector<int> sites_;
  std::vector<int> actuator_dof_;  // per actuator: its joint's dof
  std::vector<double> gear_, lo_tau_, hi_tau_;
  int nv_;
  std::vector<std::unique_ptr<MaskProblem>> problems_;  // indexed by the stance bit mask
  Eigen::MatrixXd M_, J2_;
  Eigen::VectorXd h_, qd_, x_;
  /// Stance feet before foot f on its body: its equality rows are its translation (0), its
  /// body's rotation (1), or none (more).
  int stance_feet_before(const std::vector<bool>& stance, int f) const;

  std::vector<int> body_;                       // per foot, the body it is on
  std::vector<Eigen::MatrixXd> J_, Jr_;         // per foot, 3 x nv: translation, rotation
  std::vector<Eigen::Vector3d> bias_, bias_r_;  // per foot, Jdot qd of both
  std::vector<double> jacr_;                    // MuJoCo's row-major 3 x nv
  std::vector<double> jac_;                     // MuJoCo's row-major 3 x nv
};

}  // namespace galileo::sim
