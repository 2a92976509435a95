#include "galileo/core/plugin_host.hpp"

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "galileo/core/error.hpp"
#include "galileo/core/product_manifold.hpp"
#include "plugin_file.hpp"
#include "galileo/core/version.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;
using Library = std::shared_ptr<boost::dll::shared_library>;

struct Provider {
  Library lib;  // declared first: destroyed after the entry's factories (code in lib)
  PluginEntry entry;
  std::string path;
};

// Objects made by a plugin keep its library mapped: the deleter releases the object first
// (its destructor lives in the library), then the library (docs/writing-plugins.md,
// "ABI and lifetime").
template <class T>
std::shared_ptr<T> keep_loaded(std::shared_ptr<T> obj, Library lib) {
  T* raw = obj.get();
  return std::shared_ptr<T>(raw, [obj = std::move(obj), lib = std::move(lib)](T*) mutable {
    obj.reset();
    lib.reset();
  });
}

std::vector<std::string> split_path_list(const char* value) {
  std::vector<std::string> out;
  if (value == nullptr) return out;
  std::string item;
  std::istringstream in(value);
  while (std::getline(in, item, ':'))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string abi_mismatch(const std::string& file, int abi) {
  return "'" + file + "' was built against plugin ABI version " + std::to_string(abi) +
         ", but this Galileo uses version " + std::to_string(GALILEO_PLUGIN_ABI_VERSION) +
         "; rebuild the plugin against this Galileo";
}

// A plugin's code may throw anything; the host reports it and goes on.
std::string current_exception_text() {
  try {
    throw;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception that is not a std::exception";
  }
}

}  // namespace

struct PluginHost::Impl {
  std::vector<std::string> prepended;
  std::vector<std::string> env_dirs;
  std::string install_dir;
  std::vector<Provider> builtin, explicit_loads, scanned;
  std::vector<PluginRefusal> refused;
  bool scan_done = false;

  std::vector<std::string> dirs() const {
    std::vector<std::string> out = prepended;
    out.insert(out.end(), env_dirs.begin(), env_dirs.end());
    out.push_back(install_dir);
    return out;
  }

  // Checks one library, opens it and reads its manifest; throws Error with the reason on
  // refusal. Nothing of a file that is not a plugin of this ABI runs (detail::check_plugin_file).
  std::vector<Provider> open(const std::string& file) const {
    const detail::PluginFileCheck check = detail::check_plugin_file(file);
    if (!check.refusal.empty()) throw Error("'" + file + "' " + check.refusal);
    if (check.abi_version && *check.abi_version != GALILEO_PLUGIN_ABI_VERSION)
      throw Error(abi_mismatch(file, *check.abi_version));
    Library lib;
    try {
      lib = std::make_shared<boost::dll::shared_library>(
          file, boost::dll::load_mode::rtld_lazy | boost::dll::load_mode::rtld_local);
    } catch (const std::exception& e) {
      // Boost wraps dlerror()'s text, the useful part, between errno noise.
      std::string why = e.what();
      const std::string tag = "dlerror system message: ";
      const auto from = why.find(tag), to = why.rfind(')');
      if (from != std::string::npos && to != std::string::npos && to > from)
        why = why.substr(from + tag.size(), to - from - tag.size());
      throw Error("'" + file + "' cannot be loaded as a shared library: " + why);
    }
    if (!lib->has("galileo_plugin_abi_version"))
      throw Error("'" + file + "' is not a Galileo plugin (no galileo_plugin_abi_version symbol)");
    const int abi = lib->get<const int>("galileo_plugin_abi_version");
    if (abi != GALILEO_PLUGIN_ABI_VERSION) throw Error(abi_mismatch(file, abi));
    if (!lib->has("galileo_register_plugins"))
      throw Error("'" + file + "' has no galileo_register_plugins function");
    PluginRegistrar registrar;
    try {
      auto& reg = lib->get_alias<void(PluginRegistrar&)>("galileo_register_plugins");
      reg(registrar);
    } catch (...) {
      throw Error("'" + file + "' failed to register its plugins: " + current_exception_text());
    }
    std::vector<Provider> out;
    for (const auto& e : registrar.entries()) out.push_back(Provider{lib, e, file});
    return out;
  }

  void scan() {
    if (scan_done) return;
    scan_done = true;
    scanned.clear();
    refused.clear();
    for (const auto& dir : dirs()) {
      std::error_code ec;
      if (!fs::is_directory(dir, ec)) continue;
      std::vector<std::string> files;
      for (const auto& ent : fs::directory_iterator(dir, ec)) {
        if (ent.is_regular_file(ec) && ent.path().extension() == ".so")
          files.push_back(ent.path().string());
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        try {
          for (auto& p : open(f)) scanned.push_back(std::move(p));
        } catch (const Error& e) {
          refused.push_back(PluginRefusal{f, e.what()});
        } catch (...) {
          refused.push_back(PluginRefusal{f, "'" + f + "' failed: " + current_exception_text()});
        }
      }
    }
  }

