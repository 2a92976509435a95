// NLopt as a Galileo NLP backend: SLSQP (dense SQP) for small problems, AUGLAG (augmented
// Lagrangian around a bound-constrained L-BFGS or MMA) for larger ones. NLopt's headers stay
// in this file.
//
// backend_options (every one optional; anything else is refused):
//   algorithm            auto (default) | slsqp | auglag. auto picks slsqp up to
//                        slsqp_max_variables variables and auglag above.
//   local_algorithm      lbfgs (default) | mma: auglag's subproblem solver.
//   slsqp_max_variables  default 500. SLSQP is dense (O(n^3) work per iteration, n x n
//                        memory; one core solves a brachistochrone transcription in 0.2 s
//                        at n = 132, 27 s at 484, 9 min at 964), so asking slsqp for a
//                        larger problem is refused with invalid_problem rather than left to
//                        run for minutes or hours.
//   xtol_rel, ftol_rel   relative step / objective change to stop at (default: tolerance).
//   ftol_abs             absolute objective change to stop at (default: off).
//
// Generic options: max_iterations caps objective evaluations (NLopt's maxeval), and the
// summary's iterations count objective evaluations too (line-search trials included);
// time_limit is maxtime; constraint_tolerance is every constraint's NLopt tolerance.
// on_iteration is called at each objective evaluation with a gradient, with that
// evaluation's index as the iteration. NLopt has no log of its own for verbosity 2.
// NLopt stops on small changes, not on a KKT test, so every stop is checked against the
// constraints at the final point before it is called a success.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <Eigen/Dense>
#include <galileo/plugin/plugin.hpp>
#include <limits>
#include <nlopt.hpp>
#include <string>
#include <vector>

#include "galileo/core/backend_base.hpp"
#include "galileo/core/error.hpp"
#include <galileo/core/constants.hpp>

