#include "galileo/core/backend_base.hpp"

#include <algorithm>
#include <cmath>
#include <new>

#include "galileo/core/error.hpp"

namespace galileo {

bool read_backend_options(
    const SolverOptions& options,
    const std::function<void(const std::string& key, const Config& value)>& read,
    std::string* error, const std::function<void()>& after) {
  const Config& bo = options.backend_options;
  if (bo.is_null()) return true;
  if (!bo.is_map()) {
    *error = "backend_options must be a map";
    return false;
  }
  try {
    for (const std::string& key : bo.keys()) read(key, *bo.find(key));
    if (after) after();
  } catch (const Error& e) {
    *error = e.what();
    return false;
  }
  return true;
}

void NlpBackendBase::set_parameters(const Config& params) {
  if (!params.is_map() && !params.is_null())
    params.fail("backend parameters must be a map of option: value");
  parameters_ = params.is_map() ? params : Config::map();
  std::string why;
  if (!check_options(with_parameters(SolverOptions()), &why))
    throw Error("backend '" + name_ + "': " + why);
  parameters_.mark_used();  // checked: the host's unknown-key check has nothing to add
}

// Copies (clone) under one map: a map entry set elsewhere would be moved out of its tree.
SolverOptions NlpBackendBase::with_parameters(const SolverOptions& options) const {
  const std::vector<std::string> keys = parameters_.keys();
  if (keys.empty() || (keys.size() == 1 && keys[0] == "type")) return options;
  SolverOptions o = options;
  Config merged = Config::map(parameters_.location());
  for (const std::string& key : keys)
    if (key != "type") merged.set(key, parameters_.find(key)->clone());
  const Config& own = options.backend_options;
  if (own.is_map())
    for (const std::string& key : own.keys()) merged.set(key, own.find(key)->clone());
  o.backend_options = merged;
  return o;
}

bool NlpBackendBase::validate(const SolverOptions& options, std::string* error) const {
  std::string why;
  const bool ok = options.is_valid(&why) && check_options(with_parameters(options), &why);
  if (!ok && error != nullptr) *error = why;
  return ok;
}

SolverSummary NlpBackendBase::refused(const Nlp& nlp, const std::string& why) const {
  SolverSummary s;
  s.backend = name_;
  s.status = SolverStatus::kInvalidProblem;
  s.message = why;
  s.n_variables = nlp.num_variables();
  s.n_constraints = nlp.num_constraints();
  return s;
}

SolverSummary NlpBackendBase::solve(Nlp& nlp, const SolverOptions& options, NlpSolution* solution) {
  const Clock::time_point start = Clock::now();
  const SolverOptions o = with_parameters(options);
  std::string why;
  if (!options.is_valid(&why) || !check_options(o, &why)) return refused(nlp, why);
  TimedNlp timed(nlp);
  BackendRun run;
  try {
    do_solve(timed, o, start, &run);
  } catch (const Error& e) {
    run.status = SolverStatus::kInvalidProblem;
    run.message = e.what();
  } catch (const std::bad_alloc&) {
    run.status = SolverStatus::kFailure;
    run.message = name_ + ": out of memory";
  } catch (const std::exception& e) {
    run.status = SolverStatus::kFailure;
    run.message = name_ + " failed: " + e.what();
  } catch (...) {
    run.status = SolverStatus::kFailure;
    run.message = name_ + " failed: an exception that is not a std::exception";
  }
  return summarize(nlp, timed, start, 0.0, run, solution);
}

SolverSummary NlpBackendBase::summarize(Nlp& nlp, const TimedNlp& timed, Clock::time_point start,
                                        double prepare_s, BackendRun& run,
                                        NlpSolution* solution) const {
  SolverSummary s;
  s.backend = name_;
  s.n_variables = nlp.num_variables();
  s.n_constraints = nlp.num_constraints();
  s.status = run.status;
  s.message = std::move(run.message);
  s.iterations = run.iterations;
  s.inner_iterations = run.inner_iterations;
  s.wall_time_s = seconds_since(start);
  s.prepare_time_s = prepare_s;
  s.evaluation_time_s = timed.evaluation_seconds();
  s.solver_time_s = std::max(0.0, s.wall_time_s + prepare_s - s.evaluation_time_s);
  const std::vector<double>& x = run.solution.x;
  if (!x.empty() && static_cast<int>(x.size()) == s.n_variables) {
    s.objective = run.objective;
    s.max_constraint_violation = run.max_constraint_violation;
    // A model that throws at the final point leaves them NaN: the status already says why.
    try {
      if (std::isnan(s.objective) && !nlp.objective(x.data(), &s.objective)) s.objective = kNaN;
      if (std::isnan(s.max_constraint_violation))
        s.max_constraint_violation = max_constraint_violation(nlp, x.data());
    } catch (...) {
      if (std::isnan(run.objective)) s.objective = kNaN;
    }
  }
  if (s.status == SolverStatus::kEvaluationError) {
    const std::string where = nlp.failure_message();
    if (!where.empty() && s.message.find(where) == std::string::npos) s.message += ": " + where;
  }
  if (solution != nullptr) *solution = std::move(run.solution);
  return s;
}

}  // namespace galileo
