// ocp_sqp: sequential quadratic programming on NLPs with a stage structure (an LGR
// transcription with fixed durations and control_degree = degree; any other NLP is one
// dense stage, which is correct but only fast when small). Each iteration condenses
// the linearized NLP stage by stage (stage_condenser.hpp) and solves the stage QP with the
// Riccati-based interior-point method (ocp_ipm.hpp); an l1 merit function with Armijo
// backtracking globalizes the step [Nocedal & Wright, 2nd ed., section 18.3].
//
// The Hessian is the Nlp's: exact (with the QP's multipliers), or Gauss-Newton when the
// options ask for it (solve_problem wraps the Nlp). limited-memory is refused.
//
// backend_options: settings.hpp.
//
// prepare() and feedback() split one full-step iteration around the new variable bounds
// (NlpBackend); the feedback rewrites only the condensed QP's bounds (StageCondenser::
// update_bounds) and allocates nothing until its step is taken.
//
// Convergence: the NLP's constraint violation below constraint_tolerance and its
// stationarity |grad f + J^T lambda + bound multipliers|_inf below tolerance, scaled like
// Ipopt's by max(1, mean |multiplier| / 100).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <galileo/core/memory.hpp>
#include <galileo/plugin/plugin.hpp>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "galileo/core/backend_base.hpp"
#include "galileo/core/error.hpp"
#include "galileo/qp/fixed_variables.hpp"
#include "galileo/qp/ocp_ipm.hpp"
#include "galileo/qp/stage_condenser.hpp"
#include "settings.hpp"

namespace galileo {
namespace {

using Clock = NlpBackendBase::Clock;
using ocp_sqp::QpDump;
using ocp_sqp::read_settings;
using ocp_sqp::SqpSettings;

constexpr double kInconsistentMultiplier = 1e5;
constexpr double kInexactQpStationarity = 1e-6;

// An exact Hessian may be indefinite: each stage block [R S; S^T Q] that is not positive
// definite gets its eigenvalues projected onto [eps, inf) (acados' "project"), which keeps
// the QP convex and the step a descent direction of the merit function. The buffers are made
// on the first call; Eigen's eigensolver still allocates a vector per projected block.
class Convexifier {
 public:
  void operator()(galileo::qp::OcpQp* qp) {
    if (st_.size() != qp->stages.size()) {
      st_.clear();
      st_.reserve(qp->stages.size());  // built in place: an LLT copy reads its unset status
      for (const galileo::qp::OcpQpStage& s : qp->stages) st_.emplace_back(s.nu() + s.nx());
    }
    for (std::size_t k = 0; k < qp->stages.size(); ++k) {
      galileo::qp::OcpQpStage& s = qp->stages[k];
      Block& b = st_[k];
      const int nu = s.nu(), nx = s.nx(), nz = nu + nx;
      if (nz == 0) continue;
      Eigen::MatrixXd& M = b.M;
      M.topLeftCorner(nu, nu) = s.R;
      M.topRightCorner(nu, nx) = s.S;
      M.bottomLeftCorner(nx, nu) = s.S.transpose();
      M.bottomRightCorner(nx, nx) = s.Q;
      const double eps = 1e-8 * std::max(1.0, M.diagonal().cwiseAbs().maxCoeff());
      b.llt.compute(M);
      if (b.llt.info() == Eigen::Success &&
          (b.llt.matrixLLT().diagonal().array().square() > eps).all())
        continue;
      b.es.compute(M);
      b.lam = b.es.eigenvalues().cwiseMax(eps);
      b.VL.noalias() = b.es.eigenvectors() * b.lam.asDiagonal();
      M.noalias() = b.VL * b.es.eigenvectors().transpose();
      s.R = M.topLeftCorner(nu, nu);
      s.S = M.topRightCorner(nu, nx);
      s.Q = M.bottomRightCorner(nx, nx);
    }
  }