namespace galileo {
namespace {

using Clock = NlpBackendBase::Clock;

constexpr int kDefaultSlsqpMaxVariables = 500;
// Bounds at or beyond this magnitude mean "none" (Ipopt's convention, which models may use).
constexpr double kNoBound = 1e20;
// An objective below this at a feasible point is taken as unbounded (NLopt's stopval).
constexpr double kUnboundedObjective = -1e20;
// NLopt wants each constraint block's gradient dense (rows x n); blocks of at most this many
// doubles keep AUGLAG's scratch memory bounded on large transcriptions.
constexpr std::size_t kMaxBlockDoubles = std::size_t{1} << 22;
// Gradient evaluations looked at to tell a stall at the optimum from one on the way.
constexpr int kStallWindow = 5;
// SLSQP restarts after a premature stop at an infeasible point (see optimize()).
constexpr int kMaxRestarts = 3;
constexpr double kNan = galileo::kNaN;

const std::vector<std::string> kOptionNames = {
    "algorithm", "local_algorithm", "slsqp_max_variables", "xtol_rel", "ftol_rel", "ftol_abs"};

enum class Algorithm { kAuto, kSlsqp, kAuglag };

struct Settings {
  Algorithm algorithm = Algorithm::kAuto;
  nlopt::algorithm local = nlopt::LD_LBFGS;
  int slsqp_max_variables = kDefaultSlsqpMaxVariables;
  double xtol_rel = 0;  // 0: from SolverOptions::tolerance
  double ftol_rel = 0;
  double ftol_abs = 0;  // 0: off (NLopt's convention)
};

std::string one_of(const Config& v, const std::string& key,
                   const std::vector<std::string>& allowed) {
  const std::string& s = v.as_string();
  if (std::find(allowed.begin(), allowed.end(), s) != allowed.end()) return s;
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  v.fail("'" + s + "' is not a valid value of NLopt option '" + key + "' (valid: " + list + ")" +
         galileo::did_you_mean(s, allowed));
}

double positive(const Config& v, const std::string& key) {
  const double d = v.as_double();
  if (!(d > 0)) v.fail("NLopt option '" + key + "' must be > 0, got " + v.as_string());
  return d;
}

void read_option(const std::string& key, const Config& v, Settings* s) {
  if (key == "algorithm") {
    const std::string a = one_of(v, key, {"auto", "slsqp", "auglag"});
    s->algorithm = a == "slsqp"    ? Algorithm::kSlsqp
                   : a == "auglag" ? Algorithm::kAuglag
                                   : Algorithm::kAuto;
  } else if (key == "local_algorithm") {
    s->local = one_of(v, key, {"lbfgs", "mma"}) == "mma" ? nlopt::LD_MMA : nlopt::LD_LBFGS;
  } else if (key == "slsqp_max_variables") {
    s->slsqp_max_variables = v.as_int();
    if (s->slsqp_max_variables < 1) v.fail("NLopt option 'slsqp_max_variables' must be >= 1");
  } else if (key == "xtol_rel") {
    s->xtol_rel = positive(v, key);
  } else if (key == "ftol_rel") {
    s->ftol_rel = positive(v, key);
  } else if (key == "ftol_abs") {
    s->ftol_abs = positive(v, key);
  } else {
    v.fail("unknown NLopt option '" + key + "'" + galileo::did_you_mean(key, kOptionNames));
  }
}

// The backend options; false with a located reason on the first bad one.
bool read_settings(const SolverOptions& options, Settings* s, std::string* error) {
  if (options.hessian != galileo::HessianStrategy::kExact) {
    *error =
        "nlopt's algorithms use no Hessian (they build their own quasi-Newton model): "
        "solver.hessian must be exact, not " +
        galileo::to_string(options.hessian);
    return false;
  }
  const auto read = [&](const std::string& key, const Config& v) { read_option(key, v, s); };
  if (!galileo::read_backend_options(options, read, error)) return false;
  if (s->xtol_rel == 0) s->xtol_rel = options.tolerance;
  if (s->ftol_rel == 0) s->ftol_rel = options.tolerance;
  return true;
}

double feasibility_threshold(const SolverOptions& options) {
  return std::max(10 * options.constraint_tolerance, 1e-6);
}

double to_nlopt_bound(double b) {
  if (b <= -kNoBound) return -HUGE_VAL;
  if (b >= kNoBound) return HUGE_VAL;
  return b;
}

// One NLopt constraint row: sign * (g_j(x) - rhs), = 0 or <= 0.
struct Row {
  int j;
  double sign;
  double rhs;
};

class Evaluator;

// Rows handed to NLopt as one mconstraint.
struct Block {
  Evaluator* evaluator;
  std::vector<Row> rows;
};

// The NLP in NLopt's form. Fixed variables (x_L == x_U, e.g. a given initial state) are taken
// out: MMA scales its steps by the bound range and would divide by zero on them.
struct Mapping {
  std::vector<int> free;             // NLopt variable k is NLP variable free[k]
  std::vector<int> reduced;          // NLP variable i -> NLopt index, -1 when fixed
  std::vector<double> lower, upper;  // of the free variables, +-HUGE_VAL for none
  std::vector<double> start;         // the NLP's initial point, projected onto the bounds
  std::vector<Block> equalities, inequalities;
};

void add_row(std::vector<Block>* blocks, std::size_t rows_per_block, Row r) {
  if (blocks->empty() || blocks->back().rows.size() == rows_per_block)
    blocks->push_back({nullptr, {}});
  blocks->back().rows.push_back(r);
}

std::string bound_error(const std::string& what, double lower, double upper) {
  return what + " has lower bound " + std::to_string(lower) + " above its upper bound " +
         std::to_string(upper);
}

// False with a reason when a bound pair is empty or the equalities outnumber the unknowns.
bool map_problem(const Nlp& nlp, Mapping* out, std::string* why) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::vector<double> xl(n), xu(n), gl(m), gu(m);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  out->start.resize(n);
  nlp.initial_point(out->start.data());
  out->reduced.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (!(xl[i] <= xu[i])) {
      *why = bound_error("variable " + nlp.variable_name(i), xl[i], xu[i]);
      return false;
    }
    out->start[i] = std::min(std::max(out->start[i], xl[i]), xu[i]);
    if (xl[i] == xu[i]) continue;
    out->reduced[i] = static_cast<int>(out->free.size());
    out->free.push_back(i);
    out->lower.push_back(to_nlopt_bound(xl[i]));
    out->upper.push_back(to_nlopt_bound(xu[i]));
  }
  const std::size_t width = std::max<std::size_t>(1, out->free.size());
  const std::size_t per_block = std::max<std::size_t>(1, kMaxBlockDoubles / width);
  for (int j = 0; j < m; ++j) {
    if (!(gl[j] <= gu[j])) {
      *why = bound_error("constraint " + nlp.constraint_name(j), gl[j], gu[j]);
      return false;
    }
    if (gl[j] == gu[j]) {
      add_row(&out->equalities, per_block, {j, 1.0, gl[j]});
      continue;
    }
    if (gu[j] < kNoBound) add_row(&out->inequalities, per_block, {j, 1.0, gu[j]});
    if (gl[j] > -kNoBound) add_row(&out->inequalities, per_block, {j, -1.0, gl[j]});
  }
  std::size_t equalities = 0;
  for (const Block& b : out->equalities) equalities += b.rows.size();
  if (equalities > out->free.size()) {  // SLSQP would fail with a misleading "bug" message
    *why = "too few degrees of freedom: " + std::to_string(equalities) +
           " equality constraints but " + std::to_string(out->free.size()) + " free variables";
    return false;
  }
  return true;
}

