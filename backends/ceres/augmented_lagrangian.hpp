#pragma once

// The outer loop of the ceres backend: an augmented Lagrangian whose bound-constrained
// subproblems are sparse nonlinear least-squares problems (al_model.hpp), solved by
// Ceres's Levenberg-Marquardt trust-region minimizer.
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
// the last iterate and Ceres's last trust-region radius. f_rest = f - 1/2 |r|^2 is the part
// of f that is not a sum of squares; its residual fails at or below the shift (al_model.hpp).
// Each outer iteration puts the shift max(1, |f_rest|) below f_rest; an inner solve that
// gets within a tenth of the gap above the shift is stopped (it is not converged) and the
// next shift goes a hundred times further down. Statuses:
//  - kSuccess: max|h| <= constraint_tolerance (max|h| also covers complementarity: an
//    inactive inequality with lambda != 0 has s != g) and the inner solve converged: Ceres
//    reported CONVERGENCE, it did not end at the shift, no held bound is wrong.
//  - kInfeasible: the penalty is at its cap and max|h| has not fallen below 0.9 times its
//    previous value for two outer iterations. kAcceptable instead when that stalled
//    violation is at most acceptable_violation: constraint tolerances near roundoff are
//    below what differences of the least-squares cost resolve in double precision.
//  - kUnbounded: eight inner solves in a row ending at the shift (a descent by over 1e14
//    times the objective's scale), f_rest < -1e20 or a gap beyond 1e20: iterates that large
//    are beyond what the least-squares model resolves in double precision long before
//    f_rest reaches -1e20.
//  - kMaxIterations (max_iterations inner iterations in all, or max_outer_iterations),
//    kTimeLimit, kInterrupted (on_iteration returned false, or options.interrupt), kFailure
//    (on_iteration threw), kEvaluationError (the NLP failed, or threw, at the initial point
//    or where Ceres needs derivatives: an accepted iterate), kNumericalError (Ceres failed),
//    kInvalidProblem (options, bounds or structures refused).
// Multipliers: lambda, in the f + lambda^T g convention (h and g differ by a constant or by
// s); they agree with Ipopt's.
//
// Active bounds: Ceres's projected steps handle an active bound poorly (the step of the
// free variables is computed as if the bounded one could still move), so a variable at a
// bound whose gradient points out of the box is held constant: the Ceres solve is stopped
// when one reaches such a bound and restarted with it held (at most 50 times per inner
// problem); a held variable whose gradient points inward by more than the gradient
// tolerance is released, and the inner problem only counts as converged when none does.
//
// Generic options: max_iterations caps the inner (Ceres) iterations of all solves; the
// time limit bounds each Ceres solve (max_solver_time_in_seconds) and is checked at every
// iteration; on_iteration is called once per Ceres iteration (iteration = running count,
// objective = f and primal_infeasibility = the constraint violation at Ceres's current
// iterate, dual_infeasibility = Ceres's projected gradient norm, no barrier parameter);
// verbosity 2 prints Ceres's log and one line per outer iteration.

#include <ceres/iteration_callback.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "al_model.hpp"
#include "galileo/core/backend_base.hpp"
#include "settings.hpp"

namespace galileo::ceres_backend {

using Clock = NlpBackendBase::Clock;

// What the outer loop and the Ceres callback share.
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

// One on_iteration call per Ceres iteration, interrupts and the time limit; stops a Ceres
// solve where the outer loop wants it stopped (the shift, an active bound).
class Progress final : public ceres::IterationCallback {
 public:
  Progress(RunState& state, const AlModel& model, const std::vector<char>& pinned)
      : state_(state), model_(model), pinned_(pinned) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override;

 private:
  ceres::CallbackReturnType stop(SolverStatus why);
  bool reached_bound() const;
  RunState& state_;
  const AlModel& model_;
  const std::vector<char>& pinned_;
};

class AugmentedLagrangian {
 public:
  AugmentedLagrangian(TimedNlp& nlp, const SolverOptions& options, const Settings& s,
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

}  // namespace galileo::ceres_backend
