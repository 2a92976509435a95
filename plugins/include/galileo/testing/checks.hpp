#pragma once

// Checks for plugin authors (galileo::testing): a manifold's axioms and Jacobians, a dynamics
// model's or a term's derivatives, each against central differences of its own double
// evaluation at random points, and what it does with non-finite input. `galileo
// check-plugin` prints them as a table; a GoogleTest suite of one's own asserts them with
// galileo/testing/gtest.hpp. docs/writing-plugins.md walks through both.

#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/dynamics.hpp"
#include "galileo/core/manifold.hpp"
#include "galileo/core/terms.hpp"

namespace galileo::testing {

/// One property over every sample it was checked at: it passes when its largest error (a
/// difference, relative to the larger of 1 and the reference value) is within the
/// tolerance, and `detail` says where that largest error was.
struct Check {
  std::string name;
  bool passed = true;
  int samples = 0;
  double worst = 0.0;
  std::string detail;
};

struct CheckReport {
  std::string subject;  ///< e.g. "manifold s2"
  std::vector<Check> checks;
  bool passed() const;
  /// The one named, or nullptr.
  const Check* find(const std::string& name) const;
};

struct CheckOptions {
  int samples = 10;            ///< random points
  double radius = 1.0;         ///< points and steps: tangent vectors of norm up to this
  double control_range = 1.0;  ///< controls, in [-range, range]
  double tolerance = 1e-6;     ///< against central differences (step 1e-6)
  unsigned seed = 17;
  /// Manifolds: extra tangent steps checked at every sample (near pi, tiny, at a branch).
  std::vector<std::vector<double>> special_steps;
};

/// At random points x = e (+) r and y, and steps dx (random and special, always zero):
/// plus/minus round trips and Exp(Log x) = x; for a group x x^-1 = e and x (+) dx =
/// x Exp(dx); the ambient equalities at x (+) dx; the Jacobians of plus, minus, exp, log
/// (and compose, inverse) and the right Jacobian against differences; J_r J_r^-1 = I and
/// J_r(0) = I; the tangent rate at the reference x against its definition
/// d/de [((x (+) dx) (+) e v) (-) x] (the check a reference-blind rate fails) and at the
/// identity against J_r^-1 v; the ambient velocity; no exception, also for NaN input.
CheckReport check_manifold(const Manifold& manifold, const CheckOptions& options = {});

/// f(z) = the tangent rate of f(x (+) dx, u) at z = [dx, u] = [0, u] (what the
/// transcription differentiates): its AD Jacobian and Hessian of w' f against differences,
/// the taped derivatives against the AD ones. Accumulates into `report`.
void check_dynamics_at(const Dynamics& dynamics, const Manifold& manifold,
                       const std::vector<double>& x, const std::vector<double>& u, double tolerance,
                       CheckReport* report);

/// check_dynamics_at at random states x = e (+) r and controls, finite values there, and
/// no exception for NaN input.
CheckReport check_dynamics(const Dynamics& dynamics, const Manifold& manifold,
                           const CheckOptions& options = {});

/// A running cost, a terminal cost or a path constraint of a phase with this manifold (nu
/// controls), checked like dynamics: f(z) at z = [dx, u] (terminal: [dx, duration]).
CheckReport check_running_cost(const RunningCost& cost, const Manifold& manifold, int nu,
                               const CheckOptions& options = {});
CheckReport check_terminal_cost(const TerminalCost& cost, const Manifold& manifold,
                                const CheckOptions& options = {});
CheckReport check_path_constraint(const PathConstraint& constraint, const Manifold& manifold,
                                  int nu, const CheckOptions& options = {});

/// A function written once for every scalar type, type-erased: out (nout) = f(z (nz)).
struct ScalarFunction {
  std::function<void(const double*, double*)> f_double;
  std::function<void(const Jet1*, Jet1*)> f_jet1;
  std::function<void(const Jet2*, Jet2*)> f_jet2;
  std::function<void(const Taped*, Taped*)> f_taped;
  int nz = 0, nout = 0;
  /// f on double, Jet1 or Jet2: what ad_jacobian and ad_hessian call.
  template <class T>
  void operator()(const T* z, T* out) const {
    if constexpr (std::is_same_v<T, double>)
      f_double(z, out);
    else if constexpr (std::is_same_v<T, Jet1>)
      f_jet1(z, out);
    else
      f_jet2(z, out);
  }
  template <class F>
  static ScalarFunction of(const F& f, int nz, int nout) {
    return {[f](const double* a, double* b) { f(a, b); },
            [f](const Jet1* a, Jet1* b) { f(a, b); },
            [f](const Jet2* a, Jet2* b) { f(a, b); },
            [f](const Taped* a, Taped* b) { f(a, b); },
            nz,
            nout};
  }
};

/// At z, with Hessian weights w (nout): the AD Jacobian and Hessian of w' f against central
/// differences ("Jacobian", "Hessian"), and the taped ones (recorded at z, swept over the
/// recording's own pattern) against the AD ones: values to 1e-12, derivatives to 1e-10
/// relative, every AD nonzero inside the pattern, the Hessian exactly symmetric ("taped
/// ..."). `where` names the point in the detail.
void check_derivatives(const ScalarFunction& f, const std::vector<double>& z,
                       const std::vector<double>& w, double tolerance, const std::string& where,
                       CheckReport* report);

/// Only the taped checks of check_derivatives.
void check_taped_derivatives(const ScalarFunction& f, const std::vector<double>& z,
                             const std::vector<double>& w, const std::string& where,
                             CheckReport* report);

/// The report as a table: one line per check, pass/FAIL, samples, worst error, detail.
std::string format_report(const CheckReport& report);

/// "(a, b, c)" with 4 significant digits: how the checks name a point in their details.
std::string describe(const std::vector<double>& v);

/// Records an error of `name` at `where` (NaN fails); used by the checks above.
void record(CheckReport* report, const std::string& name, double error, double tolerance,
            const std::string& where);

}  // namespace galileo::testing