// Evaluates the NLP for NLopt on the free variables: caches g and the Jacobian per point
// (NLopt asks for each constraint block separately), enforces the limits and the callback,
// and records why it forced NLopt to stop.
class Evaluator {
 public:
  Evaluator(galileo::TimedNlp& nlp, const SolverOptions& options, Clock::time_point start,
            const Mapping& mapping)
      : nlp_(nlp),
        options_(options),
        start_(start),
        free_(mapping.free),
        n_(nlp.num_variables()),
        m_(nlp.num_constraints()),
        nr_(free_.size()),
        x_(mapping.start),
        xl_(n_),
        xu_(n_),
        gl_(m_),
        gu_(m_),
        grad_(n_),
        g_(m_),
        jac_(nlp.jacobian_nonzeros()),
        g_at_(nr_),
        jac_at_(nr_) {
    nlp.bounds(xl_.data(), xu_.data(), gl_.data(), gu_.data());
    build_jacobian_rows(mapping.reduced);
  }

  void attach(nlopt::opt* opt) { opt_ = opt; }

  double objective(const double* xr, double* grad) {
    if (stopped_ || !may_continue()) return HUGE_VAL;
    const int index = evaluations_++;
    load(xr);
    double f = 0;
    if (!nlp_.objective(x_.data(), &f) ||
        (grad != nullptr && !nlp_.gradient(x_.data(), grad_.data()))) {
      fail();
      return HUGE_VAL;
    }
    if (grad == nullptr) return f;
    for (std::size_t k = 0; k < nr_; ++k) grad[k] = grad_[free_[k]];
    return after_gradient(index, xr, f) ? f : HUGE_VAL;
  }

  void constraints(const Block& b, const double* xr, double* result, double* grad) {
    const std::size_t rows = b.rows.size();
    if (stopped_ || !ensure_constraints(xr) || (grad != nullptr && !ensure_jacobian(xr))) {
      if (!stopped_) fail();
      std::fill(result, result + rows, HUGE_VAL);
      return;
    }
    for (std::size_t k = 0; k < rows; ++k)
      result[k] = b.rows[k].sign * (g_[b.rows[k].j] - b.rows[k].rhs);
    if (grad == nullptr) return;
    std::fill(grad, grad + rows * nr_, 0.0);
    for (std::size_t k = 0; k < rows; ++k) {
      const Row& r = b.rows[k];
      for (int e = row_start_[r.j]; e < row_start_[r.j + 1]; ++e)
        grad[k * nr_ + row_col_[e]] += r.sign * jac_[row_value_[e]];
    }
  }

  // The full NLP point of NLopt's x.
  std::vector<double> expand(const std::vector<double>& xr) {
    load(xr.data());
    return x_;
  }

  // Largest bound or constraint violation at NLopt's x (NaN when g cannot be evaluated).
  double violation_at(const double* xr) {
    if (!ensure_constraints(xr)) return kNan;
    load(xr);
    return violation();
  }

  // Stops NLopt after a failed evaluation, keeping the model's message (later evaluations
  // may replace it).
  void fail(const std::string& why = {}) {
    if (!stopped_) failure_ = why.empty() ? nlp_.failure_message() : why;
    stop(SolverStatus::kEvaluationError);
  }

  double elapsed() const { return NlpBackendBase::seconds_since(start_); }
  int evaluations() const { return evaluations_; }
  bool stopped() const { return stopped_; }
  SolverStatus stop_reason() const { return stop_reason_; }
  const std::vector<double>& recent_objectives() const { return recent_; }
  const std::string& failure_message() const { return failure_; }
  // Where the objective was seen below kUnboundedObjective (NLopt returns an earlier point).
  const std::vector<double>& unbounded_witness() const { return witness_; }