 private:
  struct Block {
    explicit Block(int nz) : M(nz, nz), VL(nz, nz), lam(nz), llt(nz), es(nz) {}
    Eigen::MatrixXd M, VL;
    Eigen::VectorXd lam;
    Eigen::LLT<Eigen::MatrixXd> llt;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
  };
  std::vector<Block> st_;
};

// A number as an ostream prints it (%g): without the stream, whose set-up was a tenth of a
// real-time iteration's bookkeeping.
std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

class Sqp {
 public:
  Sqp(galileo::TimedNlp& nlp, const SolverOptions& o, const SqpSettings& s)
      : nlp_(nlp), o_(o), s_(s), n_(nlp.num_variables()), m_(nlp.num_constraints()) {
    xl_.resize(n_);
    xu_.resize(n_);
    gl_.resize(m_);
    gu_.resize(m_);
    nlp.bounds(xl_.data(), xu_.data(), gl_.data(), gu_.data());
    jr_.resize(nlp.jacobian_nonzeros());
    jc_.resize(jr_.size());
    nlp.jacobian_structure(jr_.data(), jc_.data());
    x_.resize(n_);
    grad_.resize(n_);
    g_.resize(m_);
    jac_.resize(jr_.size());
    hess_.resize(nlp.hessian_nonzeros());
    dx_.resize(n_);
    lam_new_.resize(m_);
    blam_new_.resize(n_);
    x_try_.resize(n_);
    g_try_.resize(m_);
    gl_new_.resize(m_);
    gu_new_.resize(m_);
    lambda_.assign(m_, 0.0);
    bound_lambda_.assign(n_, 0.0);
    qr_.message.reserve(galileo::qp::OcpIpm::kMessageCapacity);
  }

  SolverStatus run(galileo::qp::StageCondenser& cond, std::string* message) {
    start_ = Clock::now();
    start_point();
    double alpha = 0.0;
    for (iterations_ = 0;; ++iterations_) {
      double f = 0.0;
      if (!evaluate(&f, message)) return SolverStatus::kEvaluationError;
      const double viol = violation(g_.data(), false);
      // At the iteration limit the derivatives are needed only to test convergence, which a
      // violation above the tolerance already rules out (the real-time iteration's case).
      const bool last = iterations_ >= o_.max_iterations;
      double stat = std::nan("");
      if (!last || (iterations_ > 0 && viol <= o_.constraint_tolerance)) {
        if (!differentiate(message)) return SolverStatus::kEvaluationError;
        stat = stationarity();
      }
      if (!report(f, viol, stat, alpha, message)) return SolverStatus::kInterrupted;
      if (iterations_ > 0 && viol <= o_.constraint_tolerance &&
          stat <= o_.tolerance * dual_scale()) {
        *message = "converged: stationarity " + fmt(stat) + ", constraint violation " + fmt(viol);
        return SolverStatus::kSuccess;
      }
      if (o_.interrupt != nullptr && o_.interrupt->load()) {
        *message = "interrupted";
        return SolverStatus::kInterrupted;
      }
      if (NlpBackendBase::seconds_since(start_) > o_.time_limit_s) {
        *message = "time limit reached";
        return SolverStatus::kTimeLimit;
      }
      if (last) {
        *message = "iteration limit reached (" +
                   (std::isnan(stat) ? std::string() : "stationarity " + fmt(stat) + ", ") +
                   "violation " + fmt(viol) + ")";
        return SolverStatus::kMaxIterations;
      }
      if (const SolverStatus st = linearize(cond, message); st != SolverStatus::kSuccess) return st;
      if (const SolverStatus st = solve_qp(cond, message); st != SolverStatus::kSuccess) return st;
      alpha = step(f, s_.line_search);
    }
  }

  /// The real-time iteration's first half: everything of iteration 0 up to its QP.
  SolverStatus prepare(galileo::qp::StageCondenser& cond, std::string* message) {
    start_ = Clock::now();
    start_point();
    iterations_ = 0;
    double f = 0.0;
    if (!evaluate(&f, message) || !differentiate(message)) return SolverStatus::kEvaluationError;
    if (!report(f, violation(g_.data(), false), stationarity(), 0.0, message))
      return SolverStatus::kInterrupted;
    prepared_f_ = f;
    const SolverStatus st = linearize(cond, message);
    if (st == SolverStatus::kSuccess) ensure_ipm();  // the feedback then allocates nothing
    return st;
  }

  /// Its second half, with the nlp's new variable bounds: the QP and the full step.
  SolverStatus feedback(galileo::qp::StageCondenser& cond, std::string* message) {
    start_ = Clock::now();
    nlp_.bounds(xl_.data(), xu_.data(), gl_new_.data(), gu_new_.data());
    if (gl_new_ != gl_ || gu_new_ != gu_) {
      *message =
          "the constraint bounds changed between prepare and feedback (only variable bounds may)";
      return SolverStatus::kInvalidProblem;
    }
    if (!cond.rebind(xl_.data(), xu_.data(), gl_new_.data(), gu_new_.data()) ||
        !cond.update_bounds(x_.data(), &qp_)) {
      *message =
          "the variable bounds changed kind between prepare and feedback (a bound gained or lost)";
      return SolverStatus::kInvalidProblem;
    }
    if (const SolverStatus st = solve_qp(cond, message); st != SolverStatus::kSuccess) return st;
    const double alpha = step(prepared_f_, false);  // the real-time iteration's full step
    iterations_ = 1;
    double f = 0.0;
    if (!evaluate(&f, message)) return SolverStatus::kEvaluationError;
    const double viol = violation(g_.data(), false);
    if (!report(f, viol, std::nan(""), alpha, message)) return SolverStatus::kInterrupted;
    *message = "real-time iteration: one full step (violation " + fmt(viol) + ")";
    return SolverStatus::kMaxIterations;
  }

