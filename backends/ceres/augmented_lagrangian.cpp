#include "augmented_lagrangian.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

namespace galileo::ceres_backend {
namespace {

constexpr double kUnboundedObjective = -1e20;
constexpr double kMaxMultiplier = 1e12;
// Inner solves in a row that ended close to the shift before kUnbounded (see the header).
constexpr int kMaxShiftHits = 8;
// An inner solve ending within this fraction of the gap above the shift was limited by it.
constexpr double kNearShift = 0.1;
// Ceres's own default cap on a solve; used when there is no time limit.
constexpr double kCeresMaxTime = 1e9;

std::string format(const char* fmt, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Progress

ceres::CallbackReturnType Progress::operator()(const ceres::IterationSummary& s) {
  if (s.iteration > 0) ++state_.inner;
  const SolverOptions& o = *state_.options;
  const double elapsed = NlpBackendBase::seconds_since(state_.start);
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

ceres::CallbackReturnType Progress::stop(SolverStatus why) {
  state_.stop_reason = why;
  state_.stopped = true;
  return ceres::SOLVER_ABORT;
}

bool Progress::reached_bound() const {
  for (std::size_t i = 0; i < pinned_.size(); ++i)
    if (!pinned_[i] && !model_.fixed(i) && model_.pushes_out(i)) return true;
  return false;
}

// ---------------------------------------------------------------------------------------
// The outer loop

void AugmentedLagrangian::build_problem() {
  problem_ = make_problem(model_, &num_residual_blocks_);
  std::fill(pinned_.begin(), pinned_.end(), 0);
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

// Holds a variable whose gradient points out of the box at its bound for the next solve,
// and releases it when the gradient points inward again (Active bounds, in the header).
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
    const double time_left = options_.time_limit_s - NlpBackendBase::seconds_since(state_.start);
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

}  // namespace galileo::ceres_backend
