#include "galileo/core/solve_file.hpp"

#include "galileo/core/error.hpp"

namespace galileo {

std::shared_ptr<NlpBackend> make_file_backend(PluginHost& host, const ProblemFile& pf,
                                              const std::string& override_name,
                                              const SolverOptions& options) {
  std::string name = pf.backend;
  Config params = pf.backend_params;
  if (!override_name.empty() && override_name != pf.backend) {
    name = override_name;
    params = Config::map();
  }
  auto backend = host.make_backend(name, params);
  std::string why;
  if (!backend->validate(options, &why)) throw Error("backend '" + name + "': " + why);
  return backend;
}

FileSolve solve_problem_file(ProblemFile& pf, NlpBackend& backend, const SolverOptions& options,
                             const std::function<void(const MeshPass&)>& on_pass) {
  FileSolve s;
  if (!pf.mesh_refinement) {
    s.result = solve_problem(pf.problem, backend, options, pf.dense_samples);
    return s;
  }
  s.refined = solve_with_mesh_refinement(pf.problem, backend, options, pf.dense_samples,
                                         *pf.mesh_refinement, on_pass);
  pf.problem = s.refined->problem;
  s.result = s.refined->result;
  return s;
}

void write_file_solve(const OutputFolder& out, const FileSolve& solve, const Problem& problem,
                      const SolveOrigin& origin) {
  const SolveResult& r = solve.result;
  out.write("constraints.csv", constraints_csv(problem, r.trajectory));
  out.write("bounds.csv", bounds_csv(problem, r.trajectory));
  const std::string integrals = integrals_csv(problem, r.integrals);
  if (!integrals.empty()) out.write("integrals.csv", integrals);
  write_solve_outputs(out, r, problem, origin);
  if (solve.refined) out.write("mesh_history.json", mesh_history_json(*solve.refined));
}

}  // namespace galileo
