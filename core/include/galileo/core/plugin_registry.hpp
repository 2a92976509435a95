#pragma once

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "galileo/core/backend.hpp"
#include "galileo/core/config.hpp"
#include "galileo/core/dynamics.hpp"
#include "galileo/core/export.hpp"
#include "galileo/core/manifold.hpp"
#include "galileo/core/terms.hpp"

namespace galileo {

enum class PluginKind {
  kManifold,
  kDynamics,
  kBackend,
  kRunningCost,
  kTerminalCost,
  kPathConstraint,
  kBoundaryConstraint,
  kJumpMap,
  kSchedule,
};

/// "manifold", "dynamics", "backend", "running_cost", "terminal_cost", "path_constraint",
/// "boundary_constraint", "jump_map", "schedule".
GALILEO_API std::string to_string(PluginKind kind);

/// What a manifold factory knows: the state size the phase's dynamics expects (so that
/// "euclidean" needs no dimension in the problem file).
struct ManifoldContext {
  int nx = -1;
  int ndx = -1;
};

using ManifoldFactory =
    std::function<std::shared_ptr<Manifold>(const Config& params, const ManifoldContext& ctx)>;
using DynamicsFactory =
    std::function<std::shared_ptr<Dynamics>(const Config& params, const DynamicsContext& ctx)>;
/// A dynamics factory that does not need the problem's context.
using SimpleDynamicsFactory = std::function<std::shared_ptr<Dynamics>(const Config& params)>;
using BackendFactory = std::function<std::shared_ptr<NlpBackend>(const Config& params)>;
using RunningCostFactory =
    std::function<std::shared_ptr<RunningCost>(const Config& params, const TermContext& phase)>;
using TerminalCostFactory =
    std::function<std::shared_ptr<TerminalCost>(const Config& params, const TermContext& phase)>;
using PathConstraintFactory =
    std::function<std::shared_ptr<PathConstraint>(const Config& params, const TermContext& phase)>;
/// One context per event point, in the order the problem lists them.
using BoundaryConstraintFactory = std::function<std::shared_ptr<BoundaryConstraint>(
    const Config& params, const std::vector<TermContext>& points)>;
using JumpMapFactory = std::function<std::shared_ptr<JumpMap>(
    const Config& params, const TermContext& from, const TermContext& to)>;
/// A schedule writes problem-file text for the user: from its parameters (the file's
/// `schedule` map) write() returns a map with `phases` (and optionally `boundary`) that the
/// loader then reads as if the file had them, e.g. a gait's contact phases. One object may
/// be asked again and again (an MPC's cycles, through load_problem's reuse), so it may keep
/// what it derived from parameters that have not changed (a robot model) between calls;
/// it is not asked concurrently.
class GALILEO_API Schedule {
 public:
  virtual ~Schedule() = default;
  virtual Config write(const Config& params) = 0;
};
using ScheduleFactory = std::function<std::shared_ptr<Schedule>()>;
/// A schedule that keeps nothing between calls, as a function.
using ScheduleFunction = std::function<Config(const Config& params)>;

/// One thing a plugin library provides. Exactly the factory matching `kind` is set.
struct PluginEntry {
  PluginKind kind = PluginKind::kDynamics;
  std::string name;
  std::string version;
  std::string description;
  ManifoldFactory manifold;
  DynamicsFactory dynamics;
  BackendFactory backend;
  RunningCostFactory running_cost;
  TerminalCostFactory terminal_cost;
  PathConstraintFactory path_constraint;
  BoundaryConstraintFactory boundary_constraint;
  JumpMapFactory jump_map;
  ScheduleFactory schedule;
};

/// What a plugin's registration function fills (see galileo/plugin/plugin.hpp).
class GALILEO_API PluginRegistrar {
 public:
  void add(PluginEntry entry);
  const std::vector<PluginEntry>& entries() const { return entries_; }

  void add_manifold(const std::string& name, const std::string& version,
                    const std::string& description, ManifoldFactory f);
  void add_dynamics(const std::string& name, const std::string& version,
                    const std::string& description, DynamicsFactory f);
  void add_dynamics(const std::string& name, const std::string& version,
                    const std::string& description, SimpleDynamicsFactory f);
  void add_backend(const std::string& name, const std::string& version,
                   const std::string& description, BackendFactory f);
  void add_running_cost(const std::string& name, const std::string& version,
                        const std::string& description, RunningCostFactory f);
  void add_terminal_cost(const std::string& name, const std::string& version,
                         const std::string& description, TerminalCostFactory f);
  void add_path_constraint(const std::string& name, const std::string& version,
                           const std::string& description, PathConstraintFactory f);
  void add_boundary_constraint(const std::string& name, const std::string& version,
                               const std::string& description, BoundaryConstraintFactory f);
  void add_jump_map(const std::string& name, const std::string& version,
                    const std::string& description, JumpMapFactory f);
  void add_schedule(const std::string& name, const std::string& version,
                    const std::string& description, ScheduleFactory f);
  void add_schedule(const std::string& name, const std::string& version,
                    const std::string& description, ScheduleFunction f);

  /// A dynamics model written for DynamicsT: Model must be constructible from const Config&,
  /// or from (const Config&, const DynamicsContext&) when it uses the problem's parameters.
  template <class Model>
  void add_dynamics(const std::string& name, const std::string& version,
                    const std::string& description) {
    add_dynamics(
        name, version, description,
        DynamicsFactory(
            [](const Config& params, const DynamicsContext& ctx) -> std::shared_ptr<Dynamics> {
              if constexpr (std::is_constructible_v<Model, const Config&, const DynamicsContext&>)
                return std::make_shared<DynamicsT<Model>>(params, ctx);
              else
                return std::make_shared<DynamicsT<Model>>(params);
            }));
  }

 private:
  std::vector<PluginEntry> entries_;
};

}  // namespace galileo
