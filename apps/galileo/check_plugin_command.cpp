#include "check_plugin_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "galileo/core/config.hpp"
#include "galileo/core/constants.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/testing/checks.hpp"

namespace galileo::app {
namespace {

namespace fs = std::filesystem;
using testing::CheckReport;

struct Subject {
  PluginInfo info;
  CheckReport report;
  std::string skipped;  ///< why it was not checked, if it was not
};

Config spec_or(const std::string& yaml, const std::string& fallback) {
  return Config::from_yaml_string(yaml.empty() ? fallback : yaml);
}

// A term's phase: the --dynamics spec's model on its manifold (or --manifold).
struct Phase {
  std::shared_ptr<Dynamics> dynamics;
  std::shared_ptr<Manifold> manifold;
  TermContext context;
};

Phase phase_of(PluginHost& host, const CheckPluginArgs& a) {
  if (a.dynamics.empty())
    throw Error(
        "a term is checked in a phase: give its dynamics with --dynamics (e.g. "
        "'{type: double_integrator, dim: 2}')");
  const Config spec = Config::from_yaml_string(a.dynamics);
  Phase p;
  const std::string type = spec.is_scalar() ? spec.as_string() : spec.at("type").as_string();
  p.dynamics = host.make_dynamics(type, spec.is_scalar() ? Config::map() : spec);
  p.manifold = host.make_manifold(spec_or(a.manifold, p.dynamics->default_manifold()),
                                  ManifoldContext{p.dynamics->nx(), p.dynamics->ndx()});
  p.context.phase_name = "check";
  p.context.nx = p.dynamics->nx();
  p.context.ndx = p.dynamics->ndx();
  p.context.nu = p.dynamics->nu();
  p.context.manifold = p.manifold.get();
  p.context.dynamics = p.dynamics.get();
  return p;
}

CheckReport check_one(PluginHost& host, const PluginInfo& info, const CheckPluginArgs& a,
                      const testing::CheckOptions& o, std::string* skipped) {
  const Config params = spec_or(a.params, "{}");
  if (info.kind == "manifold")
    return testing::check_manifold(*host.make_manifold(info.name, params), o);
  if (info.kind == "dynamics") {
    const auto dyn = host.make_dynamics(info.name, params);
    const auto man = host.make_manifold(spec_or(a.manifold, dyn->default_manifold()),
                                        ManifoldContext{dyn->nx(), dyn->ndx()});
    return testing::check_dynamics(*dyn, *man, o);
  }
  if (info.kind == "running_cost" || info.kind == "terminal_cost" ||
      info.kind == "path_constraint") {
    const Phase p = phase_of(host, a);
    const int nu = p.context.nu;
    if (info.kind == "running_cost")
      return testing::check_running_cost(*host.make_running_cost(info.name, params, p.context),
                                         *p.manifold, nu, o);
    if (info.kind == "terminal_cost")
      return testing::check_terminal_cost(*host.make_terminal_cost(info.name, params, p.context),
                                          *p.manifold, o);
    return testing::check_path_constraint(*host.make_path_constraint(info.name, params, p.context),
                                          *p.manifold, nu, o);
  }
  *skipped =
      "check-plugin checks manifolds, dynamics, running and terminal costs and path "
      "constraints; a " +
      info.kind + " is not checked";
  return {};
}

// The plugins a target names: every plugin of a library file, or every kind of a name (one
// with `kind`); each (kind, name) once.
std::vector<PluginInfo> subjects_of(PluginHost& host, const std::string& target,
                                    const std::string& kind) {
  std::vector<PluginInfo> out;
  auto add = [&](const PluginInfo& p) {
    if (!kind.empty() && p.kind != kind) return;
    for (const PluginInfo& q : out)
      if (q.kind == p.kind && q.name == p.name) return;
    out.push_back(p);
  };
  const bool file = target.find('/') != std::string::npos || fs::path(target).extension() == ".so";
  if (file) {
    host.load_library(target);
    std::error_code ec;
    const fs::path want = fs::weakly_canonical(target, ec);
    for (const PluginInfo& p : host.list())
      if (p.path != "<built-in>" && fs::weakly_canonical(p.path, ec) == want) add(p);
    if (out.empty())
      throw Error("library '" + target + "' registers no plugins" +
                  (kind.empty() ? "" : " of kind " + kind));
    return out;
  }
  for (const PluginInfo& p : host.list())
    if (p.name == target) add(p);
  if (out.empty())
    throw Error("no plugin named '" + target + "'" + (kind.empty() ? "" : " of kind " + kind) +
                " on the search path (galileo plugins lists them; a library file is checked "
                "whole: give its path)");
  return out;
}

}  // namespace

int run_check_plugin(const CheckPluginArgs& a) {
  if (a.samples < 1) throw Error("--samples must be at least 1");
  if (!(a.radius > 0) || !(a.tolerance > 0))
    throw Error("--radius and --tolerance must be positive");
  // Specs that are not YAML are bad input, before any plugin is made from them.
  for (const std::string* yaml : {&a.params, &a.manifold, &a.dynamics})
    if (!yaml->empty()) Config::from_yaml_string(*yaml);
  PluginHost host;
  testing::CheckOptions o;
  o.samples = a.samples;
  o.radius = a.radius;
  o.tolerance = a.tolerance;
  std::vector<Subject> subjects;
  for (const PluginInfo& info : subjects_of(host, a.target, a.kind)) {
    Subject s{info, {}, ""};
    try {
      s.report = check_one(host, info, a, o, &s.skipped);
    } catch (const Error& e) {
      // A factory that refuses its parameters (given or not) fails its check, saying why.
      s.report.subject = info.kind + " " + info.name;
      testing::record(
          &s.report, "made from its parameters", kNaN, 0.0,
          std::string(e.what()) + (a.params.empty() ? " (give them with --params)" : ""));
    }
    if (s.report.subject.empty()) s.report.subject = info.kind + " " + info.name;
    subjects.push_back(std::move(s));
  }
  int failed = 0;
  for (const Subject& s : subjects) failed += s.skipped.empty() && !s.report.passed();
  if (a.json) {
    nlohmann::json out = {{"failed", failed}, {"plugins", nlohmann::json::array()}};
    for (const Subject& s : subjects) {
      nlohmann::json p = {{"kind", s.info.kind},
                          {"name", s.info.name},
                          {"path", s.info.path},
                          {"subject", s.report.subject},
                          {"checked", s.skipped.empty()},
                          {"passed", s.report.passed()},
                          {"checks", nlohmann::json::array()}};
      if (!s.skipped.empty()) p["skipped"] = s.skipped;
      for (const testing::Check& c : s.report.checks)
        p["checks"].push_back(
            {{"name", c.name},
             {"passed", c.passed},
             {"samples", c.samples},
             {"worst", std::isfinite(c.worst) ? nlohmann::json(c.worst) : nlohmann::json(nullptr)},
             {"detail", c.detail}});
      out["plugins"].push_back(p);
    }
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    for (const Subject& s : subjects) {
      std::printf("%s '%s' (%s)\n", s.info.kind.c_str(), s.info.name.c_str(), s.info.path.c_str());
      if (!s.skipped.empty()) {
        std::printf("  not checked: %s\n", s.skipped.c_str());
        continue;
      }
      const std::string table = testing::format_report(s.report);
      std::printf("%s", table.substr(table.find('\n') + 1).c_str());
    }
    std::printf("%zu plugin(s), %d failed\n", subjects.size(), failed);
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace galileo::app