  const std::vector<double>& x() const { return x_; }
  /// The objective and the largest violation at x() (x stays within its bounds), if the
  /// last evaluation was there.
  bool evaluated() const { return evaluated_; }
  double objective() const { return f_; }
  double max_violation() const { return violation(g_.data(), false); }
  const std::vector<double>& lambda() const { return lambda_; }
  const std::vector<double>& bound_lambda() const { return bound_lambda_; }
  int iterations() const { return iterations_; }
  int qp_iterations() const { return qp_iterations_; }
  int inexact_qps() const { return inexact_qps_; }
  int convexified() const { return convexified_; }
  int cold_restarts() const { return cold_restarts_; }
  int whole_qp_fallbacks() const { return whole_qp_fallbacks_; }
  /// The last QP's variables removed as fixed (qp_eliminate_fixed), 0 if none.
  int fixed_eliminated() const { return fixed_eliminated_; }
  /// The condensed QP's and the interior-point solver's buffers and the last QP's solution,
  /// exchanged with *other (moved, not copied), so that the next solve on the same stages (an
  /// MPC's next cycle) sizes nothing: the workspaces of a real-time iteration were a tenth of
  /// its preparation. With warm_qp the solution's multipliers start the first QP
  /// (qp_warm_start across).
  struct Workspace {
    galileo::qp::OcpQp qp;
    std::unique_ptr<galileo::qp::OcpIpm> ipm;
    galileo::qp::OcpQpSolution solution;
    std::unique_ptr<galileo::qp::FixedVariables> fixed;
    galileo::qp::OcpQpSolution reduced_solution;
  };
  void swap_workspace(Workspace* other, bool warm_qp) {
    std::swap(qp_, other->qp);
    std::swap(ipm_, other->ipm);
    std::swap(qs_, other->solution);
    std::swap(fixed_, other->fixed);
    std::swap(qs_reduced_, other->reduced_solution);
    qs_warm_ = warm_qp && !qs_.u.empty();
  }
  /// Moves the carried QP solution's stages (OcpQpSolution::carry) to where the same part of
  /// the problem is now; how many moved.
  int carry_qp_solution(const std::vector<int>& from) { return qs_warm_ ? qs_.carry(from) : 0; }
  /// Where the QPs go with qp_dump (the backend's, across its solves).
  void dump_into(QpDump* dump) { dump_ = dump; }

 private:
  void start_point() {
    nlp_.initial_point(x_.data());
    for (int i = 0; i < n_; ++i) x_[i] = std::min(std::max(x_[i], xl_[i]), xu_[i]);
  }

  bool evaluate(double* f, std::string* message) {
    evaluated_ = nlp_.objective(x_.data(), f) && nlp_.constraints(x_.data(), g_.data());
    if (evaluated_) {
      f_ = *f;
      return true;
    }
    *message = "an evaluation failed at iteration " + std::to_string(iterations_) + ": " +
               nlp_.failure_message();
    return false;
  }

  bool differentiate(std::string* message) {
    if (nlp_.gradient(x_.data(), grad_.data()) && nlp_.jacobian(x_.data(), jac_.data()))
      return true;
    *message = "an evaluation failed at iteration " + std::to_string(iterations_) + ": " +
               nlp_.failure_message();
    return false;
  }

  // The iteration callback; false when it stops the solve.
  bool report(double f, double viol, double stat, double alpha, std::string* message) {
    if (!o_.on_iteration) return true;
    const IterationInfo info{
        iterations_, f, viol, stat, std::nan(""), alpha, NlpBackendBase::seconds_since(start_)};
    if (o_.on_iteration(info)) return true;
    *message = "stopped by the iteration callback";
    return false;
  }

  // The Hessian at x_ and the condensed QP of the linearization there.
  SolverStatus linearize(galileo::qp::StageCondenser& cond, std::string* message) {
    if (!nlp_.hessian(x_.data(), 1.0, lambda_.data(), hess_.data())) {
      *message = "the Hessian failed at iteration " + std::to_string(iterations_) + ": " +
                 nlp_.failure_message();
      return SolverStatus::kEvaluationError;
    }
    std::string why;
    if (!cond.condense(x_.data(), grad_.data(), g_.data(), jac_.data(), hess_.data(), &qp_, &why)) {
      *message = why;
      return SolverStatus::kNumericalError;
    }
    return SolverStatus::kSuccess;
  }