 private:
  // CSR view of the Jacobian triplets on the free columns, so that a block fills its dense
  // rows directly.
  void build_jacobian_rows(const std::vector<int>& reduced) {
    const int nnz = nlp_.jacobian_nonzeros();
    std::vector<int> rows(nnz), cols(nnz);
    nlp_.jacobian_structure(rows.data(), cols.data());
    row_start_.assign(m_ + 1, 0);
    for (int k = 0; k < nnz; ++k)
      if (reduced[cols[k]] >= 0) ++row_start_[rows[k] + 1];
    for (int j = 0; j < m_; ++j) row_start_[j + 1] += row_start_[j];
    row_col_.resize(row_start_[m_]);
    row_value_.resize(row_start_[m_]);
    std::vector<int> next(row_start_.begin(), row_start_.end() - 1);
    for (int k = 0; k < nnz; ++k) {
      if (reduced[cols[k]] < 0) continue;
      const int e = next[rows[k]]++;
      row_col_[e] = reduced[cols[k]];
      row_value_[e] = k;
    }
  }

  void load(const double* xr) {
    for (std::size_t k = 0; k < nr_; ++k) x_[free_[k]] = xr[k];
  }

  bool same_point(const std::vector<double>& at, const double* xr) const {
    return std::equal(at.begin(), at.end(), xr);
  }

  bool ensure_constraints(const double* xr) {
    if (g_valid_ && same_point(g_at_, xr)) return true;
    load(xr);
    g_valid_ = m_ == 0 || nlp_.constraints(x_.data(), g_.data());
    std::copy(xr, xr + nr_, g_at_.begin());
    return g_valid_;
  }

  bool ensure_jacobian(const double* xr) {
    if (jac_valid_ && same_point(jac_at_, xr)) return true;
    load(xr);
    jac_valid_ = m_ == 0 || nlp_.jacobian(x_.data(), jac_.data());
    std::copy(xr, xr + nr_, jac_at_.begin());
    return jac_valid_;
  }

  // Largest bound or constraint violation at x_; g_ must hold g(x_).
  double violation() const {
    double v = 0;
    for (int i = 0; i < n_; ++i) v = std::max({v, xl_[i] - x_[i], x_[i] - xu_[i]});
    for (int j = 0; j < m_; ++j) v = std::max({v, gl_[j] - g_[j], g_[j] - gu_[j]});
    return v;
  }

  // One progress report per gradient evaluation. NLopt evaluates the constraints at this
  // point right after the objective, so computing them here costs nothing (cached).
  bool after_gradient(int index, const double* xr, double f) {
    if (!ensure_constraints(xr)) {
      fail();
      return false;
    }
    const double infeasibility = violation();
    recent_.push_back(f);
    if (static_cast<int>(recent_.size()) > kStallWindow) recent_.erase(recent_.begin());
    // AUGLAG hands its subproblem stopval = -inf, so an unbounded objective is caught here.
    if (f < kUnboundedObjective && infeasibility <= feasibility_threshold(options_)) {
      witness_.assign(xr, xr + nr_);
      return stop(SolverStatus::kUnbounded);
    }
    if (options_.on_iteration) {
      const IterationInfo info{index, f, infeasibility, kNan, kNan, kNan, elapsed()};
      if (!options_.on_iteration(info)) return stop(SolverStatus::kInterrupted);
    }
    return true;
  }

  // NLopt checks its own limits too; these catch what it misses (AUGLAG's subproblem
  // budget, a time limit shorter than one evaluation) and the interrupt flag.
  bool may_continue() {
    if (options_.interrupt != nullptr && options_.interrupt->load())
      return stop(SolverStatus::kInterrupted);
    if (elapsed() > options_.time_limit_s) return stop(SolverStatus::kTimeLimit);
    if (evaluations_ >= options_.max_iterations) return stop(SolverStatus::kMaxIterations);
    return true;
  }

  bool stop(SolverStatus why) {
    if (!stopped_) stop_reason_ = why;
    stopped_ = true;
    if (opt_ != nullptr) opt_->force_stop();
    return false;
  }

