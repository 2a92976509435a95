// Ceres Solver as a Galileo NLP backend: an augmented Lagrangian whose bound-constrained
// subproblems are sparse nonlinear least-squares problems, solved by Ceres's
// Levenberg-Marquardt trust-region minimizer. Ceres's headers stay in this file.
//
// Problem. The NLP  min f(x)  s.t.  x_L <= x <= x_U,  g_L <= g(x) <= g_U  becomes, per row j,
//   equality   (g_L == g_U):  h_j = g_j(x) - g_L,j
//   inequality (otherwise):   h_j = g_j(x) - s_j   with a slack s_j in [g_L,j, g_U,j]
// (rows free on both sides are dropped). Bounds on x and s are Ceres parameter bounds;
// variables with x_L == x_U are constant parameter blocks.
//
// Outer loop (PHR augmented Lagrangian). With penalty rho and multipliers lambda the inner
// problem is
//   min  1/2 |r(x)|^2 + (f_rest(x) - shift) + rho/2 |h(x, s) + lambda / rho|^2
// over the bounds; after it, lambda += rho h (clamped to +-1e12), and rho grows by
// penalty_growth (up to max_penalty) when max|h| is above constraint_tolerance and did not
// fall to violation_reduction times its previous value. The inner solve warm-starts from
// the last iterate and Ceres's last trust-region radius.
//  - kSuccess: max|h| <= constraint_tolerance (max|h| also covers complementarity: an
//    inactive inequality with lambda != 0 has s != g) and the inner solve converged: Ceres
//    reported CONVERGENCE, it did not end at the shift (below), no held bound is wrong.
//  - kInfeasible: the penalty is at its cap and max|h| has not fallen below 0.9 times its
//    previous value for two outer iterations. kAcceptable instead when that stalled
//    violation is at most acceptable_violation: constraint tolerances near roundoff are
//    below what differences of the least-squares cost resolve in double precision.
//  - kUnbounded: see the objective residual below.
//  - kMaxIterations (max_iterations inner iterations in all, or max_outer_iterations),
//    kTimeLimit, kInterrupted (on_iteration returned false, or options.interrupt), kFailure
//    (on_iteration threw), kEvaluationError (the NLP failed, or threw, at the initial point
//    or where Ceres needs derivatives: an accepted iterate), kNumericalError (Ceres failed),
//    kInvalidProblem (options, bounds or structures refused).
// Multipliers: lambda, in the f + lambda^T g convention (h and g differ by a constant or by
// s); they agree with Ipopt's.
//
// Inner problem: it keeps the NLP's sparsity with one parameter block per scalar (x, then
// the slacks, all in one contiguous array) and one residual block per row, over only the
// variables of that row. The whole NLP is evaluated once per point in a
// ceres::EvaluationCallback, and each CostFunction copies its row out of that cache.
// Ceres 2.1 (internal/ceres/program_evaluator.h) copies the evaluation point into the
// user's parameter memory before PrepareForEvaluation, so the cache evaluates at that array;
// it recomputes only when the array differs from the point cached (new_evaluation_point
// false always means the same point). A failed evaluation makes the cost functions return
// false: Ceres rejects that step and shrinks its trust region. Residual blocks:
//  - Least-squares costs (Nlp::num_residuals() > 0): one block per residual r_i, exact
//    Gauss-Newton curvature.
//  - Constraints: c_j = sqrt(rho) (h_j + lambda_j / rho).
//  - The rest of the objective, f_rest = f - 1/2 |r|^2: costs that are not sums of squares
//    (minimum time, linear costs). This is the documented answer for them, and such problems
//    converge more slowly than on ipopt: one residual r0 = sqrt(2 (f_rest - shift)), so that
//    1/2 r0^2 = f_rest - shift exactly in value and gradient, with only rank-one
//    Gauss-Newton curvature. Each outer iteration puts the shift max(1, |f_rest|) below
//    f_rest. A point with f_rest <= shift makes r0 fail, so Ceres rejects the step; an inner
//    solve that gets within a tenth of the gap above the shift is stopped (it is not
//    converged) and the next shift goes a hundred times further down. Eight such solves in
//    a row (a descent by over 1e14 times the objective's scale), f_rest < -1e20 or a gap
//    beyond 1e20 report kUnbounded: iterates that large are beyond what the least-squares
//    model resolves in double precision long before f_rest reaches -1e20. r0 uses the
//    support of grad f_rest, found from its nonzeros at the initial point and at a perturbed
//    one; a later nonzero elsewhere rebuilds the problem with the larger support and voids
//    that inner solve's convergence. An f_rest with empty support (constant) needs no r0.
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
// Active bounds: Ceres's projected steps handle an active bound poorly (the step of the
// free variables is computed as if the bounded one could still move), so a variable at a
// bound whose gradient points out of the box is held constant: the Ceres solve is stopped
// when one reaches such a bound and restarted with it held (at most 50 times per inner
// problem); a held variable whose gradient points inward by more than the gradient
// tolerance is released, and the inner problem only counts as converged when none does.
//
// Options (backend_options; validate() refuses unknown keys, naming the nearest, and bad
// values, with their location): max_outer_iterations (100), initial_penalty (10),
// penalty_growth (10), max_penalty (1e10), violation_reduction (0.25), acceptable_violation
// (1e-6), inner_max_iterations (500, per Ceres solve), linear_solver
// (sparse_normal_cholesky with SuiteSparse | dense_qr | dense_normal_cholesky), curvature
// (lagrangian | gauss_newton), and the inner Ceres tolerances gradient_tolerance (default
// SolverOptions::tolerance), function_tolerance (default max(tolerance^2, 1e-15)) and
// parameter_tolerance (default max(tolerance / 100, 1e-15)).
// Generic options: max_iterations caps the inner (Ceres) iterations of all solves; the
// time limit bounds each Ceres solve (max_solver_time_in_seconds) and is checked at every
// iteration; on_iteration is called once per Ceres iteration (iteration = running count,
// objective = f and primal_infeasibility = the constraint violation at Ceres's current
// iterate, dual_infeasibility = Ceres's projected gradient norm, no barrier parameter);
// verbosity 2 prints Ceres's log and one line per outer iteration.
#include <ceres/cost_function.h>
#include <ceres/evaluation_callback.h>
#include <ceres/iteration_callback.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <ceres/types.h>
#include <ceres/version.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <galileo/plugin/plugin.hpp>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "galileo/core/backend_base.hpp"
#include "galileo/core/error.hpp"
#include <galileo/core/constants.hpp>

