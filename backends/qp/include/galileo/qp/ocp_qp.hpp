#pragma once

// The stage-structured QP of optimal control (the form of HPIPM's OCP QP, Frison & Diehl,
// IFAC 2020). Stages k = 0..N carry z_k = (u_k, x_k):
//
//   minimize   sum_k 1/2 [u;x]^T [R S; S^T Q] [u;x] + r^T u + q^T x
//   subject to x_{k+1} = A_k x_k + B_k u_k + b_k              (k < N)
//              lbu_k <= u_k <= ubu_k,   lbx_k <= x_k <= ubx_k  (entrywise; +-inf: no side)
//              lg_k <= C_k x_k + D_k u_k <= ug_k               (general rows)
//
// Sizes may differ per stage; nx_0 = 0 is the form with the initial state eliminated, and
// the last stage often has nu_N = 0. S is nu x nx. The last stage has no A, B, b.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace galileo::qp {

struct OcpQpStage {
  Eigen::MatrixXd Q, S, R;  ///< nx x nx, nu x nx, nu x nu; Q and R symmetric
  Eigen::VectorXd q, r;
  Eigen::MatrixXd A, B;  ///< nx_{k+1} x nx, nx_{k+1} x nu (empty at the last stage)
  Eigen::VectorXd b;
  Eigen::VectorXd lbx, ubx, lbu, ubu;
  Eigen::MatrixXd C, D;  ///< ng x nx, ng x nu
  Eigen::VectorXd lg, ug;

  int nx() const { return static_cast<int>(q.size()); }
  int nu() const { return static_cast<int>(r.size()); }
  int ng() const { return static_cast<int>(lg.size()); }

  /// A stage of the given sizes with zero cost, no bounds, no general rows and zero
  /// dynamics to a next stage of nx_next states (0 at the last stage).
  static OcpQpStage zero(int nx, int nu, int nx_next, int ng = 0);
};

struct OcpQp {
  std::vector<OcpQpStage> stages;  ///< N + 1 stages

  int horizon() const { return static_cast<int>(stages.size()) - 1; }
  /// Empty when sizes agree, all numbers are finite (bounds may be infinite) and no lower
  /// bound exceeds its upper bound; else what is wrong and at which stage.
  std::string check() const;
  /// check() without the pass over every matrix entry for non-finite numbers: what a solver
  /// needs before it starts (a non-finite entry then makes its solve fail, see OcpIpm).
  std::string check_sizes_and_bounds() const;
};

/// The primal-dual point of an OcpQp, with the multipliers of the Lagrangian
///   cost + sum_k pi_k^T (A_k x_k + B_k u_k + b_k - x_{k+1})
///        + lam_u_k^T u_k + lam_x_k^T x_k + lam_g_k^T (C_k x_k + D_k u_k),
/// where a row's multiplier is lambda_upper - lambda_lower (>= 0 at an active upper side,
/// <= 0 at an active lower side, 0 where inactive).
struct OcpQpSolution {
  std::vector<Eigen::VectorXd> u, x, pi;
  std::vector<Eigen::VectorXd> lam_u, lam_x, lam_g;

  /// Sized for qp, all zero.
  void resize(const OcpQp& qp);
  /// Whether every vector has qp's sizes (as resize(qp) makes them).
  bool fits(const OcpQp& qp) const;
  /// Stage k takes stage from[k]'s values where from[k] > k and their sizes agree (others
  /// keep their own): the warm start of a horizon that moved on by from[k] - k stages. In
  /// place, without allocating; returns how many stages moved.
  int carry(const std::vector<int>& from);
};

/// The cost of (u, x) in qp. Its products are temporaries: not for inner loops.
double objective(const OcpQp& qp, const OcpQpSolution& s);

}  // namespace galileo::qp
