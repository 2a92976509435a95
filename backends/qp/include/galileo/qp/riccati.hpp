#pragma once

// The classical Riccati recursion for the equality-constrained stage LQ [Rao, Wright &
// Rawlings, JOTA 99(3), 1998]:
//
//   minimize  sum_k 1/2 z_k^T H_k z_k + g_k^T z_k,   z_k = (u_k, x_k)
//   subject to x_{k+1} = A_k x_k + B_k u_k + b_k,
//
// with H_k = [R S; S^T Q] over (u, x). This is the Newton system of the interior-point QP
// solver once its inequalities are folded into H and g (ocp_ipm.hpp). A free initial
// state (nx_0 > 0) is solved from P_0 x_0 = -p_0. Cost per factorization is linear in N:
// one nu x nu Cholesky per stage. Workspaces (the Cholesky factors included) are sized at
// construction: factorize() and solve() allocate nothing.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "galileo/qp/ocp_qp.hpp"

namespace galileo::qp {

class Riccati {
 public:
  struct Options {
    /// On a failed pivot, add delta I to every control block (and to P_0) and start again,
    /// delta growing from initial_regularization by `growth` per attempt (HPIPM's fallback).
    bool regularize = true;
    double initial_regularization = 1e-8;
    double growth = 100.0;
    int max_attempts = 8;
    /// A pivot ratio (a Cholesky pivot over the diagonal entry it started from) below this
    /// is reported (kIllConditioned). Only a non-positive pivot fails: under the IPM's
    /// Sigma a rank-one term can dwarf the rest of a block and still leave it well posed.
    double ill_conditioned_pivot = 1e-9;
  };
  enum class Status {
    kOk,
    kIllConditioned,  ///< solved, but a pivot ratio is below ill_conditioned_pivot
    kRegularized,     ///< solved a modified system: regularization delta was added
    kSingular,        ///< a pivot failed and regularization was off or did not help
  };
  struct Summary {
    Status status = Status::kSingular;
    double regularization = 0.0;  ///< delta of the accepted attempt
    double pivot_ratio = 0.0;     ///< smallest over all stages
    int stage = -1;               ///< where the last failed pivot was (kSingular)
    std::string message;
  };

  /// Sizes from qp; its A and B are read by factorize().
  explicit Riccati(const OcpQp& qp);
  Riccati(const OcpQp& qp, Options options);

  /// Factorizes with the stage Hessians H[k] ((nu+nx) square, symmetric; only the lower
  /// triangle is read) and qp's dynamics.
  Summary factorize(const OcpQp& qp, const std::vector<Eigen::MatrixXd>& H);
  /// The same into *summary, whose message keeps its capacity: with room reserved for it
  /// (kMessageCapacity), a regularized or failed factorization allocates nothing either.
  void factorize(const OcpQp& qp, const std::vector<Eigen::MatrixXd>& H, Summary* summary);
  static constexpr std::size_t kMessageCapacity = 256;
  /// Solves with gradients g[k] (nu+nx) and dynamics offsets b[k] after a successful
  /// factorize(); out must be sized for qp (OcpQpSolution::resize).
  void solve(const OcpQp& qp, const std::vector<Eigen::VectorXd>& g,
             const std::vector<Eigen::VectorXd>& b, OcpQpSolution* out);

  static std::string to_string(Status s);
  /// Copies the strict lower triangle of the square *M into its upper one: a block whose
  /// lower triangle alone was computed becomes exactly symmetric.
  static void mirror_lower(Eigen::MatrixXd* M);

 private:
  bool factorize_once(const OcpQp& qp, const std::vector<Eigen::MatrixXd>& H, double delta,
                      Summary* summary);
  // The Cholesky factor L of M's lower triangle (the rest is neither read nor written), in
  // place, left-looking: at 48 controls 3.5 us against Eigen's blocked LLT's 5.8 (whose block
  // updates, copy and l1 norm cost more than they save at this size). *ratio: the least pivot
  // over the diagonal entry it started from. False if a pivot is not positive.
  static bool cholesky(Eigen::MatrixXd* M, double* ratio);

  Options options_;
  std::vector<int> nx_, nu_;
  // After factorize(), Re_[k]'s lower triangle holds L (R_e = L L^T), Qe_[0]'s that of P_0
  // when nx_0 > 0, and Se_ Y = L^-1 S_e; after solve()'s backward pass, k_ holds w = -L^-1 s_e.
  std::vector<Eigen::MatrixXd> P_, Re_, Se_, Qe_, PA_, PB_;
  std::vector<Eigen::VectorXd> p_, k_, h_, se_, qe_;
};

}  // namespace galileo::qp