namespace {

using galileo::Config;
using galileo::IterationInfo;
using galileo::Nlp;
using galileo::SolverOptions;
using galileo::SolverStatus;
using Clock = galileo::NlpBackendBase::Clock;

// A bound at or beyond this magnitude is no bound (Ipopt's convention, used by some models).
constexpr double kNoBound = 1e19;
constexpr double kUnboundedObjective = -1e20;
constexpr double kMaxMultiplier = 1e12;
// The shift moving 100x further this many times in a row (a descent by more than 1e14 times
// the objective's scale) counts as unbounded: iterates that large are beyond what the
// least-squares model resolves in double precision long before f_rest reaches -1e20.
constexpr int kMaxShiftHits = 8;
// An inner solve ending within this fraction of the gap above the shift was limited by it.
constexpr double kNearShift = 0.1;
// Ceres's own default cap on a solve; used when there is no time limit.
constexpr double kCeresMaxTime = 1e9;

bool has_bound(double b) { return std::isfinite(b) && std::fabs(b) < kNoBound; }

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

// ---------------------------------------------------------------------------------------
// Options

struct Settings {
  int max_outer_iterations = 100;
  double initial_penalty = 10.0;
  double penalty_growth = 10.0;
  double max_penalty = 1e10;
  double violation_reduction = 0.25;
  double acceptable_violation = 1e-6;
  int inner_max_iterations = 500;
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  bool lagrangian_curvature = true;
  double gradient_tolerance = galileo::kNaN;  // NaN: derived from SolverOptions::tolerance
  double function_tolerance = galileo::kNaN;
  double parameter_tolerance = galileo::kNaN;
};

const std::vector<std::string>& option_names() {
  static const std::vector<std::string> names = {
      "max_outer_iterations", "initial_penalty",     "penalty_growth",
      "max_penalty",          "violation_reduction", "acceptable_violation",
      "inner_max_iterations", "linear_solver",       "curvature",
      "gradient_tolerance",   "function_tolerance",  "parameter_tolerance"};
  return names;
}

bool sparse_library(ceres::SparseLinearAlgebraLibraryType* library) {
  for (auto lib : {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE}) {
    if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(lib)) {
      *library = lib;
      return true;
    }
  }
  return false;
}

double positive(const Config& v, const std::string& key) {
  const double d = v.as_double();
  if (!(d > 0)) v.fail("ceres option '" + key + "' must be positive");
  return d;
}

int at_least_one(const Config& v, const std::string& key) {
  const int i = v.as_int();
  if (i < 1) v.fail("ceres option '" + key + "' must be at least 1");
  return i;
}

std::string one_of(const Config& v, const std::string& key,
                   const std::vector<std::string>& allowed) {
  const std::string s = v.as_string();
  if (std::find(allowed.begin(), allowed.end(), s) != allowed.end()) return s;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  v.fail("'" + s + "' is not a valid value of ceres option '" + key + "' (valid: " + list + ")" +
         galileo::did_you_mean(s, allowed));
}

void apply_option(const std::string& key, const Config& v, Settings* s) {
  if (key == "max_outer_iterations") {
    s->max_outer_iterations = at_least_one(v, key);
  } else if (key == "initial_penalty") {
    s->initial_penalty = positive(v, key);
  } else if (key == "penalty_growth") {
    s->penalty_growth = v.as_double();
    if (!(s->penalty_growth > 1)) v.fail("ceres option 'penalty_growth' must be greater than 1");
  } else if (key == "max_penalty") {
    s->max_penalty = positive(v, key);
  } else if (key == "violation_reduction") {
    s->violation_reduction = v.as_double();
    if (!(s->violation_reduction > 0 && s->violation_reduction < 1))
      v.fail("ceres option 'violation_reduction' must be in (0, 1)");
  } else if (key == "acceptable_violation") {
    s->acceptable_violation = positive(v, key);
  } else if (key == "inner_max_iterations") {
    s->inner_max_iterations = at_least_one(v, key);
  } else if (key == "linear_solver") {
    const std::string ls =
        one_of(v, key, {"sparse_normal_cholesky", "dense_qr", "dense_normal_cholesky"});
    s->linear_solver = ls == "dense_qr"                ? ceres::DENSE_QR
                       : ls == "dense_normal_cholesky" ? ceres::DENSE_NORMAL_CHOLESKY
                                                       : ceres::SPARSE_NORMAL_CHOLESKY;
    ceres::SparseLinearAlgebraLibraryType lib;
    if (s->linear_solver == ceres::SPARSE_NORMAL_CHOLESKY && !sparse_library(&lib))
      v.fail("this Ceres has no sparse linear algebra library; use dense_qr");
  } else if (key == "curvature") {
    s->lagrangian_curvature = one_of(v, key, {"lagrangian", "gauss_newton"}) == "lagrangian";
  } else if (key == "gradient_tolerance") {
    s->gradient_tolerance = positive(v, key);
  } else if (key == "function_tolerance") {
    s->function_tolerance = positive(v, key);
  } else if (key == "parameter_tolerance") {
    s->parameter_tolerance = positive(v, key);
  } else {
    v.fail("unknown ceres option '" + key + "'" + galileo::did_you_mean(key, option_names()));
  }
}

// Reads backend_options (the generic options are checked already); false with a located
// reason on the first bad entry.
bool parse_settings(const SolverOptions& options, Settings* s, std::string* error) {
  if (options.hessian != galileo::HessianStrategy::kExact) {
    *error = "ceres chooses its curvature itself: solver.hessian must be exact, not " +
             galileo::to_string(options.hessian) +
             " (backend_options: {curvature: gauss_newton} drops the Lagrangian's)";
    return false;
  }
  const Config& bo = options.backend_options;
  if (bo.is_null()) return true;
  if (!bo.is_map()) {
    *error = "backend_options must be a map";
    return false;
  }
  try {
    for (const std::string& key : bo.keys()) apply_option(key, *bo.find(key), s);
    if (s->max_penalty < s->initial_penalty)
      bo.fail("ceres option 'max_penalty' must be at least initial_penalty");
  } catch (const galileo::Error& e) {
    *error = e.what();
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// Sparse structures

// Triplets grouped by row with duplicates merged: row r owns the unique variables
// vars[start[r] .. start[r + 1]) (ascending), and raw triplet k adds into values[slot[k]].
struct SparseRows {
  std::vector<int> start, vars, slot;
  std::vector<double> values;

  void build(int rows, int cols, const std::vector<int>& r, const std::vector<int>& c,
             const std::string& what) {
    const int nnz = static_cast<int>(r.size());
    for (int k = 0; k < nnz; ++k)
      if (r[k] < 0 || r[k] >= rows || c[k] < 0 || c[k] >= cols)
        throw galileo::Error(what + " structure entry " + std::to_string(k) + " is out of range");
    std::vector<int> order(nnz);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return r[a] != r[b] ? r[a] < r[b] : c[a] < c[b]; });
    start.assign(rows + 1, 0);
    slot.assign(nnz, -1);
    vars.clear();
    for (int t = 0; t < nnz; ++t) {
      const int k = order[t];
      if (t == 0 || r[k] != r[order[t - 1]] || c[k] != c[order[t - 1]]) {
        vars.push_back(c[k]);
        ++start[r[k] + 1];
      }
      slot[k] = static_cast<int>(vars.size()) - 1;
    }
    std::partial_sum(start.begin(), start.end(), start.begin());
    values.assign(vars.size(), 0.0);
  }

  void gather(const std::vector<double>& raw) {
    std::fill(values.begin(), values.end(), 0.0);
    for (std::size_t k = 0; k < raw.size(); ++k) values[slot[k]] += raw[k];
  }
};

