#include "galileo/sim/wbc.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include "galileo/core/constants.hpp"

namespace galileo::sim {
namespace {

constexpr double kJdotStep = 1e-6;  // s: Jdot qd by a forward difference along qd

}  // namespace

struct WholeBodyController::MaskProblem {
  MaskProblem(int nx, int ne, int ni)
      : qp(nx, ne, ni), H(nx, nx), A(ne, nx), C(ni, nx), g(nx), b(ne), lo(ni), hi(ni), x(nx) {}
  qp::DenseQp qp;
  Eigen::MatrixXd H, A, C;
  Eigen::VectorXd g, b, lo, hi, x;
};

WholeBodyController::WholeBodyController(const mjModel* m, const std::vector<std::string>& feet,
                                         Options options)
    : m_(m), scratch_(mj_makeData(m)), options_(options), nv_(m->nv) {
  if (m->njnt < 1 || m->jnt_type[0] != mjJNT_FREE)
    throw std::invalid_argument(
        "the whole-body controller needs a model whose first joint is free");
  for (const std::string& f : feet) {
    const int s = mj_name2id(m, mjOBJ_SITE, f.c_str());
    if (s < 0) throw std::invalid_argument("the model has no site '" + f + "'");
    sites_.push_back(s);
    body_.push_back(m->site_bodyid[s]);
  }
  for (int a = 0; a < m->nu; ++a) {
    if (m->actuator_trntype[a] != mjTRN_JOINT)
      throw std::invalid_argument("actuator " + std::to_string(a) + " does not drive a joint");
    actuator_dof_.push_back(m->jnt_dofadr[m->actuator_trnid[2 * a]]);
    const double gear = m->actuator_gear[6 * a];
    gear_.push_back(gear);
    const bool limited = m->actuator_ctrllimited[a];
    const double lo = limited ? m->actuator_ctrlrange[2 * a] * gear : -kInfinity;
    const double hi = limited ? m->actuator_ctrlrange[2 * a + 1] * gear : kInfinity;
    lo_tau_.push_back(std::min(lo, hi));
    hi_tau_.push_back(std::max(lo, hi));
  }
  if (!std::isfinite(options_.max_force)) {
    double mass = 0.0;
    for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
    options_.max_force = 2.0 * mass * Eigen::Map<const Eigen::Vector3d>(m->opt.gravity).norm();
  }
  M_.resize(nv_, nv_);
  J2_.resize(3, nv_);
  h_.resize(nv_);
  qd_.resize(nv_);
  J_.assign(sites_.size(), Eigen::MatrixXd(3, nv_));
  Jr_.assign(sites_.size(), Eigen::MatrixXd(3, nv_));
  bias_.assign(sites_.size(), Eigen::Vector3d::Zero());
  bias_r_.assign(sites_.size(), Eigen::Vector3d::Zero());
  jac_.resize(3 * nv_);
  jacr_.resize(3 * nv_);
  problems_.resize(std::size_t(1) << sites_.size());
}

WholeBodyController::~WholeBodyController() { mj_deleteData(scratch_); }

int WholeBodyController::stance_feet_before(const std::vector<bool>& stance, int f) const {
  int before = 0;
  for (int g = 0; g < f; ++g) before += stance[g] && body_[g] == body_[f];
  return before;
}

WholeBodyController::MaskProblem& WholeBodyController::problem_for(
    const std::vector<bool>& stance) {
  std::size_t mask = 0;
  int ns = 0;
  for (std::size_t i = 0; i < stance.size(); ++i)
    if (stance[i]) {
      mask |= std::size_t(1) << i;
      ++ns;
    }
  if (!problems_[mask]) {
    int rows = 6;
    for (int f = 0; f < num_feet(); ++f)
      rows += stance[f] && stance_feet_before(stance, f) < 2 ? 3 : 0;
    problems_[mask] = std::make_unique<MaskProblem>(nv_ + 3 * ns, rows, 5 * ns + m_->nu);
  }
  return *problems_[mask];
}

WholeBodyController::Summary WholeBodyController::compute(const mjData* d, const Reference& ref,
                                                          double* ctrl) {
  const auto t0 = std::chrono::steady_clock::now();
  Summary sum;
  if (!reference_fits(ref, &sum.message)) return sum;
  model_at(d, ref.stance);
  MaskProblem& P = problem_for(ref.stance);
  P.H.setZero();
  P.g.setZero();
  P.A.setZero();
  P.C.setZero();
  add_tasks(d, ref, &P);
  const int ns = add_stance(ref, &P);
  add_torque_limits(ref, ns, &P);
  solve_into(ns, &P, &sum, ctrl);
  sum.solve_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

// Whether ref has an entry for every foot and joint (and the swing feet's references).
bool WholeBodyController::reference_fits(const Reference& ref, std::string* why) const {
  const int nf = num_feet(), nj = nv_ - 6;
  if (static_cast<int>(ref.stance.size()) != nf || static_cast<int>(ref.forces.size()) != nf ||
      ref.joints.size() != nj || ref.joint_velocities.size() != nj) {
    *why = "the reference does not match the controller's feet and joints";
    return false;
  }
  const bool any_swing = [&] {
    for (bool s : ref.stance)
      if (!s) return true;
    return false;
  }();
  if (any_swing && (static_cast<int>(ref.foot_positions.size()) != nf ||
                    static_cast<int>(ref.foot_velocities.size()) != nf ||
                    static_cast<int>(ref.foot_accelerations.size()) != nf)) {
    *why = "swing feet need position, velocity and acceleration references";
    return false;
  }
  return true;
}

// The model at d's state: M, h, the feet's Jacobians and Jdot qd.
void WholeBodyController::model_at(const mjData* d, const std::vector<bool>& stance) {
  const int nf = num_feet();
  mj_fullM(m_, M_.data(), d->qM);  // row-major, but M is symmetric
  // M qacc + bias = passive (joint damping, springs) + actuation + contact: damping is known.
  for (int i = 0; i < nv_; ++i) {
    h_[i] = d->qfrc_bias[i] - d->qfrc_passive[i];
    qd_[i] = d->qvel[i];
  }
  mju_copy(scratch_->qpos, d->qpos, m_->nq);
  mj_integratePos(m_, scratch_->qpos, d->qvel, kJdotStep);
  mj_kinematics(m_, scratch_);
  mj_comPos(m_, scratch_);
  // Jdot qd = (J(q + h qd) - J(q)) qd / h, as two products (no 3 x nv temporary per tick).
  auto jdot_qd = [&](const std::vector<double>& shifted, const Eigen::MatrixXd& J,
                     Eigen::Vector3d* bias) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < nv_; ++c) J2_(r, c) = shifted[r * nv_ + c];
    bias->noalias() = J2_ * qd_;
    bias->noalias() -= J * qd_;
    *bias /= kJdotStep;
  };
  auto copy = [&](const std::vector<double>& from, Eigen::MatrixXd* to) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < nv_; ++c) (*to)(r, c) = from[r * nv_ + c];
  };
  for (int f = 0; f < nf; ++f) {
    // The rotation only where a body's second stance point holds it.
    double* jacr = stance[f] && stance_feet_before(stance, f) == 1 ? jacr_.data() : nullptr;
    mj_jacSite(m_, d, jac_.data(), jacr, sites_[f]);
    copy(jac_, &J_[f]);
    if (jacr) copy(jacr_, &Jr_[f]);
    mj_jacSite(m_, scratch_, jac_.data(), jacr, sites_[f]);
    jdot_qd(jac_, J_[f], &bias_[f]);
    if (jacr) jdot_qd(jacr_, Jr_[f], &bias_r_[f]);
  }
}

