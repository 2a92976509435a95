// `galileo mpc` scenario files (docs/mpc.md) become SimulationOptions.
#include "galileo/sim/scenario_file.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <utility>
#include <vector>

#include "galileo/core/backend.hpp"
#include "galileo/core/error.hpp"

namespace galileo::sim {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<std::string>> stance_sets(const Config& c) {
  if (!c.is_sequence() || c.size() == 0) c.fail("cycle: a list of stance sets (lists of feet)");
  std::vector<std::vector<std::string>> out;
  for (std::size_t i = 0; i < c.size(); ++i) out.push_back(c[i].as_strings());
  return out;
}

// robot: the model (relative to the scenario's folder), feet and soles.
void read_robot(const Config& robot, const fs::path& dir, SimulationOptions* out) {
  SimulationOptions& o = *out;
  const fs::path model = robot.at("model").as_string();
  o.model = (model.is_absolute() ? model : dir / model).lexically_normal().string();
  // Here, where the key's place is known; the simulation loads (and checks) it later.
  std::error_code ec;
  if (!fs::is_regular_file(o.model, ec))
    robot.at("model").fail("robot model '" + o.model + "' does not exist");
  if (const Config* f = robot.find("feet")) o.feet = f->as_strings();
  o.foot_radius = robot.get("foot_radius", 0.0);
  if (const Config* s = robot.find("soles")) o.soles = s->as_strings();
  if (o.feet.empty() && o.soles.empty()) robot.fail("robot: give feet, soles or both");
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A phase shorter than the MPC's period could never be planned (its count overflows).
void check_phase_duration(const Config& at, double duration, double rate) {
  if (!(duration > 0)) at.fail("phase_duration must be positive");
  if (duration < 1.0 / rate)
    at.fail("phase_duration " + number_text(duration) +
            " s is shorter than the MPC's period (1 / rate = " + number_text(1.0 / rate) + " s)");
}

// mpc: the horizon, the rate, the planner and the solver.
void read_mpc(const Config& mpc, SimulationOptions* out) {
  SimulationOptions& o = *out;
  o.horizon_phases = mpc.get("horizon_phases", o.horizon_phases);
  o.segments = mpc.get("segments", o.segments);
  o.degree = mpc.get("degree", o.degree);
  o.mpc_rate = mpc.get("rate", o.mpc_rate);
  o.compute_delay = mpc.get("compute_delay", o.compute_delay);
  o.prepare_ahead = mpc.get("prepare_ahead", o.prepare_ahead);
  o.solver.max_iterations = mpc.get("max_iterations", o.solver.max_iterations);
  o.solver.tolerance = mpc.get("tolerance", o.solver.tolerance);
  o.backend = mpc.get("backend", o.backend);
  // Each at its key here: the MPC's problems would otherwise refuse them at generated places.
  const auto within = [&mpc](const char* key, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      mpc.at(key).fail(std::string(key) + " must be in [" + number_text(lo) + ", " +
                       number_text(hi) + "]");
  };
  within("horizon_phases", o.horizon_phases, 1, 100);
  within("segments", o.segments, 1, 100);
  within("degree", o.degree, 1, 40);
  within("max_iterations", o.solver.max_iterations, 1, 1e9);
  if (!(o.solver.tolerance > 0)) mpc.at("tolerance").fail("tolerance must be positive");
  if (!(o.mpc_rate > 0)) mpc.at("rate").fail("rate must be positive (Hz)");
  if (const Config* d = mpc.find("dynamics")) {
    o.planner = d->as_string();
    if (o.planner != "single_rigid_body" && o.planner != "centroidal")
      d->fail("dynamics: single_rigid_body or centroidal, got '" + o.planner + "'");
  }
  if (const Config* t = mpc.find("time_limit")) {
    o.solver.time_limit_s = t->as_double();
    if (!(o.solver.time_limit_s > 0)) t->fail("time_limit must be positive (s)");
  }
  if (const Config* h = mpc.find("hessian")) {
    try {
      o.solver.hessian = hessian_strategy_from_string(h->as_string());
    } catch (const Error& e) {
      h->fail(e.what());
    }
  }
  if (const Config* d = mpc.find("derivatives")) {
    try {
      o.solver.derivatives = derivative_strategy_from_string(d->as_string());
    } catch (const Error& e) {
      d->fail(e.what());
    }
  }
  if (const Config* r = mpc.find("real_time_iteration"); r != nullptr && r->as_bool()) {
    for (const char* key : {"max_iterations", "backend_options", "usable_violation"})
      if (mpc.has(key))
        mpc.find(key)->fail(std::string("'") + key + "' is set by real_time_iteration");
    o.use_real_time_iteration();
  }
  if (const Config* b = mpc.find("backend_options")) {
    if (!b->is_map()) b->fail("backend_options: a map of the backend's options (docs/backends.md)");
    o.solver.backend_options = *b;  // checked by the backend, at their places in this file
  }
  if (const Config* v = mpc.find("usable_violation")) {
    o.usable_violation = v->as_double();
    if (!(o.usable_violation > 0)) v->fail("usable_violation must be positive");
  }
}

// commands: each from its time on, optionally with a gait change.
void read_commands(const Config& commands, SimulationOptions* out) {
  SimulationOptions& o = *out;
  if (!commands.is_sequence())
    commands.fail("commands: a list of {time, forward, lateral, yaw_rate, height, gait}");
  for (std::size_t i = 0; i < commands.size(); ++i) {
    const Config& c = commands[i];
    if (!c.is_map()) c.fail("a command is a map {time, forward, lateral, yaw_rate, height, gait}");
    SimulationOptions::CommandAt at;
    at.time = c.get("time", 0.0);
    // Each command holds from its time on: listed out of order, one would silently hide another.
    if (!(at.time >= 0)) c.at("time").fail("a command's time must not be negative");
    if (i > 0 && !(at.time > o.commands.back().time))
      (c.find("time") != nullptr ? c.at("time") : c)
          .fail("commands go by increasing time: " + number_text(at.time) + " after " +
                number_text(o.commands.back().time));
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
        check_phase_duration(*d, at.phase_duration, o.mpc_rate);
      }
    }
    o.commands.push_back(at);
  }
}