// The Lagrangian-Hessian terms Gauss-Newton misses, as rank-one factors (see the file
// comment). Entry e couples variables first[e] >= second[e] (a diagonal entry when equal).
struct Curvature {
  std::vector<int> first, second;
  std::vector<int> hess_slot;             // raw Hessian triplet -> entry
  std::vector<int> gn_entry, gn_a, gn_b;  // J_r^T J_r products: entry, residual-Jacobian slots
  std::vector<double> value, w_first, w_second;

  void build(int n, const std::vector<int>& hr, const std::vector<int>& hc,
             const SparseRows& rjac) {
    std::map<std::int64_t, int> index;
    auto entry = [&](int i, int j) {
      if (i < j) std::swap(i, j);
      const auto key = static_cast<std::int64_t>(i) * n + j;
      auto it = index.find(key);
      if (it != index.end()) return it->second;
      first.push_back(i);
      second.push_back(j);
      return index[key] = static_cast<int>(first.size()) - 1;
    };
    for (std::size_t k = 0; k < hr.size(); ++k) {
      if (hr[k] < 0 || hr[k] >= n || hc[k] < 0 || hc[k] >= n)
        throw galileo::Error("Hessian structure entry " + std::to_string(k) + " is out of range");
      hess_slot.push_back(entry(hr[k], hc[k]));
    }
    const int rows = static_cast<int>(rjac.start.size()) - 1;
    for (int row = 0; row < rows; ++row)
      for (int a = rjac.start[row]; a < rjac.start[row + 1]; ++a)
        for (int b = a; b < rjac.start[row + 1]; ++b) {
          gn_entry.push_back(entry(rjac.vars[a], rjac.vars[b]));
          gn_a.push_back(a);
          gn_b.push_back(b);
        }
    // Every coupled variable needs a diagonal entry to carry its share of the shift.
    const std::size_t coupled = first.size();
    for (std::size_t e = 0; e < coupled; ++e) {
      entry(first[e], first[e]);
      entry(second[e], second[e]);
    }
    value.assign(first.size(), 0.0);
    w_first.assign(first.size(), 0.0);
    w_second.assign(first.size(), 0.0);
  }

  // W from the Hessian values (with grad^2 f when with_objective; then J_r^T J_r, which
  // Gauss-Newton has already, comes off), then its factor weights.
  void update(int n, const std::vector<double>& hess, const SparseRows& rjac, bool with_objective) {
    std::fill(value.begin(), value.end(), 0.0);
    for (std::size_t k = 0; k < hess.size(); ++k) value[hess_slot[k]] += hess[k];
    for (std::size_t t = 0; with_objective && t < gn_entry.size(); ++t)
      value[gn_entry[t]] -= rjac.values[gn_a[t]] * rjac.values[gn_b[t]];
    std::vector<double> diag(n, 0.0), load(n, 0.0);
    for (std::size_t e = 0; e < value.size(); ++e)
      if (first[e] == second[e]) diag[first[e]] = std::max(0.0, value[e]);
    for (std::size_t e = 0; e < value.size(); ++e) {
      if (first[e] == second[e]) continue;
      // Split |w_ij| between the two diagonals in proportion to their size (Gershgorin on the
      // diagonally scaled matrix): exact for any positive semidefinite 2x2 block.
      const double di = diag[first[e]], dj = diag[second[e]];
      const double t = di > 0 && dj > 0 ? std::min(1e2, std::max(1e-2, std::sqrt(di / dj))) : 1.0;
      const double a = std::fabs(value[e]);
      w_first[e] = std::sqrt(a * t);
      w_second[e] = (value[e] < 0 ? -1.0 : 1.0) * std::sqrt(a / t);
      load[first[e]] += a * t;
      load[second[e]] += a / t;
    }
    for (std::size_t e = 0; e < value.size(); ++e)
      if (first[e] == second[e]) w_first[e] = std::sqrt(std::max(0.0, value[e] - load[first[e]]));
  }
};

// ---------------------------------------------------------------------------------------
// The NLP evaluated once per point, and the augmented-Lagrangian parameters

class AlModel final : public ceres::EvaluationCallback {
 public:
  AlModel(galileo::TimedNlp& nlp, bool lagrangian_curvature)
      : n(nlp.num_variables()),
        m(nlp.num_constraints()),
        nr(nlp.num_residuals()),
        use_curvature(lagrangian_curvature),
        nlp_(nlp) {
    if (n < 0 || m < 0 || nr < 0) throw galileo::Error("negative problem dimensions");
    xl.resize(n);
    xu.resize(n);
    gl.resize(m);
    gu.resize(m);
    nlp_.bounds(xl.data(), xu.data(), gl.data(), gu.data());
    check_bounds();
    build_rows();
    build_structures();
    z.assign(n + num_slacks_, 0.0);
    al_grad.assign(z.size(), 0.0);
    last_z_.assign(z.size(), galileo::kNaN);
    lambda.assign(row_.size(), 0.0);
    g.assign(m, 0.0);
    r.assign(nr, 0.0);
    grad.assign(n, 0.0);
    grad_rest.assign(n, 0.0);
    h.assign(row_.size(), 0.0);
    in_support_.assign(n, 0);
  }

  // ---- structure ----
  int num_active_rows() const { return static_cast<int>(row_.size()); }
  int nlp_row(int t) const { return row_[t]; }
  int slack(int t) const { return slack_[t]; }
  const SparseRows& jacobian() const { return jac_; }
  const SparseRows& residual_jacobian() const { return rjac_; }
  const Curvature& curvature() const { return curv_; }
  const std::vector<int>& objective_support() const { return support_; }

  // Starting point: x0 moved into its bounds, slacks at g(x0) moved into theirs.
  bool start() {
    nlp_.initial_point(z.data());
    for (int i = 0; i < n; ++i) z[i] = clamp(z[i], xl[i], xu[i]);
    if (!guarded([this] { return evaluate_values(); })) return false;
    for (int t = 0; t < num_active_rows(); ++t)
      if (slack_[t] >= 0) z[slack_[t]] = clamp(g[row_[t]], gl[row_[t]], gu[row_[t]]);
    PrepareForEvaluation(true, true);
    if (!values_ok || !derivs_ok) return false;
    detect_support();
    return true;
  }

