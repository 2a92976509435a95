#pragma once

// What every NLP backend does around its solver, written once (as Drake's SolverBase):
// NlpBackendBase implements NlpBackend::validate and NlpBackend::solve, and a backend
// implements check_options (its backend_options) and do_solve (its solver).

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "galileo/core/backend.hpp"
#include "galileo/core/config.hpp"
#include "galileo/core/nlp.hpp"

namespace galileo {

/// What a backend's solver reports to NlpBackendBase, which makes the SolverSummary.
struct BackendRun {
  SolverStatus status = SolverStatus::kFailure;
  std::string message;
  int iterations = 0;
  int inner_iterations = 0;
  /// The final point and multipliers; x empty: the solver stopped before it had a point.
  NlpSolution solution;
  /// f and the violation at solution.x when the solver evaluated them there; NaN: the base
  /// evaluates them (outside the timed evaluations).
  double objective = kNaN;
  double max_constraint_violation = kNaN;
};

class GALILEO_API NlpBackendBase : public NlpBackend {
 public:
  using Clock = std::chrono::steady_clock;

  std::string name() const final { return name_; }

  /// Seconds since start: backends' time limits and IterationInfo::elapsed_s.
  static double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
  }

  /// The generic options (SolverOptions::is_valid), then the backend's (check_options) on
  /// its backend_options over the backend's parameters.
  bool validate(const SolverOptions& options, std::string* error) const final;

  /// Validates, counts, times our evaluations, turns exceptions into statuses (Error:
  /// kInvalidProblem; anything else: kFailure), evaluates f and the violation at the final
  /// point where the solver did not, and names an evaluation failure's place.
  SolverSummary solve(Nlp& nlp, const SolverOptions& options, NlpSolution* solution) final;

  /// The parameters of the backend's plugin reference (`backend: {type: ipopt, tol: 1e-6}`)
  /// become its default backend_options; a solve's backend_options override them key by
  /// key. Throws Error at the first one check_options refuses. "type" is the reference's.
  void set_parameters(const Config& params);

 protected:
  explicit NlpBackendBase(std::string name) : name_(std::move(name)) {}

  /// Checks options.backend_options (the generic options are already checked); false with
  /// the reason, located where the option was written, in *error.
  virtual bool check_options(const SolverOptions& options, std::string* error) const = 0;

  /// Runs the solver from nlp.initial_point() with the checked options; the clock started
  /// at `start` (time limits, IterationInfo::elapsed_s).
  virtual void do_solve(TimedNlp& nlp, const SolverOptions& options, Clock::time_point start,
                        BackendRun* run) = 0;

  /// The options a solve runs with: the backend's parameters under options.backend_options.
  SolverOptions with_parameters(const SolverOptions& options) const;

  /// A summary for nlp from a finished run: the counts, the times (wall from start, plus
  /// prepare_s of a preparation), f and the violation at the final point; moves the run's
  /// solution into *solution when it is not null.
  SolverSummary summarize(Nlp& nlp, const TimedNlp& timed, Clock::time_point start,
                          double prepare_s, BackendRun& run, NlpSolution* solution) const;

  /// A summary of a solve refused before it ran (status kInvalidProblem).
  SolverSummary refused(const Nlp& nlp, const std::string& why) const;

 private:
  std::string name_;
  Config parameters_ = Config::map();
};

/// Reads options.backend_options (a map; null: none) key by key with read(key, value), then
/// calls after() (checks across keys) if given. Both throw Error (Config::fail) for a bad
/// option; false with that located message in *error.
GALILEO_API bool read_backend_options(
    const SolverOptions& options,
    const std::function<void(const std::string& key, const Config& value)>& read,
    std::string* error, const std::function<void()>& after = {});

/// A backend factory's body: `[](const Config& p) { return make_backend<IpoptBackend>(p); }`.
/// The backend reads and checks its own parameters here, so a bad one is an error located
/// in the problem file before anything is solved.
template <class Backend>
std::shared_ptr<NlpBackend> make_backend(const Config& params) {
  auto backend = std::make_shared<Backend>();
  backend->set_parameters(params);
  return backend;
}

}  // namespace galileo
