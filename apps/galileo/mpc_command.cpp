// `galileo mpc SCENARIO.yaml`: a scenario file (docs/mpc.md) becomes a LeggedSimulation.
#include "mpc_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"
#include "galileo/sim/legged_simulation.hpp"
#include "plot_command.hpp"
#include "galileo/sim/scenario_file.hpp"

namespace galileo::app {
namespace {

namespace fs = std::filesystem;
using sim::SimulationOptions;
using sim::SimulationSummary;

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

int run_mpc(const MpcArgs& args) {
  const Config root = Config::from_yaml_file(args.scenario);
  SimulationOptions o = sim::read_scenario(args.scenario, root);
  if (args.duration_given) {
    if (!(args.duration > 0 && args.duration <= SimulationOptions::kMaxDuration))
      throw Error("--duration must be a positive number of seconds, at most " +
                  number(SimulationOptions::kMaxDuration) + ", got " + number(args.duration));
    o.duration = args.duration;
  }
  if (!args.backend.empty()) o.backend = args.backend;
  const std::string name = fs::path(args.scenario).stem().string();
  const std::string out = args.out.empty() ? (fs::path("results") / name).string() : args.out;
  PluginHost host;
  // A scenario's backend that does not exist is refused at its place in the file.
  const Config* mpc = root.find("mpc");
  const Config* backend = mpc != nullptr && args.backend.empty() ? mpc->find("backend") : nullptr;
  if (backend != nullptr && !host.has(PluginKind::kBackend, o.backend)) {
    const std::vector<std::string> known = host.available(PluginKind::kBackend);
    std::string list;
    for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
    backend->fail("unknown backend '" + o.backend + "'" + did_you_mean(o.backend, known) +
                  "; available: " + list);
  }
  if (const Config* r = mpc != nullptr ? mpc->find("real_time_iteration") : nullptr;
      r != nullptr && r->as_bool() && o.backend != "ocp_sqp")
    r->fail("the real-time iteration is ocp_sqp's (line_search: false), not " + o.backend + "'s");
  o.interrupt = args.interrupt;
  sim::LeggedSimulation sim(host, o);
  root.check_all_used();
  OutputFolder folder(out);  // before the run: a folder it may not replace fails now
  std::string log;
  SimulationSummary s;
  try {
    s = sim.run(
        [&](const std::string& line) {
          if (!args.quiet) {
            std::printf("\r%s", line.c_str());
            std::fflush(stdout);
          }
        },
        &log);
  } catch (const Error& e) {
    throw Error(args.scenario + ": " + e.what());  // the run's file: its errors have no key
  }
  if (!args.quiet) std::printf("\n");
  folder.write("log.csv", log);
  const std::string scenario_file = fs::absolute(args.scenario).lexically_normal().string();
  folder.write("summary.json", summary_json(name, scenario_file, o, s));
  folder.commit();
  char prepared[96] = "";
  if (s.mpc_prepared > 0)
    std::snprintf(prepared, sizeof prepared, " after %.1f ms of preparation (%d of %d updates)",
                  s.mpc_prepare_ms.median, s.mpc_prepared, s.mpc_updates);
  const std::string status = run_status(s);
  std::printf(
      "%s: %s after %.2f s of %.2f, %.3f m (%.3f m along its path) at %.3f m/s forward, turned "
      "%.2f rad to a yaw of %.2f; MPC median %.1f ms (p95 %.1f)%s, %d failures; WBC median "
      "%.3f ms; real-time factor %.3f\nwrote %s/{log.csv,summary.json}\n",
      name.c_str(), status.c_str(), s.sim_time, s.requested_time, s.distance_m, s.path_length_m,
      s.mean_forward_velocity, s.turned_rad, s.final_yaw_rad, s.mpc_solve_ms.median,
      s.mpc_solve_ms.p95, prepared, s.mpc_failures, s.wbc_solve_ms.median, s.real_time_factor,
      out.c_str());
  if (!s.unstable.empty())
    std::fprintf(stderr, "galileo: the run stopped: %s\n", s.unstable.c_str());
  if (args.plot) {
    PlotArgs figures;
    figures.dir = out;
    if (run_plot(figures) != 0) return 2;
  }
  if (s.fell || !s.unstable.empty()) return 1;
  if (s.interrupted) return 130;
  return status == "completed" ? 0 : 1;
}

}  // namespace galileo::app
