#pragma once

// A scenario file run as `galileo mpc` runs it (docs/mpc.md): shared by the command line and
// the Python package, so that both check, simulate and report a scenario alike.

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "galileo/core/config.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/sim/legged_simulation.hpp"

namespace galileo::sim {

/// What a run changes of its scenario (the command line's --duration and --backend).
struct ScenarioOverrides {
  std::optional<double> duration;                ///< s, in (0, SimulationOptions::kMaxDuration]
  std::string backend;                           ///< the MPC's NLP backend instead of mpc.backend
  const std::atomic<bool>* interrupt = nullptr;  ///< when true, the run stops at its next step
  /// Each MPC tick's update, instead of the MPC's own (SimulationOptions::mpc_step).
  decltype(SimulationOptions::mpc_step) mpc_step;
};

/// A finished run: its summary and the two files `galileo mpc --out` writes.
struct ScenarioResult {
  SimulationSummary summary;
  /// "completed" (its whole duration), "fell", "simulation_unstable", "interrupted" or
  /// "incomplete".
  std::string status;
  std::string log_csv;       ///< log.csv: one row per control step (docs/mpc.md)
  std::string summary_json;  ///< summary.json
};

/// A scenario read and checked, ready to run: the model loaded, the MPC's first problem
/// written, every key of the file read. Bad input throws Error at its place in the file.
class ScenarioRun {
 public:
  /// `path` names the scenario in the summary and its folder resolves relative model paths;
  /// `root` is its parsed tree (Config::from_yaml_file(path), or text of the same content).
  ScenarioRun(PluginHost& host, const std::string& path, const Config& root,
              const ScenarioOverrides& overrides);
  ~ScenarioRun();
  ScenarioRun(const ScenarioRun&) = delete;
  ScenarioRun& operator=(const ScenarioRun&) = delete;

  const SimulationOptions& options() const { return options_; }
  /// The scenario's name: its file's stem.
  const std::string& name() const { return name_; }
  /// The simulation (its MPC, the planner's state), until run().
  LeggedSimulation& simulation();
  /// Simulates it; `status` gets LeggedSimulation::run's line every ~0.1 s of simulated time.
  /// An error of the run is thrown naming the scenario file. Once only.
  ScenarioResult run(const std::function<void(const std::string&)>& status);

 private:
  std::string path_, name_;
  SimulationOptions options_;
  std::unique_ptr<LeggedSimulation> sim_;
};

/// How `galileo mpc` exits on a result: 0 completed, 1 fell, unstable or incomplete, 130
/// interrupted.
int exit_code(const ScenarioResult& result);

}  // namespace galileo::sim