  const Provider* find(PluginKind kind, const std::string& name) {
    scan();
    for (const auto* list : {&builtin, &explicit_loads, &scanned})
      for (const auto& p : *list)
        if (p.entry.kind == kind && p.entry.name == name) return &p;
    return nullptr;
  }

  std::vector<std::string> names(PluginKind kind) {
    scan();
    std::vector<std::string> out;
    for (const auto* list : {&builtin, &explicit_loads, &scanned})
      for (const auto& p : *list)
        if (p.entry.kind == kind && std::find(out.begin(), out.end(), p.entry.name) == out.end())
          out.push_back(p.entry.name);
    return out;
  }

  [[noreturn]] void unknown(PluginKind kind, const std::string& name, const Config& params) {
    const std::vector<std::string> avail = names(kind);
    std::string msg = "unknown " + to_string(kind) + " '" + name + "'" + did_you_mean(name, avail) +
                      "; available: " + (avail.empty() ? "none" : join(avail, ", ")) +
                      ". Searched: " + join(dirs(), ":");
    // A folder of foreign libraries would make this message hundreds of lines.
    constexpr std::size_t kListed = 5;
    for (std::size_t i = 0; i < refused.size() && i < kListed; ++i)
      msg += (i == 0 ? ". Refused: " : "; ") + refused[i].reason;
    if (refused.size() > kListed)
      msg += "; and " + std::to_string(refused.size() - kListed) +
             " more (galileo plugins lists them)";
    throw Error(params.location(), msg);
  }

  template <class T, class Call>
  std::shared_ptr<T> make(PluginKind kind, const std::string& name, const Config& params,
                          const Call& call) {
    const Provider* p = find(kind, name);
    if (p == nullptr) unknown(kind, name, params);
    std::shared_ptr<T> obj;
    try {
      obj = call(p->entry);
    } catch (const Error&) {
      throw;
    } catch (...) {
      throw Error(params.location(),
                  to_string(kind) + " '" + name + "' failed: " + current_exception_text());
    }
    if (!obj) throw Error(params.location(), to_string(kind) + " '" + name + "' created nothing");
    params.check_all_used();
    return p->lib ? keep_loaded(std::move(obj), p->lib) : obj;
  }
};

PluginHost::PluginHost() : impl_(std::make_unique<Impl>()) {
  impl_->env_dirs = split_path_list(std::getenv("GALILEO_PLUGIN_PATH"));
  impl_->install_dir = default_plugin_dir();
  PluginRegistrar r;
  register_builtin_terms(r);
  for (const auto& e : r.entries()) impl_->builtin.push_back(Provider{nullptr, e, "<built-in>"});
}

PluginHost::~PluginHost() = default;

std::string PluginHost::default_plugin_dir() {
  // The directory of libgalileo_core itself: the same layout in the build and install trees.
  // Normal form: loaded through a relative RPATH (the Python extension's $ORIGIN/../../lib)
  // the location has '..' steps, which messages and listings should not show.
  const fs::path core = boost::dll::this_line_location().string();
  return (core.parent_path() / "galileo" / "plugins").lexically_normal().string();
}

void PluginHost::prepend_search_path(const std::string& dir) {
  impl_->prepended.insert(impl_->prepended.begin(), dir);
  impl_->scan_done = false;
}

std::vector<std::string> PluginHost::search_path() const { return impl_->dirs(); }

void PluginHost::load_library(const std::string& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw Error("plugin file '" + file + "' does not exist");
  for (auto& p : impl_->open(file)) impl_->explicit_loads.push_back(std::move(p));
}

std::vector<PluginInfo> PluginHost::list() {
  impl_->scan();
  std::vector<PluginInfo> out;
  for (const auto* list : {&impl_->builtin, &impl_->explicit_loads, &impl_->scanned})
    for (const auto& p : *list)
      out.push_back(PluginInfo{to_string(p.entry.kind), p.entry.name, p.entry.version,
                               p.entry.description, p.path});
  return out;
}

std::vector<PluginRefusal> PluginHost::problems() {
  impl_->scan();
  return impl_->refused;
}

std::vector<std::string> PluginHost::available(PluginKind kind) { return impl_->names(kind); }

bool PluginHost::has(PluginKind kind, const std::string& name) {
  return impl_->find(kind, name) != nullptr;
}