  // The curvature rows depend on lambda and rho: recompute them at the next evaluation.
  void parameters_changed() { derivs_fresh = false; }

  // Evaluates at z (values and derivatives) unless the cache already holds that point.
  bool evaluate_here() {
    PrepareForEvaluation(true, false);
    return values_ok && derivs_ok;
  }

  // Ceres sets new_evaluation_point also when it evaluates the same point twice in a row (the
  // projected line search ends where the candidate evaluation starts), so the point itself
  // decides: when the flag is false the point is the one cached and nothing is recomputed.
  void PrepareForEvaluation(bool evaluate_jacobians, bool /*new_evaluation_point*/) override {
    if (z != last_z_) {
      last_z_ = z;
      values_ok = guarded([this] { return evaluate_values(); });
      derivs_fresh = false;
      derivs_ok = false;
    }
    if (evaluate_jacobians && values_ok && !derivs_fresh) {
      derivs_fresh = true;
      derivs_ok = guarded([this] { return evaluate_derivatives(); });
      if (derivs_ok) {  // Ceres asks for derivatives only at its iterates
        accepted_z = z;
        accepted_f = f;
        accepted_violation = violation();
      }
    }
    if (evaluate_jacobians && !(values_ok && derivs_ok)) failed_with_jacobians = true;
  }

  // What the last evaluation that threw said (exceptions must not cross Ceres's frames).
  const std::string& exception_message() const { return exception_message_; }

  // Largest violation of g_L <= g <= g_U at the cached point (bounds hold by construction).
  double violation() const {
    double v = 0;
    for (int j = 0; j < m; ++j) v = std::max({v, gl[j] - g[j], g[j] - gu[j]});
    return v;
  }
  double max_abs_h() const {
    double v = 0;
    for (double x : h) v = std::max(v, std::fabs(x));
    return v;
  }

  // Variables found outside the objective support since the last rebuild (see file comment).
  bool support_grew() const { return !pending_.empty(); }
  void adopt_pending_support() {
    for (int i : pending_) {
      in_support_[i] = 1;
      support_.push_back(i);
    }
    std::sort(support_.begin(), support_.end());
    pending_.clear();
  }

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
  double projected_gradient() const {
    double v = 0;
    for (std::size_t i = 0; i < z.size(); ++i) {
      if (fixed(i)) continue;
      double gi = al_grad[i];
      if (at_lower(i)) gi = std::min(gi, 0.0);
      if (at_upper(i)) gi = std::max(gi, 0.0);
      v = std::max(v, std::fabs(gi));
    }
    return v;
  }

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
  double f = galileo::kNaN, f_rest = galileo::kNaN;
  std::vector<double> accepted_z;
  double accepted_f = galileo::kNaN, accepted_violation = galileo::kNaN;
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

  void check_bounds() const {
    for (int i = 0; i < n; ++i)
      if (std::isnan(xl[i]) || std::isnan(xu[i]) || xl[i] > xu[i])
        throw galileo::Error("variable bounds of " + nlp_.variable_name(i) + " are empty or NaN");
    for (int j = 0; j < m; ++j)
      if (std::isnan(gl[j]) || std::isnan(gu[j]) || gl[j] > gu[j] ||
          (gl[j] == gu[j] && !has_bound(gl[j])))
        throw galileo::Error("constraint bounds of " + nlp_.constraint_name(j) +
                             " are empty or NaN");
  }

  void build_rows() {
    zl_ = xl;
    zu_ = xu;
    for (int j = 0; j < m; ++j) {
      const bool lo = has_bound(gl[j]), hi = has_bound(gu[j]);
      if (!lo && !hi) continue;
      row_.push_back(j);
      const bool equality = lo && hi && gl[j] == gu[j];
      slack_.push_back(equality ? -1 : n + num_slacks_++);
      if (equality) continue;
      zl_.push_back(gl[j]);
      zu_.push_back(gu[j]);
    }
  }

  void build_structures() {
    std::vector<int> rows(nlp_.jacobian_nonzeros()), cols(rows.size());
    if (!rows.empty()) nlp_.jacobian_structure(rows.data(), cols.data());
    jac_.build(m, n, rows, cols, "Jacobian");
    jac_raw_.assign(rows.size(), 0.0);
    rows.assign(nr > 0 ? nlp_.residual_jacobian_nonzeros() : 0, 0);
    cols.assign(rows.size(), 0);
    if (!rows.empty()) nlp_.residual_jacobian_structure(rows.data(), cols.data());
    rjac_.build(nr, n, rows, cols, "residual Jacobian");
    rjac_raw_.assign(rows.size(), 0.0);
    if (!use_curvature) return;
    rows.assign(nlp_.hessian_nonzeros(), 0);
    cols.assign(rows.size(), 0);
    if (!rows.empty()) nlp_.hessian_structure(rows.data(), cols.data());
    curv_.build(n, rows, cols, rjac_);
    hess_raw_.assign(rows.size(), 0.0);
    mu_.assign(m, 0.0);
  }

  bool evaluate_values() {
    const double* x = z.data();
    if (!nlp_.objective(x, &f) || !std::isfinite(f)) return false;
    if (m > 0 && !nlp_.constraints(x, g.data())) return false;
    if (nr > 0 && !nlp_.residuals(x, r.data())) return false;
    double half_r2 = 0;
    for (double v : r) half_r2 += 0.5 * v * v;
    f_rest = f - half_r2;
    for (int t = 0; t < num_active_rows(); ++t) {
      const int j = row_[t];
      h[t] = g[j] - (slack_[t] >= 0 ? z[slack_[t]] : gl[j]);
    }
    return std::isfinite(f_rest) && all_finite(g) && all_finite(r);
  }

  bool evaluate_derivatives() {
    const double* x = z.data();
    if (!nlp_.gradient(x, grad.data())) return false;
    if (!jac_raw_.empty() && !nlp_.jacobian(x, jac_raw_.data())) return false;
    if (!rjac_raw_.empty() && !nlp_.residual_jacobian(x, rjac_raw_.data())) return false;
    jac_.gather(jac_raw_);
    rjac_.gather(rjac_raw_);
    grad_rest = grad;
    for (int k = 0; k < nr; ++k)
      for (int p = rjac_.start[k]; p < rjac_.start[k + 1]; ++p)
        grad_rest[rjac_.vars[p]] -= rjac_.values[p] * r[k];
    note_support_growth();
    if (!all_finite(grad_rest) || !all_finite(jac_.values) || !all_finite(rjac_.values))
      return false;
    update_al_gradient();
    if (!use_curvature) return true;
    for (int t = 0; t < num_active_rows(); ++t) mu_[row_[t]] = lambda[t] + rho * h[t];
    // A pure least-squares objective keeps plain Gauss-Newton curvature (often better than
    // Newton's on small residuals); otherwise grad^2 f_rest cannot be separated from the
    // residuals' second-order terms, and both join.
    const bool with_objective = nr == 0 || !support_.empty() || !support_detected_;
    const double sigma = with_objective ? 1.0 : 0.0;
    if (!hess_raw_.empty() && !nlp_.hessian(x, sigma, mu_.data(), hess_raw_.data())) return false;
    if (!all_finite(hess_raw_)) return false;
    curv_.update(n, hess_raw_, rjac_, with_objective);
    return true;
  }

