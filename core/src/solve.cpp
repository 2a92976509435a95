#include "galileo/core/solve.hpp"

#include "galileo/core/error.hpp"
#include "galileo/core/gauss_newton.hpp"

namespace galileo {
namespace {

// The NLP a backend sees: the transcription, or its Gauss-Newton wrapper, which drops every
// cost that is not a sum of squares: such problems are refused.
struct Transcribed {
  std::unique_ptr<LgrTranscription> lgr;
  std::unique_ptr<GaussNewtonNlp> gn;
  Nlp& nlp() { return gn ? static_cast<Nlp&>(*gn) : *lgr; }
};

Transcribed transcribe(const Problem& problem, const SolverOptions& options, const SolveWorkspace& ws) {
  Transcribed t;
  t.lgr = std::make_unique<LgrTranscription>(problem, ws.transcription.get());
  if (options.hessian == HessianStrategy::kGaussNewton) {
    t.gn = std::make_unique<GaussNewtonNlp>(*t.lgr, ws.gauss_newton.get());
    std::vector<double> x0(t.lgr->num_variables());
    t.lgr->initial_point(x0.data());
    double mismatch = 0;
    if (t.gn->objective_mismatch(x0.data(), &mismatch) && mismatch > 1e-9)
      throw Error("hessian: gauss-newton needs every cost to be a sum of squares (the built-in "
                  "quadratic costs); this problem's objective differs from 1/2 |r|^2 by a "
                  "relative " + std::to_string(mismatch) + " at the initial guess");
  }
  return t;
}

// What the backend solves in a workspace: its Gauss-Newton wrapper, or the transcription.
Nlp& backend_nlp(SolveWorkspace& ws) {
  return ws.gauss_newton ? static_cast<Nlp&>(*ws.gauss_newton) : *ws.transcription;
}

// The old Gauss-Newton structure refers to the old transcription: it goes first.
void keep(Transcribed* t, SolveWorkspace* ws) {
  ws->gauss_newton = std::move(t->gn);
  ws->transcription = std::move(t->lgr);
}

void sample(LgrTranscription& nlp, int dense_samples, SolveResult* r) {
  std::vector<double>& x = r->solution.x;
  if (static_cast<int>(x.size()) != nlp.num_variables()) {
    x.resize(nlp.num_variables());
    nlp.initial_point(x.data());
  }
  r->counts = nlp.counts();
  r->durations = nlp.durations(x.data());
  r->trajectory = nlp.collocation_trajectory(x.data());
  r->dense = nlp.dense_trajectory(x.data(), dense_samples);
}

}  // namespace

SolveResult solve_problem(const Problem& problem, NlpBackend& backend,
                          const SolverOptions& options, int dense_samples, SolveWorkspace* workspace) {
  SolveWorkspace local;
  SolveWorkspace& ws = workspace != nullptr ? *workspace : local;
  Transcribed t = transcribe(problem, options, ws);
  SolveResult r;
  r.summary = backend.solve(t.nlp(), options, &r.solution);
  sample(*t.lgr, dense_samples, &r);
  // Kept only after a whole solve.
  keep(&t, &ws);
  ws.prepared = false;
  return r;
}

bool prepare_problem(const Problem& problem, NlpBackend& backend, const SolverOptions& options,
                     SolveWorkspace* workspace, std::string* why_not) {
  Transcribed t = transcribe(problem, options, *workspace);
  workspace->prepared = false;
  keep(&t, workspace);
  workspace->prepared = backend.prepare(backend_nlp(*workspace), options, why_not);
  return workspace->prepared;
}

SolveResult feedback_problem(NlpBackend& backend, const SolverOptions& options, SolveWorkspace* workspace,
                             int dense_samples) {
  SolveResult r;
  if (!workspace->prepared || !workspace->transcription) {
    r.summary.backend = backend.name();
    r.summary.status = SolverStatus::kInvalidProblem;
    r.summary.message = "feedback without a prepared problem (prepare_problem first)";
    return r;
  }
  workspace->prepared = false;
  r.summary = backend.feedback(backend_nlp(*workspace), options, &r.solution);
  sample(*workspace->transcription, dense_samples, &r);
  return r;
}

}  // namespace galileo