  galileo::TimedNlp& nlp_;
  const SolverOptions& options_;
  Clock::time_point start_;
  nlopt::opt* opt_ = nullptr;
  const std::vector<int>& free_;
  int n_, m_;
  std::size_t nr_;
  std::vector<double> x_, xl_, xu_, gl_, gu_;
  std::vector<double> grad_, g_, jac_, g_at_, jac_at_;
  bool g_valid_ = false, jac_valid_ = false;
  std::vector<int> row_start_, row_col_, row_value_;
  std::vector<double> recent_, witness_;
  std::string failure_;
  int evaluations_ = 0;
  bool stopped_ = false;
  SolverStatus stop_reason_ = SolverStatus::kInterrupted;
};

// The callbacks keep a throwing model's message (NLopt's wrapper would replace it by its own).
double objective_callback(unsigned, const double* x, double* grad, void* data) {
  Evaluator& ev = *static_cast<Evaluator*>(data);
  try {
    return ev.objective(x, grad);
  } catch (const std::exception& e) {
    ev.fail(e.what());
    return HUGE_VAL;
  }
}

void constraint_callback(unsigned m, double* result, unsigned, const double* x, double* grad,
                         void* data) {
  const Block& b = *static_cast<const Block*>(data);
  try {
    b.evaluator->constraints(b, x, result, grad);
  } catch (const std::exception& e) {
    b.evaluator->fail(e.what());
    std::fill(result, result + m, HUGE_VAL);
  }
}

void set_stopping(nlopt::opt& opt, const Settings& s) {
  opt.set_xtol_rel(s.xtol_rel);
  opt.set_ftol_rel(s.ftol_rel);
  if (s.ftol_abs > 0) opt.set_ftol_abs(s.ftol_abs);
}

// Builds the optimizer; NLopt reports bad arguments by throwing std::invalid_argument.
void configure(nlopt::opt& opt, const Settings& s, const SolverOptions& options, Mapping& mapping,
               Evaluator& ev) {
  opt.set_lower_bounds(mapping.lower);
  opt.set_upper_bounds(mapping.upper);
  opt.set_min_objective(objective_callback, &ev);
  for (Block& b : mapping.equalities)
    opt.add_equality_mconstraint(constraint_callback, &b,
                                 std::vector<double>(b.rows.size(), options.constraint_tolerance));
  for (Block& b : mapping.inequalities)
    opt.add_inequality_mconstraint(
        constraint_callback, &b, std::vector<double>(b.rows.size(), options.constraint_tolerance));
  set_stopping(opt, s);
  opt.set_maxeval(options.max_iterations);
  if (std::isfinite(options.time_limit_s)) opt.set_maxtime(options.time_limit_s);
  opt.set_stopval(kUnboundedObjective);
  if (opt.get_algorithm() == nlopt::LD_AUGLAG) {
    nlopt::opt local(s.local, opt.get_dimension());
    set_stopping(local, s);
    opt.set_local_optimizer(local);
  }
}

// How NLopt ended. Its C++ wrapper reports every negative result as an exception.
struct Outcome {
  nlopt::result rc = nlopt::FAILURE;
  std::string why;           // NLopt's own message, when it gave one
  bool local_stall = false;  // AUGLAG's local optimizer gave up (see run())
};

Outcome run(nlopt::opt& opt, std::vector<double>& x) {
  Outcome out;
  double f = 0;
  try {
    out.rc = opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    out.rc = nlopt::ROUNDOFF_LIMITED;
  } catch (const nlopt::forced_stop&) {
    out.rc = nlopt::FORCED_STOP;
  } catch (const std::invalid_argument& e) {
    out.rc = nlopt::INVALID_ARGS;
    out.why = e.what();
  } catch (const std::bad_alloc&) {
    out.rc = nlopt::OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    out.rc = nlopt::FAILURE;
    // NLopt's L-BFGS reports a failed line search as a bare FAILURE, which AUGLAG passes on
    // without a message: that is a stall like SLSQP's ROUNDOFF_LIMITED, not a crash.
    if (opt.get_errmsg() != nullptr)
      out.why = opt.get_errmsg();
    else
      out.local_stall = opt.get_algorithm() == nlopt::LD_AUGLAG;
    if (out.why.empty() && !out.local_stall) out.why = e.what();
  }
  return out;
}

bool restartable(const Outcome& out) {
  return out.rc == nlopt::SUCCESS || out.rc == nlopt::FTOL_REACHED ||
         out.rc == nlopt::XTOL_REACHED || out.rc == nlopt::ROUNDOFF_LIMITED;
}

