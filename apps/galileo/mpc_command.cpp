// `galileo mpc SCENARIO.yaml`: a scenario file (docs/mpc.md) becomes a LeggedSimulation.
#include "mpc_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"
#include "legged_simulation.hpp"
#include "plot_command.hpp"

namespace galileo::app {
namespace {

namespace fs = std::filesystem;
using mpc::SimulationOptions;
using mpc::SimulationSummary;

std::vector<std::vector<std::string>> stance_sets(const Config& c) {
  if (!c.is_sequence() || c.size() == 0) c.fail("cycle: a list of stance sets (lists of feet)");
  std::vector<std::vector<std::string>> out;
  for (std::size_t i = 0; i < c.size(); ++i) out.push_back(c[i].as_strings());
  return out;
}

// The scenario's options; its `planner` keys are checked when the MPC first writes its
// problem, the rest by the caller's root.check_all_used() after that.
SimulationOptions read_scenario(const std::string& path, const Config& root) {
  const fs::path dir = fs::absolute(path).parent_path();
  SimulationOptions o;
  const Config& robot = root.at("robot");
  const fs::path model = robot.at("model").as_string();
  o.model = (model.is_absolute() ? model : dir / model).lexically_normal().string();
  if (const Config* f = robot.find("feet")) o.feet = f->as_strings();
  o.foot_radius = robot.get("foot_radius", 0.0);
  if (const Config* s = robot.find("soles")) o.soles = s->as_strings();
  if (o.feet.empty() && o.soles.empty()) robot.fail("robot: give feet, soles or both");
  const Config& gait = root.at("gait");
  o.gait = stance_sets(gait.at("cycle"));
  o.phase_duration = gait.get("phase_duration", o.phase_duration);
  if (!(o.phase_duration > 0)) gait.at("phase_duration").fail("phase_duration must be positive");
  if (const Config* m = root.find("mpc")) {
    o.horizon_phases = m->get("horizon_phases", o.horizon_phases);
    o.segments = m->get("segments", o.segments);
    o.degree = m->get("degree", o.degree);
    o.mpc_rate = m->get("rate", o.mpc_rate);
    o.compute_delay = m->get("compute_delay", o.compute_delay);
    o.solver.max_iterations = m->get("max_iterations", o.solver.max_iterations);
    o.solver.tolerance = m->get("tolerance", o.solver.tolerance);
    o.backend = m->get("backend", o.backend);
    if (const Config* t = m->find("time_limit")) o.solver.time_limit_s = t->as_double();
    if (const Config* h = m->find("hessian")) {
      try {
        o.solver.hessian = hessian_strategy_from_string(h->as_string());
      } catch (const Error& e) {
        h->fail(e.what());
      }
    }
    if (!(o.mpc_rate > 0)) m->at("rate").fail("rate must be positive (Hz)");
  }
  o.duration = root.get("duration", o.duration);
  if (!(o.duration > 0)) root.at("duration").fail("duration must be positive");
  if (const Config* cs = root.find("commands")) {
    for (std::size_t i = 0; i < cs->size(); ++i) {
      const Config& c = (*cs)[i];
      SimulationOptions::CommandAt at;
      at.time = c.get("time", 0.0);
      at.command.forward = c.get("forward", 0.0);
      at.command.lateral = c.get("lateral", 0.0);
      at.command.yaw_rate = c.get("yaw_rate", 0.0);
      if (const Config* h = c.find("height")) at.command.height = h->as_double();
      if (const Config* g = c.find("gait")) {
        at.gait = stance_sets(g->at("cycle"));
        for (std::size_t k = 0; k < at.gait.size(); ++k)
          for (const std::string& name : at.gait[k])
            if (std::find(o.feet.begin(), o.feet.end(), name) == o.feet.end() &&
                std::find(o.soles.begin(), o.soles.end(), name) == o.soles.end())
              g->at("cycle")[k].fail("'" + name + "' is not one of the robot's feet or soles");
        if (const Config* d = g->find("phase_duration")) {
          at.phase_duration = d->as_double();
          if (!(at.phase_duration > 0)) d->fail("phase_duration must be positive");
        }
      }
      o.commands.push_back(at);
    }
  }
  if (const Config* ps = root.find("pushes")) {
    for (std::size_t i = 0; i < ps->size(); ++i) {
      const Config& p = (*ps)[i];
      SimulationOptions::Push push;
      push.time = p.at("time").as_double();
      push.duration = p.at("duration").as_double();
      const auto f = p.at("force").as_vector(3);
      push.force = Eigen::Vector3d(f[0], f[1], f[2]);
      if (!(push.duration > 0)) p.at("duration").fail("a push's duration must be positive");
      o.pushes.push_back(push);
    }
  }
  if (const Config* t = root.find("terrain")) {
    const Config& steps = t->at("steps");
    if (!steps.is_sequence() || steps.size() == 0) steps.fail("steps: a list of {x, height}");
    for (std::size_t i = 0; i < steps.size(); ++i) {
      o.steps.at.push_back({steps[i].at("x").as_double(), steps[i].at("height").as_double()});
      if (!(o.steps.at.back().height > 0)) steps[i].at("height").fail("a step's height must be positive");
      if (i > 0 && !(o.steps.at[i].x > o.steps.at[i - 1].x))
        steps[i].at("x").fail("steps go by increasing x");
    }
    o.steps.width = t->get("width", o.steps.width);
    o.steps.clearance = t->get("clearance", o.steps.clearance);
    o.steps.margin = t->get("margin", o.steps.margin);
    if (!(o.steps.width > 0)) t->at("width").fail("width must be positive");
    if (!(o.steps.clearance >= 0)) t->at("clearance").fail("clearance must not be negative");
    if (!(o.steps.margin >= 0)) t->at("margin").fail("margin must not be negative");
  }
  if (const Config* p = root.find("planner")) {
    if (!p->is_map()) p->fail("planner: a map of gait-schedule keys (docs/mpc.md)");
    o.schedule = *p;
  }
  if (const Config* w = root.find("wbc")) {
    auto& c = o.wbc;
    c.friction = w->get("friction", c.friction);
    if (const Config* f = w->find("max_force")) {
      c.max_force = f->as_double();
      if (!(c.max_force > 0)) f->fail("max_force must be positive");
    }
    const std::pair<const char*, double*> gains[] = {
        {"w_base", &c.w_base}, {"kp_base", &c.kp_base}, {"kd_base", &c.kd_base},
        {"w_orientation", &c.w_orientation}, {"kp_orientation", &c.kp_orientation},
        {"kd_orientation", &c.kd_orientation}, {"w_swing", &c.w_swing}, {"kp_swing", &c.kp_swing},
        {"kd_swing", &c.kd_swing}, {"w_posture", &c.w_posture}, {"kp_posture", &c.kp_posture},
        {"kd_posture", &c.kd_posture}, {"w_force", &c.w_force}, {"w_regularization", &c.w_regularization}};
    for (const auto& [key, value] : gains) {
      *value = w->get(key, *value);
      if (!(*value >= 0)) w->at(key).fail(std::string(key) + " must not be negative");
    }
    if (!(c.friction > 0)) w->at("friction").fail("friction must be positive");
  }
  return o;
}

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string distribution(const mpc::Distribution& d) {
  return "{\"median\": " + number(d.median) + ", \"p95\": " + number(d.p95) + ", \"max\": " + number(d.max) + "}";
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
    list += std::string(list.empty() ? "" : ", ") + "{\"x\": " + number(st.x) + ", \"height\": " + number(st.height) + "}";
  return "{\"steps\": [" + list + "], \"width\": " + number(steps.width) + ", \"clearance\": " +
         number(steps.clearance) + ", \"margin\": " + number(steps.margin) + "}";
}

std::string summary_json(const std::string& scenario, const std::string& scenario_file,
                         const SimulationOptions& o, const SimulationSummary& s) {
  return "{\n  \"scenario\": " + quoted(scenario) + ",\n  \"scenario_file\": " + quoted(scenario_file) +
         ",\n  \"model\": " + quoted(o.model) + ",\n  \"terrain\": " + terrain_json(o.steps) +
         ",\n  \"backend\": " + quoted(o.backend) +
         ",\n  \"mpc_iterations\": " + std::to_string(s.mpc_iterations) +
         ",\n  \"fell\": " + (s.fell ? "true" : "false") +
         ",\n  \"sim_time_s\": " + number(s.sim_time) + ",\n  \"distance_m\": " + number(s.distance_m) +
         ",\n  \"mean_forward_velocity\": " + number(s.mean_forward_velocity) +
         ",\n  \"mpc_solve_ms\": " + distribution(s.mpc_solve_ms) +
         ",\n  \"wbc_solve_ms\": " + distribution(s.wbc_solve_ms) +
         ",\n  \"mpc_updates\": " + std::to_string(s.mpc_updates) +
         ",\n  \"mpc_failures\": " + std::to_string(s.mpc_failures) +
         ",\n  \"wbc_failures\": " + std::to_string(s.wbc_failures) +
         ",\n  \"wbc_torque_limits_relaxed\": " + std::to_string(s.wbc_relaxed) +
         ",\n  \"real_time_factor\": " + number(s.real_time_factor) +
         ",\n  \"min_base_height_m\": " + number(s.min_base_height) +
         ",\n  \"max_tilt_rad\": " + number(s.max_tilt) + "\n}\n";
}

}  // namespace

int run_mpc(const MpcArgs& args) {
  const Config root = Config::from_yaml_file(args.scenario);
  SimulationOptions o = read_scenario(args.scenario, root);
  if (args.duration > 0) o.duration = args.duration;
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
  mpc::LeggedSimulation sim(host, o);
  root.check_all_used();
  make_output_dir(out);
  std::string log;
  const SimulationSummary s = sim.run(
      [&](const std::string& line) {
        if (!args.quiet) {
          std::printf("\r%s", line.c_str());
          std::fflush(stdout);
        }
      },
      &log);
  if (!args.quiet) std::printf("\n");
  write_file_atomically((fs::path(out) / "log.csv").string(), log);
  const std::string scenario_file = fs::absolute(args.scenario).lexically_normal().string();
  write_file_atomically((fs::path(out) / "summary.json").string(), summary_json(name, scenario_file, o, s));
  std::printf("%s: %s after %.2f s, %.3f m at %.3f m/s forward; MPC median %.1f ms (p95 %.1f), "
              "%d failures; WBC median %.3f ms; real-time factor %.3f\nwrote %s/{log.csv,summary.json}\n",
              name.c_str(), s.fell ? "fell" : "standing", s.sim_time, s.distance_m,
              s.mean_forward_velocity, s.mpc_solve_ms.median, s.mpc_solve_ms.p95, s.mpc_failures,
              s.wbc_solve_ms.median, s.real_time_factor, out.c_str());
  if (args.plot) {
    PlotArgs figures;
    figures.dir = out;
    if (run_plot(figures) != 0) return 2;
  }
  return s.fell ? 1 : 0;
}

}  // namespace galileo::app