std::shared_ptr<Manifold> PluginHost::make_manifold(const std::string& name, const Config& params,
                                                    const ManifoldContext& ctx) {
  return impl_->make<Manifold>(PluginKind::kManifold, name, params,
                               [&](const PluginEntry& e) { return e.manifold(params, ctx); });
}

std::shared_ptr<Manifold> PluginHost::make_manifold(const Config& spec,
                                                    const ManifoldContext& ctx) {
  if (spec.is_sequence()) {
    if (spec.size() == 0) spec.fail("a product manifold needs at least one factor");
    std::vector<std::shared_ptr<const Manifold>> factors;
    for (std::size_t i = 0; i < spec.size(); ++i) factors.push_back(make_manifold(spec[i], {}));
    if (factors.size() == 1) return std::const_pointer_cast<Manifold>(factors.front());
    return std::make_shared<ProductManifold>(std::move(factors));
  }
  if (spec.is_scalar()) return make_manifold(spec.as_string(), Config::map(spec.location()), ctx);
  if (!spec.is_map()) spec.fail("expected a manifold name, a map with 'type', or a list of them");
  return make_manifold(spec.at("type").as_string(), spec, ctx);
}

std::shared_ptr<Dynamics> PluginHost::make_dynamics(const std::string& name, const Config& params,
                                                    const DynamicsContext& ctx) {
  return impl_->make<Dynamics>(PluginKind::kDynamics, name, params,
                               [&](const PluginEntry& e) { return e.dynamics(params, ctx); });
}

std::shared_ptr<NlpBackend> PluginHost::make_backend(const std::string& name,
                                                     const Config& params) {
  return impl_->make<NlpBackend>(PluginKind::kBackend, name, params,
                                 [&](const PluginEntry& e) { return e.backend(params); });
}

std::shared_ptr<RunningCost> PluginHost::make_running_cost(const std::string& name,
                                                           const Config& params,
                                                           const TermContext& phase) {
  return impl_->make<RunningCost>(
      PluginKind::kRunningCost, name, params,
      [&](const PluginEntry& e) { return e.running_cost(params, phase); });
}

std::shared_ptr<TerminalCost> PluginHost::make_terminal_cost(const std::string& name,
                                                             const Config& params,
                                                             const TermContext& phase) {
  return impl_->make<TerminalCost>(
      PluginKind::kTerminalCost, name, params,
      [&](const PluginEntry& e) { return e.terminal_cost(params, phase); });
}

std::shared_ptr<PathConstraint> PluginHost::make_path_constraint(const std::string& name,
                                                                 const Config& params,
                                                                 const TermContext& phase) {
  return impl_->make<PathConstraint>(
      PluginKind::kPathConstraint, name, params,
      [&](const PluginEntry& e) { return e.path_constraint(params, phase); });
}

std::shared_ptr<BoundaryConstraint> PluginHost::make_boundary_constraint(
    const std::string& name, const Config& params, const std::vector<TermContext>& points) {
  return impl_->make<BoundaryConstraint>(
      PluginKind::kBoundaryConstraint, name, params,
      [&](const PluginEntry& e) { return e.boundary_constraint(params, points); });
}

std::shared_ptr<JumpMap> PluginHost::make_jump_map(const std::string& name, const Config& params,
                                                   const TermContext& from, const TermContext& to) {
  return impl_->make<JumpMap>(PluginKind::kJumpMap, name, params,
                              [&](const PluginEntry& e) { return e.jump_map(params, from, to); });
}

Config PluginHost::run_schedule(const std::string& name, const Config& params,
                                std::shared_ptr<Schedule>* keep) {
  std::shared_ptr<Schedule> made;
  std::shared_ptr<Schedule>& schedule = keep != nullptr ? *keep : made;
  Config out;
  try {
    if (!schedule) {
      const Provider* p = impl_->find(PluginKind::kSchedule, name);
      if (p == nullptr) impl_->unknown(PluginKind::kSchedule, name, params);
      std::shared_ptr<Schedule> obj = p->entry.schedule();
      if (!obj) throw Error(params.location(), "schedule '" + name + "' created nothing");
      schedule = p->lib ? keep_loaded(std::move(obj), p->lib) : std::move(obj);
    }
    out = schedule->write(params);
  } catch (const Error&) {
    throw;
  } catch (...) {
    throw Error(params.location(), "schedule '" + name + "' failed: " + current_exception_text());
  }
  params.check_all_used();
  if (!out.is_map() || !out.has("phases"))
    throw Error(params.location(), "schedule '" + name + "' produced no phases");
  return out;
}

}  // namespace galileo