// SLSQP's ftol and xtol compare successive iterates, not the KKT conditions, so they can fire
// before the constraints are met (typically with a tolerance of 1e-6 or looser). A restart
// from there (with a fresh BFGS matrix) finishes the job, as long as each run at least
// halves the violation; the limits stay global (the evaluator enforces them).
Outcome optimize(nlopt::opt& opt, std::vector<double>& x, Evaluator& ev,
                 const SolverOptions& options, bool slsqp) {
  Outcome out = run(opt, x);
  double previous = HUGE_VAL;
  for (int r = 0; slsqp && r < kMaxRestarts && restartable(out) && !ev.stopped(); ++r) {
    const double v = ev.violation_at(x.data());
    if (!(v > feasibility_threshold(options)) || !(v < 0.5 * previous)) break;
    previous = v;
    const int evaluations_left = options.max_iterations - ev.evaluations();
    const double time_left = options.time_limit_s - ev.elapsed();
    if (evaluations_left <= 0 || !(time_left > 0)) break;
    opt.set_maxeval(evaluations_left);
    if (std::isfinite(time_left)) opt.set_maxtime(time_left);
    out = run(opt, x);
  }
  return out;
}

// The objective at the last kStallWindow gradient evaluations is within NLopt's relaxed
// (10x, as SLSQP applies itself at a failed line search) ftol of the final one.
bool objective_stalled(const std::vector<double>& recent, double f, const Settings& s) {
  if (static_cast<int>(recent.size()) < kStallWindow || !std::isfinite(f)) return false;
  const double slack = 10 * std::max(s.ftol_rel * std::max(1.0, std::fabs(f)), s.ftol_abs);
  return std::all_of(recent.end() - kStallWindow, recent.end(),
                     [&](double r) { return std::fabs(r - f) <= slack; });
}

// SLSQP's ftol and xtol tests compare successive iterates: on an unbounded problem they
// fire at a point where the objective is still falling. A success is therefore checked for
// first-order stationarity: the least-squares residual of grad f + J_A^T lambda + mu over
// the equalities and the active rows and bounds (signs left free, so this is a necessary
// condition), relative to max(1, |grad f|). NaN when it cannot be computed (too large).
double stationarity_residual(Nlp& nlp, const std::vector<double>& x, double active_tol) {
  const int n = nlp.num_variables(), m = nlp.num_constraints(), nnz = nlp.jacobian_nonzeros();
  if (n == 0) return 0;
  if (static_cast<double>(n) * (n + m) > 4e6) return kNan;  // dense check only
  std::vector<double> xl(n), xu(n), gl(m), gu(m), g(m), grad(n), values(nnz);
  std::vector<int> rows(nnz), cols(nnz);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  if (!nlp.gradient(x.data(), grad.data()) || !nlp.constraints(x.data(), g.data()) ||
      !nlp.jacobian(x.data(), values.data()))
    return kNan;
  nlp.jacobian_structure(rows.data(), cols.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
  for (int k = 0; k < nnz; ++k) J(rows[k], cols[k]) += values[k];
  std::vector<int> active_rows, active_vars;
  for (int j = 0; j < m; ++j)
    if (g[j] - gl[j] <= active_tol || gu[j] - g[j] <= active_tol) active_rows.push_back(j);
  for (int i = 0; i < n; ++i)
    if (x[i] - xl[i] <= active_tol || xu[i] - x[i] <= active_tol) active_vars.push_back(i);
  const int k = static_cast<int>(active_rows.size() + active_vars.size());
  const Eigen::Map<const Eigen::VectorXd> gf(grad.data(), n);
  Eigen::VectorXd r = gf;
  if (k > 0) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, k);
    for (std::size_t c = 0; c < active_rows.size(); ++c)
      A.col(c) = J.row(active_rows[c]).transpose();
    for (std::size_t c = 0; c < active_vars.size(); ++c)
      A(active_vars[c], active_rows.size() + c) = 1;
    const Eigen::VectorXd lambda = A.colPivHouseholderQr().solve(-gf);
    r = gf + A * lambda;
  }
  return r.lpNorm<Eigen::Infinity>() / std::max(1.0, gf.lpNorm<Eigen::Infinity>());
}

