#pragma once

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "galileo/core/export.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/mesh_refinement.hpp"
#include "galileo/core/solve.hpp"

namespace galileo {

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so
/// that readers see either the old file or the new one, never a part. Throws Error.
GALILEO_API void write_file_atomically(const std::string& path, const std::string& content);

/// Creates `dir` (and parents) or throws Error saying why it cannot be written.
GALILEO_API void make_output_dir(const std::string& dir);

/// A run's output folder, written aside and put in place whole (docs/errors.md, "outputs").
///
/// The files go to a staging folder of this run beside `dir` (`.NAME.partial.HOST.PID`);
/// commit() swaps it with `dir` in one rename and removes what was there, so a reader sees the
/// previous complete run or this one, never a mix, also with two runs into one folder at once.
/// Dropped without commit() (an error, a full disk) the staging folder is removed and `dir`
/// left as it was. An existing `dir` is replaced only if it is empty or an earlier run's (it
/// has a summary.json); a staging folder left by a killed run on this host is removed.
class GALILEO_API OutputFolder {
 public:
  /// Checks that `dir` may be replaced and creates the staging folder; throws Error why not.
  explicit OutputFolder(const std::string& dir);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::string& dir() const { return dir_; }
  /// The path `name` will have inside the folder before commit().
  std::string staged(const std::string& name) const;
  /// Writes one file into the staging folder; throws Error (with the reason) on failure.
  void write(const std::string& name, const std::string& content) const;
  /// Puts the staging folder in place of `dir`. Throws Error; then `dir` is as it was.
  void commit();

 private:
  std::string dir_, staging_;
  bool committed_ = false;
};

/// CSV with a header row: phase (index), t, then the state and control names (the union
/// over phases, empty cells where a phase lacks a column).
GALILEO_API std::string trajectory_csv(const Trajectory& trajectory);

/// costates.csv: phase (index), t, hamiltonian, then lambda_<name> for the costates' names
/// (the union over phases, empty cells where a phase lacks one).
GALILEO_API std::string costates_csv(const std::vector<PhaseCostates>& costates);

/// parameters.csv: `name,value`, one line per static parameter (Problem::parameters).
GALILEO_API std::string parameters_csv(const Problem& problem, const Trajectory& trajectory);

/// mesh_history.json: how a refinement ended (reached, message) and one record per pass
/// (pass, segments, degrees, max_error, errors, status, objective, iterations, n_variables).
GALILEO_API std::string mesh_history_json(const RefinedSolve& solve);

/// Where a solve's problem came from, for summary.json: the file solved (galileo view finds
/// the robot there), the `--set` overrides applied to it and the folder of a warm start.
struct SolveOrigin {
  std::string problem_file;
  std::vector<std::string> overrides;
  std::string guess_from;
};

/// summary.json: status, message, objective, iterations, max_constraint_violation,
/// wall_time_s, evaluation_time_s, solver_time_s, n_variables, n_constraints, backend,
/// problem, durations, parameters (a map, when the problem has any), phases, and what `origin`
/// knows (problem_file, overrides, guess_from).
GALILEO_API std::string summary_json(const SolveResult& result, const Problem& problem,
                                     const SolveOrigin& origin = {});

/// Writes summary.json, trajectory.csv, trajectory_dense.csv and (when the result has them)
/// costates.csv and parameters.csv into `out` (not committed).
GALILEO_API void write_solve_outputs(const OutputFolder& out, const SolveResult& result,
                                     const Problem& problem, const SolveOrigin& origin = {});

/// One row of a results table: ordered (key, value) pairs; NaN and infinities become null.
using JsonValue = std::variant<std::string, double, long long>;
using JsonRecord = std::vector<std::pair<std::string, JsonValue>>;

/// A JSON array of objects, one per record, keys in record order.
GALILEO_API std::string records_json(const std::vector<JsonRecord>& records);

/// `galileo plugins --json`: {"plugins": [{name, kind, version, path, description}],
/// "refused": [{path, reason}], "search_path": [folders]}.
GALILEO_API std::string plugins_json(const std::vector<PluginInfo>& plugins,
                                     const std::vector<PluginRefusal>& refused,
                                     const std::vector<std::string>& search_path);

}  // namespace galileo
