// The only translation unit that sees nlohmann/json.
#include "galileo/core/output.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "galileo/core/error.hpp"
#include "galileo/core/version.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;

// JSON has no NaN or infinity: those become null.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

std::string format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& content) {
  const fs::path target(path);
  const fs::path tmp =
      target.parent_path() / (target.filename().string() + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write '" + tmp.string() + "': " + std::strerror(errno));
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error("writing '" + tmp.string() + "' failed: " + std::strerror(errno));
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("cannot replace '" + path + "': " + ec.message());
  }
}

void make_output_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw Error("output folder '" + dir + "' cannot be created: " +
                (ec ? ec.message() : std::string("a file of that name exists")));
  if (::access(dir.c_str(), W_OK) != 0)
    throw Error("output folder '" + dir + "' is not writable: " + std::strerror(errno));
}

std::string trajectory_csv(const Trajectory& trajectory) {
  std::vector<std::string> states, controls;
  auto add = [](std::vector<std::string>& cols, const std::string& name) {
    if (std::find(cols.begin(), cols.end(), name) == cols.end()) cols.push_back(name);
  };
  for (const auto& ph : trajectory.phases) {
    for (const auto& n : ph.state_names) add(states, n);
    for (const auto& n : ph.control_names) add(controls, n);
  }
  std::ostringstream out;
  out << "phase,t";
  for (const auto& n : states) out << ',' << n;
  for (const auto& n : controls)
    out << ',' << (std::find(states.begin(), states.end(), n) != states.end() ? "u_" + n : n);
  out << '\n';
  for (std::size_t p = 0; p < trajectory.phases.size(); ++p) {
    const PhaseTrajectory& ph = trajectory.phases[p];
    std::vector<int> xs, us;
    for (const auto& n : states)
      xs.push_back(static_cast<int>(std::find(ph.state_names.begin(), ph.state_names.end(), n) -
                                    ph.state_names.begin()));
    for (const auto& n : controls)
      us.push_back(static_cast<int>(std::find(ph.control_names.begin(), ph.control_names.end(), n) -
                                    ph.control_names.begin()));
    for (std::size_t i = 0; i < ph.t.size(); ++i) {
      out << p << ',' << format(ph.t[i]);
      for (int k : xs)
        out << ',' << (k < static_cast<int>(ph.x[i].size()) ? format(ph.x[i][k]) : "");
      for (int k : us)
        out << ',' << (k < static_cast<int>(ph.u[i].size()) ? format(ph.u[i][k]) : "");
      out << '\n';
    }
  }
  return out.str();
}

std::string summary_json(const SolveResult& r, const Problem& problem) {
  const SolverSummary& s = r.summary;
  nlohmann::json j;
  j["status"] = to_string(s.status);
  j["message"] = s.message;
  j["objective"] = number(s.objective);
  j["iterations"] = s.iterations;
  j["max_constraint_violation"] = number(s.max_constraint_violation);
  j["wall_time_s"] = s.wall_time_s;
  j["evaluation_time_s"] = s.evaluation_time_s;
  j["solver_time_s"] = s.solver_time_s;
  j["n_variables"] = s.n_variables;
  j["n_constraints"] = s.n_constraints;
  j["backend"] = s.backend;
  j["derivatives"] = to_string(r.derivatives);
  j["problem"] = problem.name;
  j["galileo_version"] = GALILEO_VERSION;
  nlohmann::json durations = nlohmann::json::array();
  for (double d : r.durations) durations.push_back(number(d));
  j["durations"] = durations;
  nlohmann::json phases = nlohmann::json::array();
  for (std::size_t p = 0; p < problem.phases.size(); ++p) {
    const Phase& ph = problem.phases[p];
    phases.push_back({{"name", ph.name},
                      {"dynamics", ph.dynamics_name},
                      {"manifold", ph.manifold->name()},
                      {"segments", ph.segments},
                      {"degree", ph.state_degree},
                      {"control_degree", ph.effective_control_degree()},
                      {"duration", number(r.durations[p])}});
  }
  j["phases"] = phases;
  return j.dump(2) + "\n";
}

void write_solve_outputs(const std::string& dir, const SolveResult& result,
                         const Problem& problem) {
  make_output_dir(dir);
  const fs::path d(dir);
  write_file_atomically((d / "trajectory.csv").string(), trajectory_csv(result.trajectory));
  write_file_atomically((d / "trajectory_dense.csv").string(), trajectory_csv(result.dense));
  // The summary last: its presence says the run's outputs are complete.
  write_file_atomically((d / "summary.json").string(), summary_json(result, problem));
}

std::string records_json(const std::vector<JsonRecord>& records) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const auto& rec : records) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (const auto& [key, value] : rec) {
      if (const auto* d = std::get_if<double>(&value))
        o[key] = std::isfinite(*d) ? nlohmann::ordered_json(*d) : nlohmann::ordered_json();
      else if (const auto* i = std::get_if<long long>(&value))
        o[key] = *i;
      else
        o[key] = std::get<std::string>(value);
    }
    arr.push_back(o);
  }
  return arr.dump(2) + "\n";
}

std::string plugins_json(const std::vector<PluginInfo>& plugins) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& p : plugins)
    arr.push_back({{"name", p.name},
                   {"kind", p.kind},
                   {"version", p.version},
                   {"path", p.path},
                   {"description", p.description}});
  return arr.dump(2) + "\n";
}

}  // namespace galileo