  // The QP's fixed variables, when they are eliminated: their pattern follows qp_'s bounds,
  // which allocates only when the reduced QP's sizes change.
  bool eliminating() {
    if (!s_.eliminate_fixed) return false;
    if (!fixed_)
      fixed_ = std::make_unique<galileo::qp::FixedVariables>(qp_);
    else if (!fixed_->matches(qp_))
      fixed_->update_pattern(qp_);
    return fixed_->num_fixed() > 0;
  }

  // The interior-point solver for the QP solved (the reduced one when eliminating), sized by
  // the first one (or adopted, see swap_workspace), with this solve's settings.
  galileo::qp::OcpIpm::Options ipm_options() const {
    galileo::qp::OcpIpm::Options io = ipm_ ? ipm_->options() : galileo::qp::OcpIpm::Options();
    io.max_iterations = s_.qp_max_iterations;
    const double t = s_.qp_tolerance > 0 ? s_.qp_tolerance
                                         : 0.1 * std::min(o_.tolerance, o_.constraint_tolerance);
    io.tol_stationarity = io.tol_feasibility = io.tol_complementarity = t;
    return io;
  }
  static void fit(const galileo::qp::OcpQp& qp, const galileo::qp::OcpIpm::Options& io,
                  std::unique_ptr<galileo::qp::OcpIpm>* ipm) {
    if (*ipm && (*ipm)->fits(qp))
      (*ipm)->options() = io;
    else
      *ipm = std::make_unique<galileo::qp::OcpIpm>(qp, io);
  }
  void ensure_ipm() {
    const bool reduced = eliminating();
    fit(reduced ? fixed_->reduced() : qp_, ipm_options(), &ipm_);
    if (reduced && !qs_reduced_.fits(fixed_->reduced())) qs_reduced_.resize(fixed_->reduced());
    if (!qs_warm_ || !qs_.fits(qp_)) {
      qs_.resize(qp_);
      qs_warm_ = false;
    }
  }

  // One QP, from the last one's multipliers if so set (the IPM restarts cold if that fails).
  void solve_ipm(galileo::qp::OcpIpm::Summary* qr) {
    using QpStatus = galileo::qp::OcpIpm::Status;
    const bool warm = s_.qp_warm_start != SqpSettings::WarmStart::kNone && qs_warm_;
    ipm_->options().warm_start = warm;
    if (s_.eliminate_fixed && fixed_->num_fixed() > 0) {
      fixed_eliminated_ = fixed_->num_fixed();
      solve_reduced(qr);
      // Pinned variables can leave the reduced QP without an interior where the whole
      // one's regularized equality rows still give it one.
      if (qr->status != QpStatus::kSolved && qr->status != QpStatus::kMaxIterations) {
        ++whole_qp_fallbacks_;
        qp_iterations_ += qr->iterations;
        fit(qp_, ipm_->options(), &whole_ipm_);
        whole_ipm_->options().warm_start = false;
        whole_ipm_->solve(qp_, &qs_, qr);
      }
    } else {
      ipm_->solve(qp_, &qs_, qr);
    }
    qp_iterations_ += qr->iterations;
    cold_restarts_ += qr->cold_restart ? 1 : 0;
    qs_warm_ = qr->status == QpStatus::kSolved || qr->status == QpStatus::kMaxIterations;
  }

  // qp_ without its fixed variables, from qs_'s multipliers if warm, expanded into qs_.
  void solve_reduced(galileo::qp::OcpIpm::Summary* qr) {
    fixed_->reduce(qp_);
    const double violation = fixed_->constant_violation();
    if (violation > ipm_->options().tol_feasibility) {
      // The rows of a stage whose variables are all fixed are numbers outside their bounds.
      qr->status = galileo::qp::OcpIpm::Status::kInfeasible;
      qr->iterations = 0;
      char m[160];
      std::snprintf(m, sizeof m, "fixed variables put rows %g outside their bounds", violation);
      qr->message.assign(m);
      return;
    }
    fixed_->restrict(qs_, &qs_reduced_);
    ipm_->solve(fixed_->reduced(), &qs_reduced_, qr);
    fixed_->expand(qp_, qs_reduced_, &qs_);
  }