  // grad f + J^T (lambda + rho h) over x, -(lambda + rho h) over the slacks.
  void update_al_gradient() {
    std::copy(grad.begin(), grad.end(), al_grad.begin());
    for (int t = 0; t < num_active_rows(); ++t) {
      const double mu = lambda[t] + rho * h[t];
      const int j = row_[t];
      for (int p = jac_.start[j]; p < jac_.start[j + 1]; ++p)
        al_grad[jac_.vars[p]] += mu * jac_.values[p];
      if (slack_[t] >= 0) al_grad[slack_[t]] = -mu;
    }
  }

  // An evaluation that throws counts as one that failed.
  template <class F>
  bool guarded(const F& evaluate) {
    try {
      return evaluate();
    } catch (const std::exception& e) {
      exception_message_ = e.what();
    } catch (...) {
      exception_message_ = "unknown exception";
    }
    return false;
  }

  static bool all_finite(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
  }

  // What counts as a nonzero of grad f_rest (f_rest = f - 1/2|r|^2 cancels to roundoff).
  double support_threshold() const {
    double scale = 1.0;
    for (double v : grad) scale = std::max(scale, std::fabs(v));
    return 1e-12 * scale;
  }

  void note_support_growth() {
    if (!support_detected_) return;
    const double tiny = support_threshold();
    for (int i = 0; i < n; ++i)
      if (!in_support_[i] && std::fabs(grad_rest[i]) > tiny &&
          std::find(pending_.begin(), pending_.end(), i) == pending_.end())
        pending_.push_back(i);
  }

  // The support of grad f_rest: its nonzeros at the start and at a deterministic perturbation
  // of it (a zero at one point is rarely a zero at both).
  void detect_support() {
    mark_support();
    const std::vector<double> z0 = z;
    unsigned state = 12345u;
    for (int i = 0; i < n; ++i) {
      state = state * 1103515245u + 12345u;
      const double sign = (state >> 16) & 1u ? 1.0 : -1.0;
      z[i] = clamp(z0[i] + sign * 1e-3 * (1.0 + std::fabs(z0[i])), zl_[i], zu_[i]);
    }
    PrepareForEvaluation(true, true);
    if (values_ok && derivs_ok) mark_support();
    z = z0;
    PrepareForEvaluation(true, true);
    support_.clear();
    for (int i = 0; i < n; ++i)
      if (in_support_[i]) support_.push_back(i);
    support_detected_ = true;
  }

  void mark_support() {
    const double tiny = support_threshold();
    for (int i = 0; i < n; ++i)
      if (std::fabs(grad_rest[i]) > tiny) in_support_[i] = 1;
  }

  galileo::TimedNlp& nlp_;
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

// ---------------------------------------------------------------------------------------
// Residual blocks: each copies its row from the model's cache

class RowCost : public ceres::CostFunction {
 protected:
  RowCost(const AlModel& model, int blocks) : model_(model) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->assign(blocks, 1);
  }
  // Cache state for this call: values needed always, derivatives when asked for.
  bool ready(double** jacobians) const {
    return model_.values_ok && (jacobians == nullptr || model_.derivs_ok);
  }
  static void put(double** jacobians, int block, double value) {
    if (jacobians[block] != nullptr) jacobians[block][0] = value;
  }
  const AlModel& model_;
};

// sqrt(rho) (h_t + lambda_t / rho): the row's variables, then its slack if any.
class PenaltyCost final : public RowCost {
 public:
  PenaltyCost(const AlModel& model, int t, int blocks) : RowCost(model, blocks), t_(t) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    if (!ready(jacobians)) return false;
    const double sr = std::sqrt(model_.rho);
    residuals[0] = sr * (model_.h[t_] + model_.lambda[t_] / model_.rho);
    if (jacobians == nullptr) return true;
    const SparseRows& J = model_.jacobian();
    const int j = model_.nlp_row(t_);
    int block = 0;
    for (int p = J.start[j]; p < J.start[j + 1]; ++p) put(jacobians, block++, sr * J.values[p]);
    if (model_.slack(t_) >= 0) put(jacobians, block, -sr);
    return true;
  }

 private:
  int t_;
};

// One least-squares residual r_k of the objective.
class ResidualCost final : public RowCost {
 public:
  ResidualCost(const AlModel& model, int k, int blocks) : RowCost(model, blocks), k_(k) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    if (!ready(jacobians)) return false;
    residuals[0] = model_.r[k_];
    if (jacobians == nullptr) return true;
    const SparseRows& J = model_.residual_jacobian();
    int block = 0;
    for (int p = J.start[k_]; p < J.start[k_ + 1]; ++p) put(jacobians, block++, J.values[p]);
    return true;
  }

 private:
  int k_;
};

// r0 = sqrt(2 (f_rest - shift)); fails (Ceres rejects the step) at or below the shift.
class ObjectiveCost final : public RowCost {
 public:
  explicit ObjectiveCost(const AlModel& model)
      : RowCost(model, static_cast<int>(model.objective_support().size())) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    if (!ready(jacobians)) return false;
    const double gap = model_.f_rest - model_.shift;
    if (!(gap > 0)) return false;
    const double r0 = std::sqrt(2.0 * gap);
    residuals[0] = r0;
    if (jacobians == nullptr) return true;
    int block = 0;
    for (int i : model_.objective_support()) put(jacobians, block++, model_.grad_rest[i] / r0);
    return true;
  }
};

// A zero-valued row carrying one rank-one factor of the missing curvature.
class CurvatureCost final : public RowCost {
 public:
  CurvatureCost(const AlModel& model, int e, int blocks) : RowCost(model, blocks), e_(e) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    if (!ready(jacobians)) return false;
    residuals[0] = 0.0;
    if (jacobians == nullptr) return true;
    const Curvature& c = model_.curvature();
    put(jacobians, 0, c.w_first[e_]);
    if (c.first[e_] != c.second[e_]) put(jacobians, 1, c.w_second[e_]);
    return true;
  }

 private:
  int e_;
};

// ---------------------------------------------------------------------------------------
// Progress: one on_iteration call per Ceres iteration, interrupts and the time limit

