#pragma once

#include <memory>
#include <string>
#include <vector>

#include "galileo/core/export.hpp"
#include "galileo/core/plugin_registry.hpp"

namespace galileo {

struct PluginInfo {
  std::string kind;
  std::string name;
  std::string version;
  std::string description;
  std::string path;  ///< The library file, or "<built-in>".
};

/// A file in the search path that was not loaded, and why.
struct PluginRefusal {
  std::string path;
  std::string reason;  ///< The whole message, naming the file.
};

/// Finds, loads and instantiates plugins by kind and name (docs/writing-plugins.md).
///
/// Search order: folders added with prepend_search_path() (the problem file's
/// plugin_paths), then the folders in GALILEO_PLUGIN_PATH (':'-separated), then the
/// install's plugin folder <libdir>/galileo/plugins next to libgalileo_core. The first
/// provider of a (kind, name) wins. Each library must export the ABI version it was built
/// against; a mismatch is refused with a message saying so. A file is loaded only after its
/// ELF headers and symbols, read by the host, show a whole plugin for this machine.
///
/// Objects a plugin creates keep its library loaded (they may outlive the host).
class GALILEO_API PluginHost {
 public:
  PluginHost();
  ~PluginHost();
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  /// The folder next to libgalileo_core where installed plugins live.
  static std::string default_plugin_dir();

  void prepend_search_path(const std::string& dir);
  std::vector<std::string> search_path() const;
  /// Loads one library explicitly; throws Error saying why it is refused.
  void load_library(const std::string& file);

  /// Everything found (built-ins first), scanning the search path on first use.
  std::vector<PluginInfo> list();
  /// Files in the search path that were refused, each with the reason.
  std::vector<PluginRefusal> problems();
  std::vector<std::string> available(PluginKind kind);
  bool has(PluginKind kind, const std::string& name);

  // Factories. `params` is the whole spec map of the object; after construction every key
  // in it must have been read (an unknown key is an error naming the nearest valid one).
  std::shared_ptr<Manifold> make_manifold(const std::string& name, const Config& params,
                                          const ManifoldContext& ctx = {});
  /// A manifold from a problem-file spec: a name, a map {type: name, ...}, or a list of such
  /// specs for a product (e.g. [so3, {type: euclidean, dim: 3}]). Factors of a product take
  /// no size from the context, so a Euclidean factor must give its dim.
  std::shared_ptr<Manifold> make_manifold(const Config& spec, const ManifoldContext& ctx);
  std::shared_ptr<Dynamics> make_dynamics(const std::string& name, const Config& params,
                                          const DynamicsContext& ctx = {});
  std::shared_ptr<NlpBackend> make_backend(const std::string& name, const Config& params);
  std::shared_ptr<RunningCost> make_running_cost(const std::string& name, const Config& params,
                                                 const TermContext& phase);
  std::shared_ptr<TerminalCost> make_terminal_cost(const std::string& name, const Config& params,
                                                   const TermContext& phase);
  std::shared_ptr<PathConstraint> make_path_constraint(const std::string& name,
                                                       const Config& params,
                                                       const TermContext& phase);
  std::shared_ptr<BoundaryConstraint> make_boundary_constraint(
      const std::string& name, const Config& params, const std::vector<TermContext>& points);
  std::shared_ptr<JumpMap> make_jump_map(const std::string& name, const Config& params,
                                         const TermContext& from, const TermContext& to);
  /// Runs a schedule plugin; its result is a map with `phases` and maybe `boundary`. With
  /// `keep`, the schedule object *keep is asked when set (one of this name), else a new one
  /// is made and left there.
  Config run_schedule(const std::string& name, const Config& params,
                      std::shared_ptr<Schedule>* keep = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Registers the terms built into libgalileo_core (quadratic and linear costs, duration,
/// linear constraints, affine jumps); see docs/problem-file.md.
GALILEO_API void register_builtin_terms(PluginRegistrar& registrar);

}  // namespace galileo