  // Solves the QP into dx_, lam_new_ and blam_new_; kSuccess, or the status of its failure.
  SolverStatus solve_qp(galileo::qp::StageCondenser& cond, std::string* message) {
    if (dump_ && !dump_->add(qp_, s_, message)) return SolverStatus::kFailure;
    ensure_ipm();
    galileo::qp::OcpIpm::Summary& qr = qr_;
    solve_ipm(&qr);
    // An exact Hessian whose QP needed regularization or failed is not convex on the
    // constraints' null space: solve again on the convexified stage blocks.
    using QpStatus = galileo::qp::OcpIpm::Status;
    const bool qp_verdict = qr.status == QpStatus::kUnbounded || qr.status == QpStatus::kInfeasible;
    if (o_.hessian == galileo::HessianStrategy::kExact && !qp_verdict &&
        (qr.regularized || qr.status != QpStatus::kSolved)) {
      convexify_(&qp_);
      ++convexified_;
      solve_ipm(&qr);
    }
    // A QP stopped at its limit with feasible rows and a small stationarity residual still
    // gives a usable step: SQP tolerates inexact subproblems.
    const bool usable =
        (qr.status == QpStatus::kMaxIterations || qr.status == QpStatus::kMinStep) &&
        qr.res_dynamics <= o_.constraint_tolerance && qr.res_rows <= o_.constraint_tolerance &&
        qr.res_stationarity <= kInexactQpStationarity;
    if (usable) ++inexact_qps_;
    if (qr.status != QpStatus::kSolved && !usable) {
      *message = "the QP of iteration " + std::to_string(iterations_) + " failed: " + qr.message;
      if (qr.status == QpStatus::kUnbounded) return SolverStatus::kUnbounded;
      if (qr.status == QpStatus::kInfeasible) return SolverStatus::kInfeasible;
      // Multipliers this large at a QP that cannot be solved: its linearized constraints
      // are (nearly) inconsistent, the symptom of an infeasible NLP near x.
      if (qr.max_multiplier > kInconsistentMultiplier) {
        *message += "; the constraints are nearly inconsistent here: the problem may be infeasible";
        return SolverStatus::kInfeasible;
      }
      return SolverStatus::kNumericalError;
    }
    cond.expand(qs_, dx_.data(), lam_new_.data(), blam_new_.data());
    return SolverStatus::kSuccess;
  }

  // Moves x_ along dx_ from the iterate of objective f, g_: the l1 merit function's Armijo
  // step, or the full step without a line search. Returns the step length.
  double step(double f, bool line_search) {
    // l1 merit: phi = f + penalty |violation|_1, penalty above the largest multiplier.
    double lam_max = 0.0;
    for (double l : lam_new_) lam_max = std::max(lam_max, std::fabs(l));
    penalty_ = std::max(penalty_, 1.1 * lam_max + 1e-8);
    const double viol1 = violation(g_.data(), true);
    const double phi = f + penalty_ * viol1;
    double slope = -penalty_ * viol1;
    for (int i = 0; i < n_; ++i) slope += grad_[i] * dx_[i];
    double alpha = 1.0;
    for (;;) {
      for (int i = 0; i < n_; ++i)
        x_try_[i] = std::min(std::max(x_[i] + alpha * dx_[i], xl_[i]), xu_[i]);
      if (!line_search) break;  // the full step, even where the merit function rises
      double f_try = 0.0;
      const bool ok =
          nlp_.objective(x_try_.data(), &f_try) && nlp_.constraints(x_try_.data(), g_try_.data());
      if (ok && f_try + penalty_ * violation(g_try_.data(), true) <=
                    phi + s_.armijo * alpha * std::min(slope, 0.0))
        break;
      if (alpha * 0.5 < s_.min_step) break;  // take the short step: progress over stalling
      alpha *= 0.5;
    }
    x_.swap(x_try_);
    evaluated_ = false;
    for (int j = 0; j < m_; ++j) lambda_[j] += alpha * (lam_new_[j] - lambda_[j]);
    for (int i = 0; i < n_; ++i) bound_lambda_[i] += alpha * (blam_new_[i] - bound_lambda_[i]);
    return alpha;
  }

  // Largest (or, with l1, summed) violation of the rows.
  double violation(const double* g, bool l1) const {
    double v = 0.0;
    for (int j = 0; j < m_; ++j) {
      const double e = std::max({gl_[j] - g[j], g[j] - gu_[j], 0.0});
      v = l1 ? v + e : std::max(v, e);
    }
    return v;
  }

  double stationarity() {
    std::vector<double>& r = residual_;
    r = grad_;
    for (std::size_t t = 0; t < jac_.size(); ++t) r[jc_[t]] += jac_[t] * lambda_[jr_[t]];
    double s = 0.0;
    for (int i = 0; i < n_; ++i) s = std::max(s, std::fabs(r[i] + bound_lambda_[i]));
    return s;
  }