struct RunState {
  const SolverOptions* options = nullptr;
  Clock::time_point start;
  int inner = 0;  // Ceres iterations so far, over all inner solves
  bool reported_zero = false;
  SolverStatus stop_reason = SolverStatus::kInterrupted;
  bool stopped = false;
  std::string callback_error;  // what on_iteration threw
  bool watch_bounds = false;   // stop the solve when a free variable reaches an active bound
  bool reached_bound = false;
  // Stop the solve once f_rest falls below this (close to the shift: it will move anyway).
  double shift_alarm = -galileo::kInfinity;
};

class Progress final : public ceres::IterationCallback {
 public:
  Progress(RunState& state, const AlModel& model, const std::vector<char>& pinned)
      : state_(state), model_(model), pinned_(pinned) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.iteration > 0) ++state_.inner;
    const SolverOptions& o = *state_.options;
    const double elapsed = seconds_since(state_.start);
    if (o.on_iteration && (s.iteration > 0 || !state_.reported_zero)) {
      state_.reported_zero = true;
      IterationInfo info{state_.inner,
                         model_.accepted_f,
                         model_.accepted_violation,
                         s.gradient_max_norm,
                         galileo::kNaN,
                         s.step_norm,
                         elapsed};
      bool go_on = false;
      try {
        go_on = o.on_iteration(info);
      } catch (const std::exception& e) {
        state_.callback_error = e.what();
        return stop(SolverStatus::kFailure);
      } catch (...) {
        state_.callback_error = "unknown exception";
        return stop(SolverStatus::kFailure);
      }
      if (!go_on) return stop(SolverStatus::kInterrupted);
    }
    if (o.interrupt != nullptr && o.interrupt->load()) return stop(SolverStatus::kInterrupted);
    if (elapsed > o.time_limit_s) return stop(SolverStatus::kTimeLimit);
    // After a successful step the cache holds the new iterate (Ceres evaluated its Jacobian).
    if (s.iteration > 0 && s.step_is_successful) {
      if (model_.f_rest < state_.shift_alarm) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      if (state_.watch_bounds && reached_bound()) {
        state_.reached_bound = true;
        return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      }
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  ceres::CallbackReturnType stop(SolverStatus why) {
    state_.stop_reason = why;
    state_.stopped = true;
    return ceres::SOLVER_ABORT;
  }
  bool reached_bound() const {
    for (std::size_t i = 0; i < pinned_.size(); ++i)
      if (!pinned_[i] && !model_.fixed(i) && model_.pushes_out(i)) return true;
    return false;
  }
  RunState& state_;
  const AlModel& model_;
  const std::vector<char>& pinned_;
};

// ---------------------------------------------------------------------------------------
// The outer loop

class AugmentedLagrangian {
 public:
  AugmentedLagrangian(galileo::TimedNlp& nlp, const SolverOptions& options, const Settings& s,
                      Clock::time_point start)
      : options_(options),
        settings_(s),
        model_(nlp, s.lagrangian_curvature),
        pinned_(model_.z.size(), 0),
        progress_(state_, model_, pinned_) {
    state_.options = &options;
    state_.start = start;
  }

  SolverStatus run(std::string* message);

  const std::vector<double>& z() const { return model_.z; }
  int outer() const { return outer_; }
  const std::string& exception_message() const { return model_.exception_message(); }
  int inner() const { return state_.inner; }
  // Multipliers per NLP row in the f + lambda^T g convention (0 for free rows).
  std::vector<double> multipliers() const {
    std::vector<double> out(model_.m, 0.0);
    for (int t = 0; t < model_.num_active_rows(); ++t) out[model_.nlp_row(t)] = model_.lambda[t];
    return out;
  }

 private:
  struct Inner {
    ceres::TerminationType termination = ceres::NO_CONVERGENCE;
    std::string message;
  };

  void build_problem();
  ceres::Solver::Options ceres_options(int budget, double time_left);
  double gradient_tolerance() const;
  void update_pins();
  bool pins_consistent() const;
  bool solve_inner(Inner* result, std::string* message, SolverStatus* status);
  void reset_shift();
  bool diverged() const;
  std::optional<SolverStatus> after_inner(const Inner& in, std::string* message);

  const SolverOptions& options_;
  const Settings& settings_;
  AlModel model_;
  // Variables held at an active bound for the next Ceres solve (see update_pins).
  std::vector<char> pinned_;
  RunState state_;
  Progress progress_;
  std::unique_ptr<ceres::Problem> problem_;
  int num_residual_blocks_ = 0;
  int outer_ = 0;
  double gap_ = 1.0;      // f_rest - shift at the start of the inner solve
  bool chasing_ = false;  // the last inner solve ended close to the shift
  int shift_hits_ = 0;    // consecutive inner solves that ended close to the shift
  double prev_violation_ = galileo::kInfinity;
  int stalls_ = 0;       // outer iterations without progress at the penalty cap
  double radius_ = 1e4;  // Ceres's trust-region radius, carried between inner solves
};

void AugmentedLagrangian::build_problem() {
  ceres::Problem::Options po;
  po.evaluation_callback = &model_;
  problem_ = std::make_unique<ceres::Problem>(po);
  std::vector<double>& z = model_.z;
  for (std::size_t i = 0; i < z.size(); ++i) problem_->AddParameterBlock(&z[i], 1);
  double b;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (model_.fixed(i)) {
      problem_->SetParameterBlockConstant(&z[i]);
      continue;
    }
    if (model_.lower(i, &b)) problem_->SetParameterLowerBound(&z[i], 0, b);
    if (model_.upper(i, &b)) problem_->SetParameterUpperBound(&z[i], 0, b);
  }
  std::fill(pinned_.begin(), pinned_.end(), 0);
  num_residual_blocks_ = 0;
  auto add = [&](ceres::CostFunction* cost, std::vector<double*>& blocks) {
    if (blocks.empty()) {
      delete cost;  // a constant row changes nothing in the minimization
      return;
    }
    problem_->AddResidualBlock(cost, nullptr, blocks);
    ++num_residual_blocks_;
  };
  std::vector<double*> blocks;
  const SparseRows& J = model_.jacobian();
  for (int t = 0; t < model_.num_active_rows(); ++t) {
    const int j = model_.nlp_row(t), s = model_.slack(t);
    blocks.clear();
    for (int p = J.start[j]; p < J.start[j + 1]; ++p) blocks.push_back(&z[J.vars[p]]);
    if (s >= 0) blocks.push_back(&z[s]);
    add(new PenaltyCost(model_, t, static_cast<int>(blocks.size())), blocks);
  }
  const SparseRows& R = model_.residual_jacobian();
  for (int k = 0; k < model_.nr; ++k) {
    blocks.clear();
    for (int p = R.start[k]; p < R.start[k + 1]; ++p) blocks.push_back(&z[R.vars[p]]);
    add(new ResidualCost(model_, k, static_cast<int>(blocks.size())), blocks);
  }
  blocks.clear();
  for (int i : model_.objective_support()) blocks.push_back(&z[i]);
  add(new ObjectiveCost(model_), blocks);
  if (!model_.use_curvature) return;
  const Curvature& c = model_.curvature();
  for (std::size_t e = 0; e < c.first.size(); ++e) {
    blocks.assign(1, &z[c.first[e]]);
    if (c.first[e] != c.second[e]) blocks.push_back(&z[c.second[e]]);
    add(new CurvatureCost(model_, static_cast<int>(e), static_cast<int>(blocks.size())), blocks);
  }
}

