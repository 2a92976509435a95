#pragma once

// Solving a loaded problem file as `galileo solve` does, and the files its --out folder
// holds: shared by the command line and the Python package, so that both give the same
// results from the same file.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "galileo/core/backend.hpp"
#include "galileo/core/export.hpp"
#include "galileo/core/mesh_refinement.hpp"
#include "galileo/core/output.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/solve.hpp"

namespace galileo {

/// The backend `pf` names with its parameters, or `override_name` when given and different
/// (then with no parameters: the file's belong to its own backend), checked against
/// `options`. Throws Error ("backend 'NAME': why") when it refuses them.
GALILEO_API std::shared_ptr<NlpBackend> make_file_backend(PluginHost& host, const ProblemFile& pf,
                                                          const std::string& override_name,
                                                          const SolverOptions& options);

/// A problem file's solve: the result and, when the file asks for mesh refinement, its passes.
struct FileSolve {
  SolveResult result;
  std::optional<RefinedSolve> refined;
};

/// Solves `pf`'s problem once, or pass by pass with its mesh_refinement (then `pf.problem`
/// becomes the last pass's; `on_pass` is told each pass).
GALILEO_API FileSolve solve_problem_file(ProblemFile& pf, NlpBackend& backend,
                                         const SolverOptions& options,
                                         const std::function<void(const MeshPass&)>& on_pass = {});

/// Everything `galileo solve --out` writes (write_solve_outputs, constraints.csv, bounds.csv,
/// integrals.csv, mesh_history.json) into `out`, not committed.
GALILEO_API void write_file_solve(const OutputFolder& out, const FileSolve& solve,
                                  const Problem& problem, const SolveOrigin& origin);

/// constraints.csv: `phase,t,constraint,row,name,value,lower,upper`, one line per row of each
/// path constraint at each point of `collocation` where the NLP enforces it (the collocation
/// points, and the phase start for `at_start` terms). Infinite bounds are `inf`/`-inf`.
GALILEO_API std::string constraints_csv(const Problem& problem, const Trajectory& collocation);

/// integrals.csv: `phase,constraint,row,name,value,lower,upper`, one line per row of each
/// integral constraint, its value the phase's quadrature at the solution (`integrals`, per
/// phase, as SolveResult::integrals). Empty when no phase has one.
GALILEO_API std::string integrals_csv(const Problem& problem,
                                      const std::vector<std::vector<double>>& integrals);

/// bounds.csv: `phase,kind,column,lower,upper` for every state and control of each phase
/// (kind `state` or `control`), named by its trajectory.csv column; no bound is `inf`/`-inf`.
GALILEO_API std::string bounds_csv(const Problem& problem, const Trajectory& collocation);

}  // namespace galileo
