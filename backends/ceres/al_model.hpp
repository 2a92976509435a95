#pragma once

// The inner problem of the augmented Lagrangian (augmented_lagrangian.hpp) as a sparse
// Ceres least-squares problem over z = (x, then the slacks). It keeps the NLP's sparsity
// with one parameter block per scalar of z (all in one contiguous array) and one residual
// block per row, over only the variables of that row. The whole NLP is evaluated once per
// point in a ceres::EvaluationCallback (AlModel), and each CostFunction copies its row out
// of that cache. Ceres 2.1 (internal/ceres/program_evaluator.h) copies the evaluation point
// into the user's parameter memory before PrepareForEvaluation, so the cache evaluates at
// that array; it recomputes only when the array differs from the point cached
// (new_evaluation_point false always means the same point). A failed evaluation makes the
// cost functions return false: Ceres rejects that step and shrinks its trust region.
// Residual blocks:
//  - Least-squares costs (Nlp::num_residuals() > 0): one block per residual r_i, exact
//    Gauss-Newton curvature.
//  - Constraints: c_j = sqrt(rho) (h_j + lambda_j / rho).
//  - The rest of the objective, f_rest = f - 1/2 |r|^2: costs that are not sums of squares
//    (minimum time, linear costs). This is the documented answer for them, and such problems
//    converge more slowly than on ipopt: one residual r0 = sqrt(2 (f_rest - shift)), so that
//    1/2 r0^2 = f_rest - shift exactly in value and gradient, with only rank-one
//    Gauss-Newton curvature. A point with f_rest <= shift makes r0 fail, so Ceres rejects
//    the step (the outer loop moves the shift). r0 uses the support of grad f_rest, found
//    from its nonzeros at the initial point and at a perturbed one; a later nonzero
//    elsewhere rebuilds the problem with the larger support and voids that inner solve's
//    convergence. An f_rest with empty support (constant) needs no r0.
//  - Curvature rows (curvature: lagrangian, the default). Gauss-Newton drops the residuals'
//    second derivatives, which here are the Lagrangian Hessian terms
//      W = sum_j (lambda_j + rho h_j) grad^2 g_j + grad^2 f - J_r^T J_r
//    (grad^2 f only when there is an f_rest: a pure least-squares objective keeps plain
//    Gauss-Newton). They are the only curvature of minimum-time and linear-cost problems
//    along the constraints; without them (curvature: gauss_newton) the brachistochrone and
//    Bryson-Denham run out of iterations. W comes from Nlp::hessian, is made positive
//    semidefinite by a Gershgorin shift of its diagonal (on the diagonally scaled matrix),
//    and is written exactly as a sum of rank-one terms, one per structural nonzero:
//    |w_ij| (t e_i + sign(w_ij) e_j / t)(...)^T plus what is left on the diagonal. Each term
//    is a residual block whose value is always 0 and whose Jacobian is that factor, so cost
//    and gradient stay exact and only the Levenberg-Marquardt model gains the curvature (a
//    projected trust-region Newton method).

#include <ceres/evaluation_callback.h>
#include <ceres/problem.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "galileo/core/constants.hpp"
#include "galileo/core/nlp.hpp"

namespace galileo::ceres_backend {

// A bound at or beyond this magnitude is no bound (Ipopt's convention, used by some models).
constexpr double kNoBound = 1e19;

inline bool has_bound(double b) { return std::isfinite(b) && std::fabs(b) < kNoBound; }

// Triplets grouped by row with duplicates merged: row r owns the unique variables
// vars[start[r] .. start[r + 1]) (ascending), and raw triplet k adds into values[slot[k]].
struct SparseRows {
  std::vector<int> start, vars, slot;
  std::vector<double> values;

  void build(int rows, int cols, const std::vector<int>& r, const std::vector<int>& c,
             const std::string& what);
  void gather(const std::vector<double>& raw);
};

// The Lagrangian-Hessian terms Gauss-Newton misses, as rank-one factors (see the file
// comment). Entry e couples variables first[e] >= second[e] (a diagonal entry when equal).
struct Curvature {
  std::vector<int> first, second;
  std::vector<int> hess_slot;             // raw Hessian triplet -> entry
  std::vector<int> gn_entry, gn_a, gn_b;  // J_r^T J_r products: entry, residual-Jacobian slots
  std::vector<double> value, w_first, w_second;

  void build(int n, const std::vector<int>& hr, const std::vector<int>& hc, const SparseRows& rjac);
  // W from the Hessian values (with grad^2 f when with_objective; then J_r^T J_r, which
  // Gauss-Newton has already, comes off), then its factor weights.
  void update(int n, const std::vector<double>& hess, const SparseRows& rjac, bool with_objective);
};

// The NLP evaluated once per point, and the augmented-Lagrangian parameters.
class AlModel final : public ceres::EvaluationCallback {
 public:
  AlModel(TimedNlp& nlp, bool lagrangian_curvature);