// Above this relative residual a "converged" stop is no optimum.
double stationarity_threshold(const SolverOptions& options) {
  return std::max(1e-4, std::sqrt(options.tolerance));
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string describe_stop(SolverStatus why, const SolverOptions& options) {
  switch (why) {
    case SolverStatus::kUnbounded:
      return "objective below " + format_number(kUnboundedObjective) +
             " at a feasible point: the problem may be unbounded";
    case SolverStatus::kMaxIterations:
      return "maximum number of objective evaluations (" + std::to_string(options.max_iterations) +
             ") reached";
    case SolverStatus::kTimeLimit:
      return "time limit reached";
    case SolverStatus::kEvaluationError:
      return "a model evaluation failed";
    default:
      return "interrupted (callback or interrupt flag)";
  }
}

std::string describe(const Outcome& out, const Evaluator& ev, const SolverOptions& options) {
  if (ev.stopped()) return describe_stop(ev.stop_reason(), options);
  switch (out.rc) {
    case nlopt::SUCCESS:
      return "converged";
    case nlopt::STOPVAL_REACHED:
      return describe_stop(SolverStatus::kUnbounded, options);
    case nlopt::FTOL_REACHED:
      return "objective change below ftol";
    case nlopt::XTOL_REACHED:
      return "step below xtol";
    case nlopt::MAXEVAL_REACHED:
      return describe_stop(SolverStatus::kMaxIterations, options);
    case nlopt::MAXTIME_REACHED:
      return describe_stop(SolverStatus::kTimeLimit, options);
    case nlopt::ROUNDOFF_LIMITED:
      return "no further progress (roundoff limited)";
    case nlopt::FORCED_STOP:
      return describe_stop(SolverStatus::kInterrupted, options);
    case nlopt::INVALID_ARGS:
      return "invalid arguments";
    case nlopt::OUT_OF_MEMORY:
      return "out of memory";
    default:
      return out.local_stall ? "the local optimizer made no further progress" : "failed";
  }
}

// Maps NLopt's result to a status; `feasible` is the final point's check. When we forced the
// stop, our reason wins: NLopt's L-BFGS does not check the flag inside its line search and
// reports the cut-off search as a FAILURE.
SolverStatus map_status(const Outcome& out, const Evaluator& ev, bool feasible, bool stalled) {
  if (ev.stopped()) return ev.stop_reason();
  switch (out.rc) {
    case nlopt::SUCCESS:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED:
      return feasible ? SolverStatus::kSuccess : SolverStatus::kInfeasible;
    case nlopt::STOPVAL_REACHED:
      return feasible ? SolverStatus::kUnbounded : SolverStatus::kInfeasible;
    case nlopt::MAXEVAL_REACHED:
      return SolverStatus::kMaxIterations;
    case nlopt::MAXTIME_REACHED:
      return SolverStatus::kTimeLimit;
    case nlopt::ROUNDOFF_LIMITED:
      break;
    case nlopt::FORCED_STOP:
      return SolverStatus::kInterrupted;
    case nlopt::INVALID_ARGS:
      return SolverStatus::kInvalidProblem;
    case nlopt::FAILURE:
      if (out.local_stall) break;
      return feasible ? SolverStatus::kFailure : SolverStatus::kInfeasible;
    default:
      return SolverStatus::kFailure;
  }
  // No further progress: feasibility decides, then whether the objective had settled.
  if (!feasible) return SolverStatus::kInfeasible;
  return stalled ? SolverStatus::kSuccess : SolverStatus::kNumericalError;
}

class NloptBackend final : public galileo::NlpBackendBase {
 public:
  NloptBackend() : NlpBackendBase("nlopt") {}

 protected:
  bool check_options(const SolverOptions& options, std::string* error) const override {
    Settings s;
    return read_settings(options, &s, error);
  }

  void do_solve(galileo::TimedNlp& nlp, const SolverOptions& options, Clock::time_point start,
                galileo::BackendRun* run) override {
    Settings settings;
    run->status = SolverStatus::kInvalidProblem;
    if (!read_settings(options, &settings, &run->message)) return;
    const int n = nlp.num_variables();
    const bool slsqp =
        settings.algorithm == Algorithm::kSlsqp ||
        (settings.algorithm == Algorithm::kAuto && n <= settings.slsqp_max_variables);
    if (slsqp && n > settings.slsqp_max_variables) {
      run->message = refuse_slsqp(n, settings.slsqp_max_variables);
      return;
    }
    Mapping mapping;
    if (!map_problem(nlp, &mapping, &run->message)) return;
    Evaluator ev(nlp, options, start, mapping);
    for (Block& b : mapping.equalities) b.evaluator = &ev;
    for (Block& b : mapping.inequalities) b.evaluator = &ev;

    std::vector<double> x;
    for (int i : mapping.free) x.push_back(mapping.start[i]);
    Outcome out;
    out.rc = nlopt::MAXEVAL_REACHED;  // max_iterations 0: stay at the start
    try {
      nlopt::opt opt(slsqp ? nlopt::LD_SLSQP : nlopt::LD_AUGLAG, static_cast<unsigned>(x.size()));
      ev.attach(&opt);
      configure(opt, settings, options, mapping, ev);
      if (x.empty())
        out.rc = nlopt::SUCCESS;  // every variable fixed: nothing to optimize
      else if (options.max_iterations > 0)
        out = optimize(opt, x, ev, options, slsqp);
    } catch (const std::invalid_argument& e) {  // configure() refused something
      out.rc = nlopt::INVALID_ARGS;
      out.why = e.what();
    }
    run->iterations = ev.evaluations();
    if (!ev.unbounded_witness().empty()) x = ev.unbounded_witness();
    run->solution.x = ev.expand(x);
    finish(nlp, options, settings, out, ev, slsqp ? "SLSQP" : "AUGLAG", run);
  }

 private:
  static std::string refuse_slsqp(int n, int limit) {
    return "the problem has " + std::to_string(n) +
           " variables, above slsqp_max_variables = " + std::to_string(limit) +
           ": SLSQP is dense (O(n^3) per iteration, n x n memory); use algorithm: auglag or "
           "the ipopt backend (or raise slsqp_max_variables)";
  }

  // Objective, violation, status and message at the final point.
  static void finish(Nlp& nlp, const SolverOptions& options, const Settings& settings,
                     const Outcome& out, const Evaluator& ev, const char* algorithm,
                     galileo::BackendRun* s) {
    const std::vector<double>& x = s->solution.x;
    double f = kNan;
    if (!nlp.objective(x.data(), &f)) f = kNan;
    s->objective = f;
    s->max_constraint_violation = galileo::max_constraint_violation(nlp, x.data());
    const bool feasible = s->max_constraint_violation <= feasibility_threshold(options);
    const bool stalled = objective_stalled(ev.recent_objectives(), f, settings);
    s->status = map_status(out, ev, feasible, stalled);
    s->message = std::string("NLopt ") + algorithm + " " +
                 nlopt_result_to_string(static_cast<nlopt_result>(out.rc)) + ": " +
                 describe(out, ev, options);
    if (!out.why.empty()) s->message += ": " + out.why;
    bool not_stationary = false;
    if (s->status == SolverStatus::kSuccess) {
      const double residual = stationarity_residual(nlp, x, feasibility_threshold(options));
      if (residual > stationarity_threshold(options)) {
        s->status = SolverStatus::kNumericalError;
        not_stationary = true;
        s->message += "; but the point is not stationary (relative KKT residual " +
                      format_number(residual) +
                      "): the objective may still decrease, or the problem be unbounded";
      }
    }
    if (s->status == SolverStatus::kEvaluationError && !ev.failure_message().empty())
      s->message += ": " + ev.failure_message();
    if (s->status == SolverStatus::kInfeasible)
      s->message += "; stopped at a point violating the constraints by " +
                    format_number(s->max_constraint_violation) + ": the problem may be infeasible";
    if (s->status == SolverStatus::kNumericalError && !not_stationary)
      s->message += "; the final point is feasible (violation " +
                    format_number(s->max_constraint_violation) +
                    ") but the objective had not settled";
  }
};

std::string nlopt_version_string() {
  int major = 0, minor = 0, bugfix = 0;
  nlopt::version(major, minor, bugfix);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix);
}

}  // namespace
}  // namespace galileo

GALILEO_PLUGIN(registrar) {
  registrar.add_backend(
      "nlopt", galileo::nlopt_version_string(),
      "NLopt: SLSQP (dense SQP, small problems) and AUGLAG (augmented "
      "Lagrangian with L-BFGS or MMA, larger ones)",
      [](const galileo::Config& p) { return galileo::make_backend<galileo::NloptBackend>(p); });
}