  // Ipopt's s_d: multipliers of mean size above 100 scale the stationarity test.
  double dual_scale() const {
    double sum = 0.0;
    for (double l : lambda_) sum += std::fabs(l);
    for (double l : bound_lambda_) sum += std::fabs(l);
    return std::max(1.0, sum / std::max(1, n_ + m_) / 100.0);
  }

  galileo::TimedNlp& nlp_;
  const SolverOptions& o_;
  SqpSettings s_;
  int n_, m_;
  std::vector<double> xl_, xu_, gl_, gu_, x_, lambda_, bound_lambda_, residual_;
  std::vector<int> jr_, jc_;
  std::vector<double> grad_, g_, jac_, hess_, dx_, lam_new_, blam_new_, x_try_, g_try_;
  std::vector<double> gl_new_, gu_new_;  // the feedback's constraint bounds, to compare
  galileo::qp::OcpQp qp_;
  galileo::qp::OcpQpSolution qs_;
  std::unique_ptr<galileo::qp::OcpIpm> ipm_;
  std::unique_ptr<galileo::qp::FixedVariables> fixed_;  // with eliminate_fixed
  galileo::qp::OcpQpSolution qs_reduced_;
  std::unique_ptr<galileo::qp::OcpIpm> whole_ipm_;  // for a reduced QP that failed
  QpDump* dump_ = nullptr;
  // One summary for every QP, its message's room reserved: the solves allocate nothing.
  galileo::qp::OcpIpm::Summary qr_;
  Convexifier convexify_;
  Clock::time_point start_;
  double penalty_ = 1.0, prepared_f_ = 0.0, f_ = 0.0;
  bool evaluated_ = false;  // f_ and g_ are at x_
  bool qs_warm_ = false;    // qs_ holds the multipliers of a QP of this NLP's shape
  int iterations_ = 0, qp_iterations_ = 0, inexact_qps_ = 0, convexified_ = 0, cold_restarts_ = 0;
  int whole_qp_fallbacks_ = 0, fixed_eliminated_ = 0;
};

class OcpSqpBackend final : public galileo::NlpBackendBase {
 public:
  OcpSqpBackend() : NlpBackendBase("ocp_sqp") {}

  bool prepare(Nlp& nlp, const SolverOptions& options, std::string* why_not) override {
    prepared_.reset();
    auto p = std::make_unique<Prepared>();
    p->nlp = &nlp;
    p->options = with_parameters(options);
    p->start = Clock::now();
    if (!options.is_valid(&p->run.message) || !begin(nlp, p->options, &p->set, &p->run.message)) {
      if (why_not != nullptr) *why_not = p->run.message;
      return false;
    }
    p->timed = std::make_unique<galileo::TimedNlp>(nlp);
    p->sqp = std::make_unique<Sqp>(*p->timed, p->options, p->set.settings);
    p->sqp->dump_into(&dump_);
    if (p->set.reused) {
      p->sqp->swap_workspace(&workspace_, p->set.warm_across());
      p->sqp->carry_qp_solution(p->set.carry_from);
    }
    p->status = p->sqp->prepare(*p->set.cond, &p->run.message);
    p->prepare_s = seconds_since(p->start);
    prepared_ = std::move(p);  // a failed preparation is reported by its feedback
    return true;
  }

  // The preparation's options hold for its feedback (a copy: the caller's may be gone).
  SolverSummary feedback(Nlp& nlp, const SolverOptions&, NlpSolution* solution) override {
    const Clock::time_point start = Clock::now();
    std::unique_ptr<Prepared> p = std::move(prepared_);
    if (!p || p->nlp != &nlp)
      return refused(nlp, "ocp_sqp: feedback on an NLP that was not prepared (prepare it first)");
    galileo::BackendRun& run = p->run;
    if (p->status == SolverStatus::kSuccess)
      p->status = p->sqp->feedback(*p->set.cond, &run.message);
    p->sqp->swap_workspace(&workspace_, false);
    last_labels_.swap(p->set.labels);
    run.status = p->status;
    finish(*p->sqp, p->set, p->prepare_s, &run);
    return summarize(nlp, *p->timed, start, p->prepare_s, run, solution);
  }

 protected:
  bool check_options(const SolverOptions& options, std::string* error) const override {
    SqpSettings s;
    return read_settings(options, &s, error);
  }

