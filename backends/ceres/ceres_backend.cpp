// Ceres Solver as a Galileo NLP backend: an augmented Lagrangian whose bound-constrained
// subproblems are sparse nonlinear least-squares problems, solved by Ceres's
// Levenberg-Marquardt trust-region minimizer. Ceres's headers stay in this plugin:
// augmented_lagrangian.hpp is the outer loop (the method, its statuses, the generic
// options), al_model.hpp the inner problem, settings.hpp the backend_options.
#include <ceres/version.h>

#include <galileo/plugin/plugin.hpp>
#include <string>
#include <vector>

#include "augmented_lagrangian.hpp"
#include "galileo/core/backend_base.hpp"
#include "galileo/core/constants.hpp"
#include "galileo/core/error.hpp"
#include "settings.hpp"

namespace {

using galileo::Config;
using galileo::Nlp;
using galileo::SolverOptions;
using galileo::SolverStatus;
using galileo::ceres_backend::AugmentedLagrangian;
using galileo::ceres_backend::Clock;
using galileo::ceres_backend::parse_settings;
using galileo::ceres_backend::Settings;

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
