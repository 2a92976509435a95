#pragma once

// Test helpers shared by every test: derivative checks against central finite differences
// (any dynamics plugin or NLP joins with one call), and problem fixtures from YAML text.

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "galileo/core/backend.hpp"
#include "galileo/core/dynamics.hpp"
#include "galileo/core/manifold.hpp"
#include "galileo/core/nlp.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/solve.hpp"
#include "galileo/core/transcription.hpp"

namespace galileo::testing {

/// Compares the AD Jacobian of f(x (+) dx, u) (w.r.t. dx and u, at dx = 0) and the Hessian
/// of w' f with central differences of the double evaluation, and the taped ones
/// (ExpectTapedDerivatives) with the dual numbers'. Adds gtest failures.
void ExpectDynamicsDerivatives(const Dynamics& dyn, const Manifold& manifold,
                               const std::vector<double>& x, const std::vector<double>& u,
                               double tolerance);

/// The taped derivatives of f (recorded at z: values, Jacobian, Hessian of w' f by the
/// sweeps, over the seeds of the recording's own pattern) against dual numbers: values to
/// 1e-12 and derivatives to 1e-10 relative; every nonzero of the dual numbers' Jacobian and
/// Hessian inside the pattern; the Hessian exactly symmetric.
void ExpectTapedDerivatives(const std::function<void(const Taped*, Taped*)>& f_taped,
                            const std::function<void(const Jet1*, Jet1*)>& f_jet1,
                            const std::function<void(const Jet2*, Jet2*)>& f_jet2,
                            const std::function<void(const double*, double*)>& f_double, int nz,
                            int nout, const std::vector<double>& z, const std::vector<double>& w);
/// The same for a callable f(const T* z, T* out) written once for every scalar type.
template <class F>
void ExpectTapedDerivatives(const F& f, int nz, int nout, const std::vector<double>& z,
                            const std::vector<double>& w) {
  ExpectTapedDerivatives([&](const Taped* a, Taped* b) { f(a, b); },
                         [&](const Jet1* a, Jet1* b) { f(a, b); },
                         [&](const Jet2* a, Jet2* b) { f(a, b); },
                         [&](const double* a, double* b) { f(a, b); }, nz, nout, z, w);
}

/// Checks a manifold's invariants on random samples x = e (+) r, |r| <= radius, with random
/// tangent steps and with each of `special` steps (always including zero): plus/minus round
/// trips, Exp(Log(x)) = x, for a group compose with the inverse and the Jacobians of compose
/// and inverse, Jacobians of plus, minus, exp, log and the right Jacobian against central
/// differences, J_r J_r^-1 = I, J_r(0) = I, the tangent rate at the sample x as reference and
/// the ambient velocity against their definitions, and the ambient equalities.
void ExpectManifoldInvariants(const Manifold& manifold, int samples, double radius,
                              double tolerance,
                              const std::vector<std::vector<double>>& special = {});

/// Compares gradient, constraint Jacobian and Lagrangian Hessian of an NLP at x with
/// central differences of its values and first derivatives.
void ExpectNlpDerivatives(Nlp& nlp, const std::vector<double>& x, double tolerance);

/// ExpectNlpDerivatives on the transcription of `problem` with each derivative strategy (taped,
/// dense_forward), at its initial point moved by 0.1 sin(3 i + 1) in variable i; `also` then
/// runs on each transcription at that point.
void ExpectTranscriptionDerivatives(
    const Problem& problem, double tolerance,
    const std::function<void(LgrTranscription&, const std::vector<double>&)>& also = {});

/// A problem file given as text, resolved with the build tree's plugins.
ProblemFile LoadProblem(const std::string& yaml, PluginHost& host);

/// Solves a problem file text with its backend; fails the test on bad input.
SolveResult SolveYaml(const std::string& yaml, PluginHost& host);

/// A phase 'ramp' (x' = u from 0 to 1, segments 4, degree 3) on the test plugin nan_above
/// with threshold 0.5, whose derivative turns NaN on the way: a model's non-finite output.
extern const char* const kNanRampPhases;

/// text with its first `from` replaced by `to` (a problem file's variant); fails the test
/// if `from` is not there.
std::string Replaced(std::string text, const std::string& from, const std::string& to);

/// The index in p.fixed_states of the first phase's start state; fails the test if none.
std::size_t StartStateIndex(const Problem& p);

/// Whether s contains part (test output, messages).
inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// Path of a file in the source tree (e.g. "examples/brachistochrone.yaml").
std::string SourcePath(const std::string& relative);
/// Path of the built galileo executable.
std::string GalileoExecutable();

/// Ipopt as the reference of a QP solver's tests: `tolerance` for optimality and the
/// constraints, bounds not relaxed (bound_relax_factor 0).
SolverOptions StrictIpoptOptions(double tolerance);

}  // namespace galileo::testing
