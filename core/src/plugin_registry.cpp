#include "galileo/core/plugin_registry.hpp"

namespace galileo {

std::string to_string(PluginKind kind) {
  switch (kind) {
    case PluginKind::kManifold:
      return "manifold";
    case PluginKind::kDynamics:
      return "dynamics";
    case PluginKind::kBackend:
      return "backend";
    case PluginKind::kRunningCost:
      return "running_cost";
    case PluginKind::kTerminalCost:
      return "terminal_cost";
    case PluginKind::kPathConstraint:
      return "path_constraint";
    case PluginKind::kBoundaryConstraint:
      return "boundary_constraint";
    case PluginKind::kJumpMap:
      return "jump_map";
    case PluginKind::kSchedule:
      return "schedule";
  }
  return "?";
}

void PluginRegistrar::add(PluginEntry entry) { entries_.push_back(std::move(entry)); }

namespace {
template <class F>
PluginEntry make_entry(PluginKind kind, const std::string& name, const std::string& version,
                       const std::string& description, F PluginEntry::*slot, F factory) {
  PluginEntry e;
  e.kind = kind;
  e.name = name;
  e.version = version;
  e.description = description;
  e.*slot = std::move(factory);
  return e;
}
}  // namespace

void PluginRegistrar::add_manifold(const std::string& n, const std::string& v, const std::string& d,
                                   ManifoldFactory f) {
  add(make_entry(PluginKind::kManifold, n, v, d, &PluginEntry::manifold, std::move(f)));
}
void PluginRegistrar::add_dynamics(const std::string& n, const std::string& v, const std::string& d,
                                   DynamicsFactory f) {
  add(make_entry(PluginKind::kDynamics, n, v, d, &PluginEntry::dynamics, std::move(f)));
}
void PluginRegistrar::add_dynamics(const std::string& n, const std::string& v, const std::string& d,
                                   SimpleDynamicsFactory f) {
  add_dynamics(n, v, d,
               DynamicsFactory([f = std::move(f)](const Config& params, const DynamicsContext&) {
                 return f(params);
               }));
}
void PluginRegistrar::add_backend(const std::string& n, const std::string& v, const std::string& d,
                                  BackendFactory f) {
  add(make_entry(PluginKind::kBackend, n, v, d, &PluginEntry::backend, std::move(f)));
}
void PluginRegistrar::add_running_cost(const std::string& n, const std::string& v,
                                       const std::string& d, RunningCostFactory f) {
  add(make_entry(PluginKind::kRunningCost, n, v, d, &PluginEntry::running_cost, std::move(f)));
}
void PluginRegistrar::add_terminal_cost(const std::string& n, const std::string& v,
                                        const std::string& d, TerminalCostFactory f) {
  add(make_entry(PluginKind::kTerminalCost, n, v, d, &PluginEntry::terminal_cost, std::move(f)));
}
void PluginRegistrar::add_path_constraint(const std::string& n, const std::string& v,
                                          const std::string& d, PathConstraintFactory f) {
  add(make_entry(PluginKind::kPathConstraint, n, v, d, &PluginEntry::path_constraint,
                 std::move(f)));
}
void PluginRegistrar::add_boundary_constraint(const std::string& n, const std::string& v,
                                              const std::string& d, BoundaryConstraintFactory f) {
  add(make_entry(PluginKind::kBoundaryConstraint, n, v, d, &PluginEntry::boundary_constraint,
                 std::move(f)));
}
void PluginRegistrar::add_jump_map(const std::string& n, const std::string& v, const std::string& d,
                                   JumpMapFactory f) {
  add(make_entry(PluginKind::kJumpMap, n, v, d, &PluginEntry::jump_map, std::move(f)));
}

void PluginRegistrar::add_schedule(const std::string& n, const std::string& v, const std::string& d,
                                   ScheduleFactory f) {
  add(make_entry(PluginKind::kSchedule, n, v, d, &PluginEntry::schedule, std::move(f)));
}

namespace {
class FunctionSchedule final : public Schedule {
 public:
  explicit FunctionSchedule(ScheduleFunction f) : f_(std::move(f)) {}
  Config write(const Config& params) override { return f_(params); }

 private:
  ScheduleFunction f_;
};
}  // namespace

void PluginRegistrar::add_schedule(const std::string& n, const std::string& v, const std::string& d,
                                   ScheduleFunction f) {
  add_schedule(n, v, d, ScheduleFactory([f = std::move(f)] {
                 return std::make_shared<FunctionSchedule>(f);
               }));
}

}  // namespace galileo