  void do_solve(galileo::TimedNlp& nlp, const SolverOptions& options, Clock::time_point,
                galileo::BackendRun* run) override {
    prepared_.reset();  // a solve may replace the condenser a preparation refers to
    Setup set;
    run->status = SolverStatus::kInvalidProblem;
    if (!begin(nlp, options, &set, &run->message)) return;
    Sqp sqp(nlp, options, set.settings);
    sqp.dump_into(&dump_);
    if (set.reused) {
      sqp.swap_workspace(&workspace_, set.warm_across());
      sqp.carry_qp_solution(set.carry_from);
    }
    run->status = sqp.run(*set.cond, &run->message);
    sqp.swap_workspace(&workspace_, false);
    last_labels_.swap(set.labels);
    finish(sqp, set, 0.0, run);
  }

 private:
  struct Setup {
    SqpSettings settings;
    galileo::qp::StageCondenser* cond = nullptr;
    bool reused = false;  // cond is the last NLP's: so are the QP's sizes
    bool warm_across() const { return settings.qp_warm_start == SqpSettings::WarmStart::kAcross; }
    std::string no_stages;            // why the NLP is one dense stage, if it is
    std::vector<std::string> labels;  // the stages' (StageStructure::Stage::label)
    // Per stage, the last NLP's stage of the same label (-1: none), whose QP solution the
    // warm start takes: at an MPC's phase switch the same phase is some stages earlier.
    std::vector<int> carry_from;
  };
  struct Prepared {
    const Nlp* nlp = nullptr;
    SolverOptions options;
    Setup set;
    galileo::BackendRun run;
    SolverStatus status = SolverStatus::kFailure;  // the preparation's (kSuccess: ready)
    std::unique_ptr<galileo::TimedNlp> timed;
    std::unique_ptr<Sqp> sqp;
    Clock::time_point start;
    double prepare_s = 0.0;
  };

  // The settings, the stages and their condenser; false with the reason if refused.
  bool begin(Nlp& nlp, const SolverOptions& options, Setup* set, std::string* error) {
    if (!read_settings(options, &set->settings, error)) return false;
    // Without a stage structure the whole NLP is one stage: a dense QP, still correct.
    galileo::StageStructure structure;
    if (!nlp.stage_structure(&structure, &set->no_stages)) {
      // Its matrices are dense: the Hessian, its factor and the condensed copies (n x n), the
      // constraints' Jacobian and its products (m x n). 32,000 variables took 24 GB.
      const double n = nlp.num_variables(), m = nlp.num_constraints();
      const double bytes = 8 * (4 * n * n + 3 * m * n), limit = galileo::memory_limit_bytes();
      if (bytes > limit) {
        *error = "ocp_sqp: this NLP is one dense stage (" + set->no_stages + ") of " +
                 std::to_string(nlp.num_variables()) + " variables and " +
                 std::to_string(nlp.num_constraints()) + " constraints, an estimated " +
                 galileo::format_bytes(bytes) + " of dense QP matrices, more than the " +
                 galileo::format_bytes(limit) +
                 " this process may use; use ipopt, or a problem with stages";
        return false;
      }
      structure.stages.assign(1, {});
      structure.stages[0].controls.resize(nlp.num_variables());
      std::iota(structure.stages[0].controls.begin(), structure.stages[0].controls.end(), 0);
    }
    for (galileo::StageStructure::Stage& st : structure.stages)
      set->labels.push_back(std::move(st.label));
    set->carry_from.assign(set->labels.size(), -1);
    for (std::size_t k = 0; k < set->labels.size(); ++k) {
      if (set->labels[k].empty() || (k < last_labels_.size() && last_labels_[k] == set->labels[k]))
        continue;
      const auto it = std::find(last_labels_.begin(), last_labels_.end(), set->labels[k]);
      if (it != last_labels_.end())
        set->carry_from[k] = static_cast<int>(it - last_labels_.begin());
    }
    try {
      set->cond = condenser_for(nlp, structure, &set->reused);
    } catch (const galileo::Error& e) {
      *error = std::string("ocp_sqp cannot use this NLP's stages: ") + e.what();
      return false;
    }
    return true;
  }