// terrain: the steps.
void read_terrain(const Config& terrain, SimulationOptions* out) {
  SimulationOptions& o = *out;
  const Config& steps = terrain.at("steps");
  if (!steps.is_sequence() || steps.size() == 0) steps.fail("steps: a list of {x, height}");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    o.steps.at.push_back({steps[i].at("x").as_double(), steps[i].at("height").as_double()});
    if (!(o.steps.at.back().height > 0))
      steps[i].at("height").fail("a step's height must be positive");
    if (i > 0 && !(o.steps.at[i].x > o.steps.at[i - 1].x))
      steps[i].at("x").fail("steps go by increasing x");
  }
  o.steps.width = terrain.get("width", o.steps.width);
  o.steps.clearance = terrain.get("clearance", o.steps.clearance);
  o.steps.margin = terrain.get("margin", o.steps.margin);
  if (!(o.steps.width > 0)) terrain.at("width").fail("width must be positive");
  if (!(o.steps.clearance >= 0)) terrain.at("clearance").fail("clearance must not be negative");
  if (!(o.steps.margin >= 0)) terrain.at("margin").fail("margin must not be negative");
}

// wbc: the whole-body controller's friction, force bound, weights and gains.
void read_wbc(const Config& wbc, SimulationOptions* out) {
  auto& c = out->wbc;
  c.friction = wbc.get("friction", c.friction);
  if (const Config* f = wbc.find("max_force")) {
    c.max_force = f->as_double();
    if (!(c.max_force > 0)) f->fail("max_force must be positive");
  }
  const std::pair<const char*, double*> gains[] = {{"w_base", &c.w_base},
                                                   {"kp_base", &c.kp_base},
                                                   {"kd_base", &c.kd_base},
                                                   {"w_orientation", &c.w_orientation},
                                                   {"kp_orientation", &c.kp_orientation},
                                                   {"kd_orientation", &c.kd_orientation},
                                                   {"w_swing", &c.w_swing},
                                                   {"kp_swing", &c.kp_swing},
                                                   {"kd_swing", &c.kd_swing},
                                                   {"w_posture", &c.w_posture},
                                                   {"kp_posture", &c.kp_posture},
                                                   {"kd_posture", &c.kd_posture},
                                                   {"w_force", &c.w_force},
                                                   {"w_regularization", &c.w_regularization}};
  for (const auto& [key, value] : gains) {
    *value = wbc.get(key, *value);
    if (!(*value >= 0)) wbc.at(key).fail(std::string(key) + " must not be negative");
  }
  if (!(c.friction > 0)) wbc.at("friction").fail("friction must be positive");
}

}  // namespace