  // ---- structure ----
  int num_active_rows() const { return static_cast<int>(row_.size()); }
  int nlp_row(int t) const { return row_[t]; }
  int slack(int t) const { return slack_[t]; }
  const SparseRows& jacobian() const { return jac_; }
  const SparseRows& residual_jacobian() const { return rjac_; }
  const Curvature& curvature() const { return curv_; }
  const std::vector<int>& objective_support() const { return support_; }

  // Starting point: x0 moved into its bounds, slacks at g(x0) moved into theirs.
  bool start();

  // The curvature rows depend on lambda and rho: recompute them at the next evaluation.
  void parameters_changed() { derivs_fresh = false; }

  // Evaluates at z (values and derivatives) unless the cache already holds that point.
  bool evaluate_here() {
    PrepareForEvaluation(true, false);
    return values_ok && derivs_ok;
  }

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

  // What the last evaluation that threw said (exceptions must not cross Ceres's frames).
  const std::string& exception_message() const { return exception_message_; }

  // Largest violation of g_L <= g <= g_U at the cached point (bounds hold by construction).
  double violation() const;
  double max_abs_h() const;

  // Variables found outside the objective support since the last rebuild (see file comment).
  bool support_grew() const { return !pending_.empty(); }
  void adopt_pending_support();

  // ---- bounds of z (x, then the slacks) ----
  bool lower(int i, double* b) const { return bound(zl_[i], b); }
  bool upper(int i, double* b) const { return bound(zu_[i], b); }
  bool fixed(int i) const { return has_bound(zl_[i]) && zl_[i] == zu_[i]; }
  bool at_lower(int i) const { return has_bound(zl_[i]) && z[i] <= zl_[i]; }
  bool at_upper(int i) const { return has_bound(zu_[i]) && z[i] >= zu_[i]; }
  // At a bound with the augmented Lagrangian's gradient pointing out of the box.
  bool pushes_out(int i) const {
    return (at_lower(i) && al_grad[i] > 0) || (at_upper(i) && al_grad[i] < 0);
  }
  // At a bound with descent into the box by more than tol (a wrong active bound).
  bool pulls_in(int i, double tol) const {
    return (at_lower(i) && al_grad[i] < -tol) || (at_upper(i) && al_grad[i] > tol);
  }
  void move_to_bound(int i) { z[i] = at_lower(i) ? zl_[i] : zu_[i]; }

  // Largest component of the inner cost's gradient projected on the box: how far the last
  // derivatives are from a stationary point of the inner problem.
  double projected_gradient() const;

  const int n, m, nr;
  const bool use_curvature;
  std::vector<double> xl, xu, gl, gu;
  std::vector<double> z;  // Ceres's parameter memory: x, then the slacks

  // Augmented-Lagrangian parameters, read by the cost functions.
  double rho = 1.0;
  double shift = 0.0;
  std::vector<double> lambda;

  // The cache.
  bool values_ok = false, derivs_ok = false, derivs_fresh = false;
  bool failed_with_jacobians = false;
  double f = kNaN, f_rest = kNaN;
  std::vector<double> accepted_z;
  double accepted_f = kNaN, accepted_violation = kNaN;
  std::vector<double> g, r, grad, grad_rest, h;
  std::vector<double> al_grad;  // gradient of the inner cost over z, at the last derivatives

 private:
  static double clamp(double v, double lo, double hi) {
    if (has_bound(lo)) v = std::max(v, lo);
    if (has_bound(hi)) v = std::min(v, hi);
    return v;
  }
  static bool bound(double v, double* b) {
    *b = v;
    return has_bound(v);
  }

  void check_bounds() const;
  void build_rows();
  void build_structures();
  bool evaluate_values();
  bool evaluate_derivatives();
  void update_al_gradient();
  template <class F>
  bool guarded(const F& evaluate);
  double support_threshold() const;
  void note_support_growth();
  void detect_support();
  void mark_support();

  TimedNlp& nlp_;
  std::vector<int> row_;    // active row t -> NLP constraint row
  std::vector<int> slack_;  // active row t -> index of its slack in z, -1 for equalities
  int num_slacks_ = 0;
  SparseRows jac_, rjac_;
  Curvature curv_;
  std::vector<double> zl_, zu_;  // bounds of z
  std::vector<double> jac_raw_, rjac_raw_, hess_raw_, mu_, last_z_;
  std::vector<int> support_, pending_;
  std::vector<char> in_support_;
  bool support_detected_ = false;
  std::string exception_message_;
};

// A Ceres problem over model.z with its bounds (variables fixed by them constant) and the
// residual blocks of the inner problem; *residual_blocks counts those (constant rows are
// left out). The model is its evaluation callback.
std::unique_ptr<ceres::Problem> make_problem(AlModel& model, int* residual_blocks);

}  // namespace galileo::ceres_backend