ceres::Solver::Options AugmentedLagrangian::ceres_options(int budget, double time_left) {
  const double tol = options_.tolerance;
  auto pick = [](double setting, double fallback) {
    return std::isnan(setting) ? fallback : setting;
  };
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = settings_.linear_solver;
  // validate() refuses an explicit sparse choice without a library; the default falls back.
  if (!sparse_library(&o.sparse_linear_algebra_library_type) &&
      o.linear_solver_type == ceres::SPARSE_NORMAL_CHOLESKY)
    o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = budget;
  o.max_solver_time_in_seconds = std::min(time_left, kCeresMaxTime);
  o.gradient_tolerance = gradient_tolerance();
  o.function_tolerance = pick(settings_.function_tolerance, std::max(tol * tol, 1e-15));
  o.parameter_tolerance = pick(settings_.parameter_tolerance, std::max(tol * 1e-2, 1e-15));
  // While the shift is chased down, the cost is mostly the gap below f_rest and x may be
  // huge: relative changes of either say nothing, so only the gradient test stops.
  if (chasing_) o.function_tolerance = o.parameter_tolerance = 0.0;
  o.initial_trust_region_radius = radius_;
  // The projected line search (bounds) then needs no gradients: no Hessian evaluations.
  o.line_search_interpolation_type = ceres::QUADRATIC;
  o.num_threads = 1;
  o.logging_type = options_.verbosity >= 2 ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  o.minimizer_progress_to_stdout = options_.verbosity >= 2;
  o.callbacks.push_back(&progress_);
  return o;
}

// Moves the shift below f_rest at the current outer iterate: max(1, |f_rest|) below, or a
// hundred times further than last time when the last inner solve ended close to it.
void AugmentedLagrangian::reset_shift() {
  const double base = std::max(1.0, std::fabs(model_.f_rest));
  gap_ = chasing_ ? std::max(base, 100.0 * gap_) : base;
  model_.shift = model_.f_rest - gap_;
  if (!model_.objective_support().empty()) state_.shift_alarm = model_.shift + kNearShift * gap_;
}

double AugmentedLagrangian::gradient_tolerance() const {
  return std::isnan(settings_.gradient_tolerance) ? options_.tolerance
                                                  : settings_.gradient_tolerance;
}

// Ceres's projected steps handle an active bound poorly: the step of the free variables is
// computed as if the bounded one could still move. So a variable at a bound whose gradient
// points out of the box is held constant for the next solve, and released when the
// gradient points inward again (an active-set layer over Ceres's bounds).
void AugmentedLagrangian::update_pins() {
  const double tol = gradient_tolerance();
  for (std::size_t i = 0; i < pinned_.size(); ++i) {
    if (model_.fixed(i)) continue;
    double* zi = &model_.z[i];
    if (pinned_[i] && model_.pulls_in(i, tol)) {
      pinned_[i] = 0;
      problem_->SetParameterBlockVariable(zi);
    } else if (!pinned_[i] && model_.pushes_out(i)) {
      pinned_[i] = 1;
      model_.move_to_bound(i);
      problem_->SetParameterBlockConstant(zi);
    }
  }
}

bool AugmentedLagrangian::pins_consistent() const {
  const double tol = gradient_tolerance();
  for (std::size_t i = 0; i < pinned_.size(); ++i)
    if (pinned_[i] && model_.pulls_in(i, tol)) return false;
  return true;
}

// One inner problem (fixed lambda, rho and shift), restarted while its active set changes.
bool AugmentedLagrangian::solve_inner(Inner* result, std::string* message, SolverStatus* status) {
  constexpr int kMaxRestarts = 50;
  for (int restart = 0;; ++restart) {
    const int budget =
        std::min(settings_.inner_max_iterations, options_.max_iterations - state_.inner);
    const double time_left = options_.time_limit_s - seconds_since(state_.start);
    if (budget <= 0) {
      *status = SolverStatus::kMaxIterations;
      *message = "iteration limit (max_iterations = " + std::to_string(options_.max_iterations) +
                 ") reached";
      return false;
    }
    if (!(time_left > 0)) {
      *status = SolverStatus::kTimeLimit;
      *message = "time limit reached";
      return false;
    }
    if (model_.support_grew()) {
      model_.adopt_pending_support();
      build_problem();
    }
    if (!model_.evaluate_here()) {
      *status = SolverStatus::kEvaluationError;
      *message = "the NLP could not be evaluated at an inner starting point";
      return false;
    }
    update_pins();
    if (num_residual_blocks_ == 0) {
      result->termination = ceres::CONVERGENCE;
      return true;
    }
    model_.failed_with_jacobians = false;
    state_.watch_bounds = restart < kMaxRestarts;
    state_.reached_bound = false;
    ceres::Solver::Summary summary;
    ceres::Solve(ceres_options(budget, time_left), problem_.get(), &summary);
    // After an abort or a failure the array may hold a rejected trial point.
    if (summary.termination_type == ceres::USER_FAILURE ||
        summary.termination_type == ceres::FAILURE)
      model_.z = model_.accepted_z;
    result->termination = summary.termination_type;
    result->message = summary.message;
    if (!summary.iterations.empty())
      radius_ = std::min(1e16, std::max(1e-8, summary.iterations.back().trust_region_radius));
    if (summary.termination_type == ceres::USER_SUCCESS && state_.reached_bound) continue;
    if (summary.termination_type != ceres::CONVERGENCE || restart >= kMaxRestarts) return true;
    if (!model_.evaluate_here()) return true;  // reported by the caller
    if (pins_consistent()) return true;
  }
}

