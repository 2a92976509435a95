#include "galileo/sim/scenario_run.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "galileo/core/error.hpp"
#include "galileo/sim/scenario_file.hpp"

namespace galileo::sim {
namespace {

namespace fs = std::filesystem;

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string distribution(const sim::Distribution& d) {
  return "{\"median\": " + number(d.median) + ", \"p95\": " + number(d.p95) +
         ", \"max\": " + number(d.max) + "}";
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// What `galileo view` needs to rebuild the world the run saw: the model and the steps.
std::string terrain_json(const SimulationOptions::Steps& steps) {
  if (steps.at.empty()) return "null";
  std::string list;
  for (const auto& st : steps.at)
    list += std::string(list.empty() ? "" : ", ") + "{\"x\": " + number(st.x) +
            ", \"height\": " + number(st.height) + "}";
  return "{\"steps\": [" + list + "], \"width\": " + number(steps.width) +
         ", \"clearance\": " + number(steps.clearance) + ", \"margin\": " + number(steps.margin) +
         "}";
}

// How the run ended: "fell", "simulation_unstable" (MuJoCo's state went bad), "interrupted"
// (a signal), or "completed" only when it simulated its whole duration.
const char* run_status(const SimulationSummary& s) {
  if (s.fell) return "fell";
  if (!s.unstable.empty()) return "simulation_unstable";
  if (s.interrupted) return "interrupted";
  return s.completed ? "completed" : "incomplete";
}

std::string summary_json(const std::string& scenario, const std::string& scenario_file,
                         const SimulationOptions& o, const SimulationSummary& s) {
  return "{\n  \"scenario\": " + quoted(scenario) +
         ",\n  \"scenario_file\": " + quoted(scenario_file) + ",\n  \"model\": " + quoted(o.model) +
         ",\n  \"terrain\": " + terrain_json(o.steps) + ",\n  \"backend\": " + quoted(o.backend) +
         ",\n  \"planner\": " + quoted(o.planner) +
         ",\n  \"mpc_iterations\": " + std::to_string(s.mpc_iterations) +
         ",\n  \"mpc_inner_iterations\": " + std::to_string(s.mpc_inner_iterations) +
         ",\n  \"status\": " + quoted(run_status(s)) +
         ",\n  \"unstable\": " + (s.unstable.empty() ? "null" : quoted(s.unstable)) +
         ",\n  \"fell\": " + (s.fell ? "true" : "false") +
         ",\n  \"requested_duration_s\": " + number(s.requested_time) +
         ",\n  \"simulated_s\": " + number(s.sim_time) +
         ",\n  \"sim_time_s\": " + number(s.sim_time) +
         ",\n  \"distance_m\": " + number(s.distance_m) +
         ",\n  \"path_length_m\": " + number(s.path_length_m) +
         ",\n  \"final_yaw_rad\": " + number(s.final_yaw_rad) +
         ",\n  \"turned_rad\": " + number(s.turned_rad) +
         ",\n  \"mean_forward_velocity\": " + number(s.mean_forward_velocity) +
         ",\n  \"mpc_solve_ms\": " + distribution(s.mpc_solve_ms) +
         ",\n  \"mpc_prepare_ms\": " + distribution(s.mpc_prepare_ms) +
         ",\n  \"mpc_prepared\": " + std::to_string(s.mpc_prepared) +
         ",\n  \"wbc_solve_ms\": " + distribution(s.wbc_solve_ms) +
         ",\n  \"mpc_updates\": " + std::to_string(s.mpc_updates) +
         ",\n  \"mpc_failures\": " + std::to_string(s.mpc_failures) +
         ",\n  \"wbc_failures\": " + std::to_string(s.wbc_failures) +
         ",\n  \"wbc_torque_limits_relaxed\": " + std::to_string(s.wbc_relaxed) +
         ",\n  \"real_time_factor\": " + number(s.real_time_factor) +
         ",\n  \"min_base_height_m\": " + number(s.min_base_height) +
         ",\n  \"max_tilt_rad\": " + number(s.max_tilt) +
         ",\n  \"min_foot_separation_m\": " + number(s.min_foot_separation) + "\n}\n";
}

}  // namespace

ScenarioRun::ScenarioRun(PluginHost& host, const std::string& path, const Config& root,
                         const ScenarioOverrides& overrides)
    : path_(path), name_(fs::path(path).stem().string()) {
  options_ = read_scenario(path, root);
  if (overrides.duration) {
    const double d = *overrides.duration;
    if (!(d > 0 && d <= SimulationOptions::kMaxDuration))
      throw Error("--duration must be a positive number of seconds, at most " +
                  number(SimulationOptions::kMaxDuration) + ", got " + number(d));
    options_.duration = d;
  }
  if (!overrides.backend.empty()) options_.backend = overrides.backend;
  // A scenario's backend that does not exist is refused at its place in the file.
  const Config* mpc = root.find("mpc");
  const Config* backend =
      mpc != nullptr && overrides.backend.empty() ? mpc->find("backend") : nullptr;
  if (backend != nullptr && !host.has(PluginKind::kBackend, options_.backend)) {
    const std::vector<std::string> known = host.available(PluginKind::kBackend);
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    backend->fail("unknown backend '" + options_.backend + "'" +
                  did_you_mean(options_.backend, known) + "; available: " + list);
  }
  if (const Config* r = mpc != nullptr ? mpc->find("real_time_iteration") : nullptr;
      r != nullptr && r->as_bool() && options_.backend != "ocp_sqp")
    r->fail("the real-time iteration is ocp_sqp's (line_search: false), not " + options_.backend +
            "'s");
  options_.interrupt = overrides.interrupt;
  options_.mpc_step = overrides.mpc_step;
  sim_ = std::make_unique<LeggedSimulation>(host, options_);
  root.check_all_used();
}

ScenarioRun::~ScenarioRun() = default;

LeggedSimulation& ScenarioRun::simulation() {
  if (!sim_) throw Error(path_ + ": this scenario has run already");
  return *sim_;
}

ScenarioResult ScenarioRun::run(const std::function<void(const std::string&)>& status) {
  if (!sim_) throw Error(path_ + ": this scenario has run already");
  ScenarioResult r;
  try {
    r.summary = sim_->run(status, &r.log_csv);
  } catch (const Error& e) {
    throw Error(path_ + ": " + e.what());  // the run's file: its errors have no key
  }
  sim_.reset();
  r.status = run_status(r.summary);
  const std::string file = fs::absolute(path_).lexically_normal().string();
  r.summary_json = summary_json(name_, file, options_, r.summary);
  return r;
}

int exit_code(const ScenarioResult& r) {
  if (r.summary.fell || !r.summary.unstable.empty()) return 1;
  if (r.summary.interrupted) return 130;
  return r.status == "completed" ? 0 : 1;
}

}  // namespace galileo::sim