// The weighted tasks: base position and orientation, posture, swing feet, regularization.
void WholeBodyController::add_tasks(const mjData* d, const Reference& ref, MaskProblem* problem) {
  MaskProblem& P = *problem;
  const int nf = num_feet(), nj = nv_ - 6;
  // Weighted task rows: w |T x - t|^2 adds w T^T T to H and -w T^T t to g. Tasks act on the
  // accelerations; `select` is the task qdd[i0 .. i0 + n) = t.
  auto task = [&](double w, const Eigen::MatrixXd& T, const Eigen::Vector3d& t) {
    P.H.topLeftCorner(nv_, nv_).noalias() += w * T.transpose() * T;
    P.g.head(nv_).noalias() -= w * T.transpose() * t;
  };
  auto select = [&](double w, int i0, int n, auto value_at) {
    for (int i = 0; i < n; ++i) {
      P.H(i0 + i, i0 + i) += w;
      P.g[i0 + i] -= w * value_at(i);
    }
  };

  // Base position (world) and orientation (qacc[3..6] is the body-frame angular acceleration).
  const Eigen::Vector3d p(d->qpos[0], d->qpos[1], d->qpos[2]);
  const Eigen::Quaterniond q(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d v(d->qvel[0], d->qvel[1], d->qvel[2]);
  const Eigen::Vector3d w_world = R * Eigen::Vector3d(d->qvel[3], d->qvel[4], d->qvel[5]);
  const Eigen::Vector3d a_des = ref.base_acceleration + options_.kp_base * (ref.base_position - p) +
                                options_.kd_base * (ref.base_velocity - v);
  const Eigen::AngleAxisd err(ref.base_orientation.normalized() * q.normalized().conjugate());
  const Eigen::Vector3d e = err.angle() * err.axis();
  const Eigen::Vector3d alpha_b =
      R.transpose() * (options_.kp_orientation * e +
                       options_.kd_orientation * (ref.base_angular_velocity - w_world));
  select(options_.w_base, 0, 3, [&](int i) { return a_des[i]; });
  select(options_.w_orientation, 3, 3, [&](int i) { return alpha_b[i]; });
  // Joint posture.
  select(options_.w_posture, 6, nj, [&](int j) {
    return options_.kp_posture * (ref.joints[j] - d->qpos[7 + j]) +
           options_.kd_posture * (ref.joint_velocities[j] - d->qvel[6 + j]);
  });
  // Swing feet: J qdd + Jdot qd = the PD acceleration.
  for (int f = 0; f < nf; ++f) {
    if (ref.stance[f]) continue;
    const Eigen::Vector3d pf(d->site_xpos[3 * sites_[f]], d->site_xpos[3 * sites_[f] + 1],
                             d->site_xpos[3 * sites_[f] + 2]);
    const Eigen::Vector3d vf = J_[f] * qd_;
    const Eigen::Vector3d af = ref.foot_accelerations[f] +
                               options_.kp_swing * (ref.foot_positions[f] - pf) +
                               options_.kd_swing * (ref.foot_velocities[f] - vf);
    task(options_.w_swing, J_[f], af - bias_[f]);
  }
  P.H.diagonal().array() += options_.w_regularization;
}

// Stance feet: forces towards the reference, the floating-base rows, no acceleration,
// friction and the normal-force range. Returns the number of stance feet.
int WholeBodyController::add_stance(const Reference& ref, MaskProblem* problem) {
  MaskProblem& P = *problem;
  const int nf = num_feet();
  P.A.topLeftCorner(6, nv_) = M_.topRows(6);
  P.b.head(6) = -h_.head(6);
  const double mu = options_.friction;
  int k = 0, row_eq = 6;
  for (int f = 0; f < nf; ++f) {
    if (!ref.stance[f]) continue;
    const int col = nv_ + 3 * k;
    P.H.block(col, col, 3, 3).diagonal().array() += options_.w_force;
    P.g.segment(col, 3) -= options_.w_force * ref.forces[f];
    P.A.block(0, col, 6, 3) = -J_[f].leftCols(6).transpose();
    const int before = stance_feet_before(ref.stance, f);
    if (before < 2) {
      P.A.block(row_eq, 0, 3, nv_) = before == 0 ? J_[f] : Jr_[f];
      P.b.segment(row_eq, 3) = before == 0 ? -bias_[f] : -bias_r_[f];
      row_eq += 3;
    }
    const int row = 5 * k;
    const double signs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (int s = 0; s < 4; ++s) {
      P.C(row + s, col) = signs[s][0];
      P.C(row + s, col + 1) = signs[s][1];
      P.C(row + s, col + 2) = -mu;
      P.lo[row + s] = -kInfinity;
      P.hi[row + s] = 0.0;
    }
    P.C(row + 4, col + 2) = 1.0;
    P.lo[row + 4] = 0.0;
    P.hi[row + 4] = options_.max_force;
    ++k;
  }
  return k;
}

// Torque limits: tau_dof = M_dof qdd + h_dof - sum J_i(:, dof)^T f_i, in rows 5 ns on of C.
void WholeBodyController::add_torque_limits(const Reference& ref, int ns, MaskProblem* problem) {
  MaskProblem& P = *problem;
  const int nf = num_feet();
  for (int a = 0; a < m_->nu; ++a) {
    const int dof = actuator_dof_[a], row = 5 * ns + a;
    P.C.row(row).head(nv_) = M_.row(dof);
    int kk = 0;
    for (int f = 0; f < nf; ++f) {
      if (!ref.stance[f]) continue;
      P.C.block(row, nv_ + 3 * kk, 1, 3) = -J_[f].col(dof).transpose();
      ++kk;
    }
    P.lo[row] = lo_tau_[a] - h_[dof];
    P.hi[row] = hi_tau_[a] - h_[dof];
  }
}

// The QP (again without the torque limits if they make it infeasible), and the torques.
void WholeBodyController::solve_into(int ns, MaskProblem* problem, Summary* out, double* ctrl) {
  MaskProblem& P = *problem;
  Summary& sum = *out;
  qp::DenseQp::Summary s = P.qp.solve(P.H, P.g, P.A, P.b, P.C, P.lo, P.hi, &P.x);
  if (s.status == qp::DenseQp::Status::kInfeasible) {
    // The torque limits cannot be met with the feet and base as asked: solve without them
    // and clip the torques (reported), rather than leave the robot without a command.
    for (int a = 0; a < m_->nu; ++a) {
      P.lo[5 * ns + a] = -kInfinity;
      P.hi[5 * ns + a] = kInfinity;
    }
    const int first = s.iterations;
    s = P.qp.solve(P.H, P.g, P.A, P.b, P.C, P.lo, P.hi, &P.x);
    s.iterations += first;
    sum.torque_limits_relaxed = s.status == qp::DenseQp::Status::kSolved;
  }
  sum.status = s.status;
  sum.message = s.message;
  sum.qp_iterations = s.iterations;
  if (s.status == qp::DenseQp::Status::kSolved) {
    x_ = P.x;
    for (int a = 0; a < m_->nu; ++a) {
      const double tau = P.C.row(5 * ns + a).dot(P.x) + h_[actuator_dof_[a]];
      ctrl[a] = std::clamp(tau, lo_tau_[a], hi_tau_[a]) / gear_[a];
    }
  }
}

}  // namespace galileo::sim