SolverStatus AugmentedLagrangian::run(std::string* message) {
  if (!model_.start()) {
    *message = "the NLP could not be evaluated at the initial point";
    return SolverStatus::kEvaluationError;
  }
  model_.rho = settings_.initial_penalty;
  build_problem();
  for (outer_ = 1; outer_ <= settings_.max_outer_iterations; ++outer_) {
    reset_shift();
    if (diverged()) {
      *message = "the objective decreases without bound (f = " + format("%.3g", model_.f) + ")";
      return SolverStatus::kUnbounded;
    }
    model_.parameters_changed();
    Inner in;
    SolverStatus status;
    if (!solve_inner(&in, message, &status)) return status;
    if (in.termination == ceres::USER_FAILURE && state_.stopped) {
      *message = state_.stop_reason == SolverStatus::kTimeLimit ? "time limit reached"
                 : state_.stop_reason == SolverStatus::kFailure
                     ? "on_iteration threw: " + state_.callback_error
                     : "interrupted";
      model_.evaluate_here();
      return state_.stop_reason;
    }
    if (in.termination == ceres::FAILURE) {
      if (model_.failed_with_jacobians) {
        *message = "the NLP could not be evaluated at an accepted point";
        return SolverStatus::kEvaluationError;
      }
      *message = "Ceres failed: " + in.message;
      model_.evaluate_here();
      return SolverStatus::kNumericalError;
    }
    if (!model_.evaluate_here()) {
      *message = "the NLP could not be evaluated at the end of an inner solve";
      return SolverStatus::kEvaluationError;
    }
    if (const auto end = after_inner(in, message)) return *end;
  }
  --outer_;
  *message = "outer iteration limit (max_outer_iterations = " +
             std::to_string(settings_.max_outer_iterations) + ") reached";
  return SolverStatus::kMaxIterations;
}

// f_rest below -1e20, or the shift chased beyond 1e20 below it.
bool AugmentedLagrangian::diverged() const {
  return !model_.objective_support().empty() &&
         (model_.f_rest < kUnboundedObjective || (chasing_ && gap_ > -kUnboundedObjective));
}

// Multiplier and penalty updates after an inner solve; a status when the solve ends there.
std::optional<SolverStatus> AugmentedLagrangian::after_inner(const Inner& in,
                                                             std::string* message) {
  const bool uses_shift = !model_.objective_support().empty();
  const bool near_shift = uses_shift && model_.f_rest - model_.shift < kNearShift * gap_;
  const bool converged = in.termination == ceres::CONVERGENCE && !near_shift &&
                         !model_.support_grew() && pins_consistent();
  const double viol = model_.max_abs_h();
  if (options_.verbosity >= 2)
    std::printf("ceres outer %d: f %.12g  max|h| %.3e  projected gradient %.3e  rho %.1e%s\n",
                outer_, model_.f, viol, model_.projected_gradient(), model_.rho,
                near_shift ? "  (reached the shift)" : "");
  for (int t = 0; t < model_.num_active_rows(); ++t)
    model_.lambda[t] = std::max(
        -kMaxMultiplier, std::min(kMaxMultiplier, model_.lambda[t] + model_.rho * model_.h[t]));
  if (converged && viol <= options_.constraint_tolerance) {
    *message = "converged: constraint violation " +
               format("%.2e <= %.2e", viol, options_.constraint_tolerance);
    return SolverStatus::kSuccess;
  }
  shift_hits_ = near_shift ? shift_hits_ + 1 : 0;
  if (diverged() || shift_hits_ >= kMaxShiftHits) {
    *message = "the objective decreases without bound (f = " + format("%.3g", model_.f) + ")";
    return SolverStatus::kUnbounded;
  }
  chasing_ = near_shift;
  if (near_shift) radius_ = std::max(radius_, 1e4);  // rejections at the shift shrank it
  const bool at_cap = model_.rho >= settings_.max_penalty;
  if (at_cap && viol > options_.constraint_tolerance && viol > 0.9 * prev_violation_) {
    if (++stalls_ >= 2) {
      *message = "constraint violation stalled at " + format("%.3e", viol) +
                 " with the penalty at its cap " + format("%.1e", settings_.max_penalty);
      // A tiny stalled violation is the floor of what cost differences resolve in double
      // precision (constraint_tolerance near roundoff), not infeasibility.
      if (viol <= settings_.acceptable_violation) {
        *message +=
            ", within acceptable_violation " + format("%.1e", settings_.acceptable_violation);
        return SolverStatus::kAcceptable;
      }
      *message += ": the problem may be infeasible";
      return SolverStatus::kInfeasible;
    }
  } else {
    stalls_ = 0;
  }
  // Feasible enough already: a larger penalty would only worsen the inner conditioning.
  if (viol > options_.constraint_tolerance &&
      viol > settings_.violation_reduction * prev_violation_)
    model_.rho = std::min(settings_.max_penalty, model_.rho * settings_.penalty_growth);
  prev_violation_ = viol;
  if (state_.inner >= options_.max_iterations) {
    *message = "iteration limit (max_iterations = " + std::to_string(options_.max_iterations) +
               ") reached";
    return SolverStatus::kMaxIterations;
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------

// f(x) and the constraint violation of the final point, whatever the status; NaN where the
// NLP fails or throws there, and *threw set when it throws.
double objective_at(Nlp& nlp, const double* x, bool* threw) {
  double f = galileo::kNaN;
  try {
    if (!nlp.objective(x, &f)) f = galileo::kNaN;
  } catch (...) {
    f = galileo::kNaN;
    *threw = true;
  }
  return f;
}

double violation_at(Nlp& nlp, const double* x, bool* threw) {
  try {
    return galileo::max_constraint_violation(nlp, x);
  } catch (...) {
    *threw = true;
    return galileo::kNaN;
  }
}

class CeresBackend final : public galileo::NlpBackendBase {
 public:
  CeresBackend() : NlpBackendBase("ceres") {}

 protected:
  bool check_options(const SolverOptions& options, std::string* error) const override {
    Settings s;
    return parse_settings(options, &s, error);
  }

  void do_solve(galileo::TimedNlp& nlp, const SolverOptions& options, Clock::time_point start,
                galileo::BackendRun* run) override {
    Settings settings;
    std::string why;
    if (!parse_settings(options, &settings, &why)) throw galileo::Error(why);
    AugmentedLagrangian al(nlp, options, settings, start);
    std::string message;
    run->status = al.run(&message);
    run->iterations = al.inner();
    run->message = message + " (outer " + std::to_string(al.outer()) + ", inner " +
                   std::to_string(al.inner()) + ")";
    if (run->status == SolverStatus::kEvaluationError && !al.exception_message().empty()) {
      // The place before what was thrown there (the base adds the place only where missing).
      const std::string where = nlp.failure_message();
      if (!where.empty()) run->message += ": " + where;
      run->message += ": an evaluation threw: " + al.exception_message();
    }
    const std::vector<double> x(al.z().begin(), al.z().begin() + nlp.num_variables());
    bool threw = false;
    run->objective = objective_at(nlp, x.data(), &threw);
    run->max_constraint_violation = violation_at(nlp, x.data(), &threw);
    run->solution.constraint_multipliers = al.multipliers();
    // The base evaluates a NaN objective or violation again, unguarded: a final point where
    // the NLP throws is not handed to it.
    if (!threw) run->solution.x = x;
  }
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_backend("ceres", CERES_VERSION_STRING,
                        "augmented Lagrangian over Ceres bound-constrained least squares",
                        [](const Config& p) { return galileo::make_backend<CeresBackend>(p); });
}
