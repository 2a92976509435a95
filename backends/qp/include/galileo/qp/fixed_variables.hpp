#pragma once

// The variables an OcpQp fixes by equal bounds (lbu_i == ubu_i, lbx_i == ubx_i), removed
// before the solve. An MPC's stage QP fixes many: a swinging foot's force, a standing foot's
// velocity, the measured initial state. Kept, each is an equality row whose regularized
// Sigma (OcpIpm::Options::equality_regularization) is 1e8 in the recursion; removed, the
// stages are smaller and the recursion works on the free variables only.
//
// With f the free and c the fixed entries of a stage's z = (u, x), and z_c their values:
//   cost      1/2 z_f^T H_ff z_f + (h_f + H_fc z_c)^T z_f                    (+ constant)
//   dynamics  the rows to free next states keep A, B on z_f and move the fixed part into b;
//             a row to a fixed next state j becomes a general equality row of its stage,
//             [A B]_j z_f = x_{k+1,j} - b_j - [A B]_jc z_c, whose multiplier is pi_j
//   rows      C, D on z_f; the fixed part moves into the bounds. Rows on fixed entries only
//             are numbers (constant_violation()): dropped, or kept without bounds.
// The fixed variables' bound multipliers then follow from the full QP's stationarity at the
// expanded point (OcpIpm::solve's sign convention).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "galileo/qp/ocp_qp.hpp"

namespace galileo::qp {

class FixedVariables {
 public:
  /// The pattern of qp's fixed variables (qp must pass OcpQp::check) and the reduced QP,
  /// sized for it.
  explicit FixedVariables(const OcpQp& qp);

  /// Takes qp's pattern (the same number of stages). False when the reduced QP's sizes
  /// changed: then it was resized (which allocates) and a solver made for the old reduced
  /// QP must be remade. True when only which entries are fixed moved (an MPC's horizon
  /// shifting along its contact schedule), without allocating.
  bool update_pattern(const OcpQp& qp);
  /// Whether qp fixes exactly the entries of the current pattern.
  bool matches(const OcpQp& qp) const;

  /// The reduced QP from qp's values, in place (allocates nothing). qp must match().
  void reduce(const OcpQp& qp);
  const OcpQp& reduced() const { return reduced_; }

  /// The full solution from the reduced QP's: fixed entries at their values, pi of the rows
  /// to fixed next states from their general rows, the fixed entries' bound multipliers from
  /// stationarity. Allocates nothing when *full fits qp.
  void expand(const OcpQp& qp, const OcpQpSolution& r, OcpQpSolution* full) const;
  /// The reduced QP's part of a full solution (a warm start for the reduced solve).
  /// Allocates nothing when *r fits reduced().
  void restrict(const OcpQpSolution& full, OcpQpSolution* r) const;

  /// Fixed entries over all stages.
  int num_fixed() const { return num_fixed_; }
  /// Rows on fixed entries only are numbers: left out of the reduced QP (a stage without free
  /// entries keeps no rows) or kept without bounds (a row whose free entries' coefficients
  /// are all zero). How far the last reduce() found them outside their bounds (> 0: qp is
  /// infeasible).
  double constant_violation() const { return constant_violation_; }

 private:
  struct Pattern {
    std::vector<int> fu, cu, fx, cx;  // free and fixed entries of u and x
  };
  static bool has_free(const Pattern& p) { return !p.fu.empty() || !p.fx.empty(); }
  static void split(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, std::vector<int>* free,
                    std::vector<int>* fixed);
  void size_reduced(const OcpQp& qp);
  struct ReducedSizes {
    int nx, nu, nx_next, ng;
  };
  ReducedSizes reduced_sizes(const OcpQp& qp, std::size_t k) const;
  // reduce()'s pieces for stage k; next_fixed: b + A x_c + B u_c over the next stage's states.
  void reduce_cost(const OcpQp& qp, std::size_t k);
  void reduce_rows(const OcpQp& qp, std::size_t k,
                   const Eigen::Ref<const Eigen::VectorXd>& next_fixed);
  void reduce_dynamics(const OcpQp& qp, std::size_t k,
                       const Eigen::Ref<const Eigen::VectorXd>& next_fixed);
  void constant_rows(const OcpQp& qp, std::size_t k,
                     const Eigen::Ref<const Eigen::VectorXd>& next_fixed);
  void set_row_bounds(int i, double fixed_part, double lo, double hi, OcpQpStage* r);
  Eigen::VectorBlock<Eigen::VectorXd> fixed_rows(const OcpQpStage& q, const Pattern& p,
                                                 std::size_t k);
  Eigen::VectorBlock<Eigen::VectorXd> fixed_dynamics(const OcpQpStage& q, const Pattern& p,
                                                     std::size_t k);

  std::vector<Pattern> pattern_;
  std::vector<Eigen::VectorXd> uc_, xc_;  // the fixed entries' values
  // The fixed entries' parts over a stage's controls, states, next states and rows.
  Eigen::VectorXd work_u_, work_x_, work_n_, work_g_;
  OcpQp reduced_;
  int num_fixed_ = 0;
  double constant_violation_ = 0.0;
};

}  // namespace galileo::qp