SimulationOptions read_scenario(const std::string& path, const Config& root) {
  const fs::path dir = fs::absolute(path).parent_path();
  SimulationOptions o;
  read_robot(root.at("robot"), dir, &o);
  const Config& gait = root.at("gait");
  o.gait = stance_sets(gait.at("cycle"));
  o.phase_duration = gait.get("phase_duration", o.phase_duration);
  if (const Config* m = root.find("mpc")) read_mpc(*m, &o);
  check_phase_duration(gait.has("phase_duration") ? gait.at("phase_duration") : gait,
                       o.phase_duration, o.mpc_rate);
  o.duration = root.get("duration", o.duration);
  if (!(o.duration > 0 && o.duration <= SimulationOptions::kMaxDuration))
    root.at("duration")
        .fail("duration must be positive and at most " +
              number_text(SimulationOptions::kMaxDuration) +
              " s (the run's log is kept in memory)");
  if (const Config* cs = root.find("commands")) read_commands(*cs, &o);
  if (const Config* r = root.find("command_ramp")) {
    if (!r->is_map())
      r->fail("command_ramp: a map {forward, lateral, yaw_rate, height} of rates per second");
    auto& ramp = o.command_ramp;
    for (auto [key, rate] : {std::pair<const char*, double*>{"forward", &ramp.forward},
                             {"lateral", &ramp.lateral},
                             {"yaw_rate", &ramp.yaw_rate},
                             {"height", &ramp.height}})
      if (const Config* v = r->find(key)) {
        *rate = v->as_double();
        if (!(*rate > 0)) v->fail(std::string(key) + ": a ramp rate must be positive");
      }
  }
  if (const Config* ps = root.find("pushes")) {
    if (!ps->is_sequence()) ps->fail("pushes: a list of {time, duration, force}");
    for (std::size_t i = 0; i < ps->size(); ++i) {
      const Config& p = (*ps)[i];
      if (!p.is_map()) p.fail("a push is a map {time, duration, force}");
      SimulationOptions::Push push;
      push.time = p.at("time").as_double();
      push.duration = p.at("duration").as_double();
      const auto f = p.at("force").as_vector(3);
      push.force = Eigen::Vector3d(f[0], f[1], f[2]);
      if (!(push.duration > 0)) p.at("duration").fail("a push's duration must be positive");
      if (!(push.time >= 0)) p.at("time").fail("a push's time must not be negative");
      o.pushes.push_back(push);
    }
  }
  if (const Config* t = root.find("terrain")) read_terrain(*t, &o);
  if (const Config* p = root.find("planner")) {
    if (!p->is_map()) p->fail("planner: a map of gait-schedule keys (docs/mpc.md)");
    o.schedule = *p;
  }
  if (const Config* w = root.find("wbc")) read_wbc(*w, &o);
  return o;
}

}  // namespace galileo::sim
