#pragma once

// A dense, strictly convex QP solver for the whole-body controller (Debian packages no
// QP library). The dual active-set method of Goldfarb and Idnani (1983,
// "A numerically stable dual method for solving strictly convex quadratic programs",
// Math. Programming 27): start from the unconstrained minimum, add the most violated
// constraint, and keep the active set dual feasible, with G^-1 represented by J = L^-T and
// the active normals by an upper-triangular R updated with Givens rotations. A few dozen
// variables and constraints per control tick; nothing allocates after construction.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <vector>

namespace galileo::qp {

/// min 1/2 x^T H x + g^T x   s.t.   A x = b,   lower <= C x <= upper
/// with H symmetric positive definite (n x n), A (n_eq x n), C (n_in x n); infinite entries of
/// lower and upper are absent sides.
class DenseQp {
 public:
  struct Options {
    int max_iterations = 0;   ///< active-set changes; 0: 10 (n + n_eq + 2 n_in) + 10
    double tolerance = 1e-9;  ///< constraint violation accepted, scaled by 1 + |b_i|
  };
  enum class Status { kSolved, kInfeasible, kNotConvex, kMaxIterations, kInvalid };
  struct Summary {
    Status status = Status::kInvalid;
    int iterations = 0;
    int active = 0;  ///< active constraints at the end, equalities included
    double objective = 0.0;
    std::string message;
  };

  DenseQp(int n, int n_eq, int n_in);

  /// Solves into x (size n). Multipliers afterwards: equality_multipliers() (y, with
  /// H x + g = A^T y + C^T z at the solution) and inequality_multipliers() (z: >= 0 where the
  /// lower side is active, <= 0 where the upper one is).
  Summary solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& A,
                const Eigen::VectorXd& b, const Eigen::MatrixXd& C, const Eigen::VectorXd& lower,
                const Eigen::VectorXd& upper, Eigen::VectorXd* x);
  const Eigen::VectorXd& equality_multipliers() const { return y_; }
  const Eigen::VectorXd& inequality_multipliers() const { return z_; }
  Options& options() { return options_; }

  static std::string to_string(Status s);

 private:
  // Constraint j of the internal list: equalities 0..n_eq-1 (n_j^T x = b_j), then one-sided
  // inequalities sigma_j c_i^T x >= sigma_j bound (sigma = +1 lower side, -1 upper side).
  double normal_dot(int j, const Eigen::VectorXd& v) const;
  void normal(int j, Eigen::VectorXd* out) const;
  double rhs(int j) const;
  bool add_to_active(int j);     // false if n_j depends on the active normals
  void drop_from_active(int k);  // k: position in the active list
  void step_directions(int j);   // d = J^T n_j, z = J2 d2, r = R^-1 d1

  int n_, n_eq_, n_in_;
  Options options_;
  const Eigen::MatrixXd* A_ = nullptr;
  const Eigen::VectorXd* b_ = nullptr;
  const Eigen::MatrixXd* C_ = nullptr;
  const Eigen::VectorXd* lower_ = nullptr;
  const Eigen::VectorXd* upper_ = nullptr;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd d_, z_dir_, r_, u_, np_, y_, z_;
  std::vector<int> active_;  // internal constraint indices, in R's column order
  std::vector<char> is_active_;
  int q_ = 0;  // active count
};

}  // namespace galileo::qp