  // The run's counts, message, final point and multipliers; prepare_s, a preparation's
  // time, is named in the message (the summary's wall time is the feedback's own).
  static void finish(const Sqp& sqp, const Setup& set, double prepare_s, galileo::BackendRun* run) {
    run->iterations = sqp.iterations();
    run->inner_iterations = sqp.qp_iterations();
    std::string& m = run->message;
    m += " (" + std::to_string(sqp.iterations()) + " SQP iterations, " +
         std::to_string(sqp.qp_iterations()) + " interior-point iterations, ";
    if (sqp.inexact_qps() > 0) m += std::to_string(sqp.inexact_qps()) + " QPs inexact, ";
    if (sqp.convexified() > 0) m += std::to_string(sqp.convexified()) + " convexified, ";
    if (sqp.cold_restarts() > 0)
      m += std::to_string(sqp.cold_restarts()) + " warm starts restarted cold, ";
    if (sqp.whole_qp_fallbacks() > 0)
      m += std::to_string(sqp.whole_qp_fallbacks()) + " reduced QPs solved again whole, ";
    m += std::to_string(set.cond->num_stages()) + " stages";
    if (sqp.fixed_eliminated() > 0)
      m += ", " + std::to_string(sqp.fixed_eliminated()) + " fixed QP variables eliminated";
    if (prepare_s > 0) m += "; prepared in " + fmt(1e3 * prepare_s) + " ms";
    if (!set.no_stages.empty()) m += "; one dense stage: " + set.no_stages;
    m += ")";
    if (sqp.evaluated()) {  // the last iterate's own evaluation: not twice
      run->objective = sqp.objective();
      run->max_constraint_violation = sqp.max_violation();
    }
    galileo::NlpSolution& sol = run->solution;
    sol.x = sqp.x();
    sol.constraint_multipliers = sqp.lambda();
    sol.lower_bound_multipliers.assign(sol.x.size(), 0.0);
    sol.upper_bound_multipliers.assign(sol.x.size(), 0.0);
    for (std::size_t i = 0; i < sqp.bound_lambda().size(); ++i) {
      const double l = sqp.bound_lambda()[i];
      (l > 0 ? sol.upper_bound_multipliers : sol.lower_bound_multipliers)[i] = std::fabs(l);
    }
  }

  // The condenser of the last NLP, reused (*reused) when the next has the same stages and
  // sparsity and bounds of the same kinds (an MPC's cycles): its analysis costs a tenth of a
  // real-time iteration. The sparsity is compared only if the NLPs' structure ids do not
  // tell. A backend object is therefore not for concurrent solves.
  galileo::qp::StageCondenser* condenser_for(const Nlp& nlp,
                                             const galileo::StageStructure& structure,
                                             bool* reused) {
    const std::uint64_t id = nlp.structure_id();
    std::vector<int> jr, jc, hr, hc;
    const auto fetch = [&] {
      jr.resize(nlp.jacobian_nonzeros());
      jc.resize(jr.size());
      hr.resize(nlp.hessian_nonzeros());
      hc.resize(hr.size());
      nlp.jacobian_structure(jr.data(), jc.data());
      nlp.hessian_structure(hr.data(), hc.data());
    };
    bool same = cached_ && same_stages(structure, cached_structure_);
    if (same && (id == 0 || id != cached_id_)) {
      fetch();
      same = jr == cached_jr_ && jc == cached_jc_ && hr == cached_hr_ && hc == cached_hc_;
    }
    *reused = same && cached_->rebind(nlp);
    if (!*reused) {
      cached_.reset();  // a failed analysis leaves nothing behind
      cached_ = std::make_unique<galileo::qp::StageCondenser>(nlp, structure);
      cached_structure_ = structure;
      if (jr.empty()) fetch();
      cached_jr_.swap(jr);
      cached_jc_.swap(jc);
      cached_hr_.swap(hr);
      cached_hc_.swap(hc);
    }
    cached_id_ = id;
    return cached_.get();
  }
  static bool same_stages(const galileo::StageStructure& a, const galileo::StageStructure& b) {
    if (a.stages.size() != b.stages.size()) return false;
    for (std::size_t k = 0; k < a.stages.size(); ++k) {
      const auto &x = a.stages[k], &y = b.stages[k];
      if (x.state != y.state || x.controls != y.controls || x.interior != y.interior ||
          x.transition != y.transition)
        return false;
    }
    return true;
  }
  std::unique_ptr<galileo::qp::StageCondenser> cached_;
  galileo::StageStructure cached_structure_;
  std::vector<std::string> last_labels_;  // the stage labels of the workspace's last QP
  std::vector<int> cached_jr_, cached_jc_, cached_hr_, cached_hc_;
  std::uint64_t cached_id_ = 0;  // the cached NLP's structure_id (0: unknown)
  std::unique_ptr<Prepared> prepared_;
  Sqp::Workspace workspace_;  // the last solve's, for the next on cached_
  QpDump dump_;               // qp_dump, across solves
};

}  // namespace
}  // namespace galileo

GALILEO_PLUGIN(registrar) {
  registrar.add_backend(
      "ocp_sqp", "0.1",
      "SQP on the stage structure: condensed LGR segments, Riccati interior-point QP",
      [](const galileo::Config& p) { return galileo::make_backend<galileo::OcpSqpBackend>(p); });
}
