#pragma once

#include <optional>
#include <string>
#include <vector>

#include "galileo/core/backend.hpp"
#include "galileo/core/config.hpp"
#include "galileo/core/export.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/mesh_refinement.hpp"
#include "galileo/core/problem.hpp"
#include "galileo/core/transcription.hpp"

namespace galileo {

/// A problem file, resolved: the problem with its plugins instantiated, and how to solve it.
/// The format is documented key by key in docs/problem-file.md.
struct ProblemFile {
  std::string path;
  Problem problem;
  std::string backend = "ipopt";
  Config backend_params = Config::map();  ///< The backend's construction parameters.
  SolverOptions solver;
  int dense_samples = 10;  ///< Samples per segment in trajectory_dense.csv.
  /// Per phase, a copy of the dynamics node its dynamics and manifold objects were made from
  /// (null for a phase with a manifold of its own): what a later load's `reuse` compares.
  std::vector<Config> dynamics_specs;
  /// The schedule object that wrote the phases (if a schedule did), and its type: a later
  /// load's `reuse` asks it again.
  std::shared_ptr<Schedule> schedule;
  std::string schedule_type;
  /// The `--set KEY=VALUE` overrides applied to the file, in order (summary.json keeps them).
  std::vector<std::string> overrides;
  /// The file's `mesh_refinement`, if it has one (solve_with_mesh_refinement).
  std::optional<MeshRefinementOptions> mesh_refinement;
};

/// Builds a problem from a parsed file. Plugins named by the file are created through
/// `host` (after adding the file's plugin_paths, relative to base_dir). Every key must be
/// known: an unknown key, a type error or a wrong size throws Error with file, line, column.
///
/// With `reuse` (an earlier load: an MPC's last cycle), a schedule of the same type is asked
/// through reuse's object (Schedule), and a phase without a manifold of its own whose
/// dynamics node equals one of reuse's dynamics_specs (Config::same_content: the same text
/// from the same file) shares that phase's dynamics and manifold objects instead of having
/// them made again (a legged model: its checks and kinematic tables). A model file changed
/// on disk in between is therefore not read again. The two problems share the objects'
/// caches: they are not for concurrent solves.
GALILEO_API ProblemFile load_problem(const Config& root, PluginHost& host,
                                     const std::string& base_dir,
                                     const ProblemFile* reuse = nullptr);

/// Reads and builds a problem file.
GALILEO_API ProblemFile load_problem_file(const std::string& path, PluginHost& host);

/// Overrides of a parsed file's keys, before it is loaded (`galileo solve --set`): each
/// "KEY=VALUE" sets the node at the key path KEY (Config::set_path: `phases[0].segments`,
/// `solver.tolerance`, `backend`) to VALUE read as YAML. The loader then checks them as the
/// file's own keys (an unknown key or a bad value is refused naming the override). Throws
/// Error for a malformed override or a path that does not fit the file.
GALILEO_API void apply_overrides(const Config& root, const std::vector<std::string>& overrides);

/// Reads a problem file, applies `overrides` and builds it; the result records them.
GALILEO_API ProblemFile load_problem_file(const std::string& path, PluginHost& host,
                                          const std::vector<std::string>& overrides);

/// A warm start: every phase's guess becomes an earlier run's solution, read from its output
/// folder (trajectory_dense.csv, else trajectory.csv), phase by phase and column by name: the
/// states and controls at the run's samples as fractions of the phase, and a free duration's
/// guess the run's duration (within the bounds). The guess is then interpolated onto this
/// mesh and chart like any guess. The static parameters' guesses become the run's values
/// (parameters.csv, by name, within the bounds). Throws Error when a phase or a column is
/// missing.
GALILEO_API void guess_from_run(Problem& problem, const std::string& dir);

/// The same from a trajectory in memory (a solve's dense one): phase by phase, its states and
/// controls in the order of the problem's dynamics, and its parameters' values.
GALILEO_API void guess_from_trajectory(Problem& problem, const Trajectory& run);

}  // namespace galileo
