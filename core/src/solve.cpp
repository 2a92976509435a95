#include "galileo/core/solve.hpp"

#include "galileo/core/error.hpp"
#include "galileo/core/gauss_newton.hpp"

namespace galileo {

SolveResult solve_problem(const Problem& problem, NlpBackend& backend,
                          const SolverOptions& options, int dense_samples, SolveWorkspace* workspace) {
  SolveWorkspace local;
  SolveWorkspace& ws = workspace != nullptr ? *workspace : local;
  auto owned = std::make_unique<LgrTranscription>(problem, ws.transcription.get());
  LgrTranscription& nlp = *owned;
  std::unique_ptr<GaussNewtonNlp> owned_gn;
  SolveResult r;
  r.counts = nlp.counts();
  if (options.hessian == HessianStrategy::kGaussNewton) {
    // Gauss-Newton drops every cost that is not a sum of squares: refuse such problems.
    owned_gn = std::make_unique<GaussNewtonNlp>(nlp, ws.gauss_newton.get());
    GaussNewtonNlp& gn = *owned_gn;
    std::vector<double> x0(nlp.num_variables());
    nlp.initial_point(x0.data());
    double mismatch = 0;
    if (gn.objective_mismatch(x0.data(), &mismatch) && mismatch > 1e-9)
      throw Error("hessian: gauss-newton needs every cost to be a sum of squares (the built-in "
                  "quadratic costs); this problem's objective differs from 1/2 |r|^2 by a "
                  "relative " + std::to_string(mismatch) + " at the initial guess");
    r.summary = backend.solve(gn, options, &r.solution);
  } else {
    r.summary = backend.solve(nlp, options, &r.solution);
  }
  std::vector<double>& x = r.solution.x;
  if (static_cast<int>(x.size()) != nlp.num_variables()) {
    x.resize(nlp.num_variables());
    nlp.initial_point(x.data());
  }
  r.durations = nlp.durations(x.data());
  r.trajectory = nlp.collocation_trajectory(x.data());
  r.dense = nlp.dense_trajectory(x.data(), dense_samples);
  // Kept only after a whole solve; the old Gauss-Newton structure, which refers to the old
  // transcription, goes first.
  ws.gauss_newton = std::move(owned_gn);
  ws.transcription = std::move(owned);
  return r;
}

}  // namespace galileo
