// What a run applies to a problem file from outside it: command-line overrides of its keys
// (`galileo solve --set`) and a guess from an earlier run's outputs (`--guess`, `guess: {from}`).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "galileo/core/constants.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/problem_file.hpp"

namespace galileo {

namespace fs = std::filesystem;

void apply_overrides(const Config& root, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    const std::size_t eq = o.find('=');
    const std::string name = "--set '" + o + "'";
    if (eq == std::string::npos || eq == 0)
      throw Error(name + ": expected KEY=VALUE, e.g. phases[0].segments=40");
    // The value is YAML: a number, a word, [1, 2] or {type: ipopt, tol: 1e-9}.
    const Config value = Config::from_yaml_string(o.substr(eq + 1), name);
    try {
      Config(root).set_path(o.substr(0, eq), value);
    } catch (const Error& e) {
      throw Error(name + ": " + e.what());
    }
  }
}

ProblemFile load_problem_file(const std::string& path, PluginHost& host,
                              const std::vector<std::string>& overrides) {
  const Config root = Config::from_yaml_file(path);
  apply_overrides(root, overrides);
  ProblemFile pf = load_problem(root, host, fs::path(path).parent_path().string());
  pf.path = path;
  pf.overrides = overrides;
  return pf;
}

namespace {

// "(a, b, c)", for messages.
std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return "(" + out + ")";
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// A run's trajectory: the dense one when there, else the collocation points'.
struct RunTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

RunTable read_run(const std::string& dir) {
  RunTable t;
  for (const char* name : {"trajectory_dense.csv", "trajectory.csv"}) {
    t.file = (fs::path(dir) / name).string();
    if (fs::exists(t.file)) break;
  }
  std::ifstream in(t.file);
  if (!in)
    throw Error("'" + dir + "' has no trajectory_dense.csv or trajectory.csv to start from " +
                "(the --out folder of an earlier galileo solve)");
  std::string line;
  if (!std::getline(in, line) || (t.header = split(line)).size() < 2 || t.header[0] != "phase" ||
      t.header[1] != "t")
    throw Error("'" + t.file + "' is not a galileo trajectory (its header is not phase,t,...)");
  while (std::getline(in, line))
    if (!line.empty()) t.rows.push_back(split(line));
  return t;
}

double cell_number(const RunTable& t, std::size_t row, std::size_t col) {
  const std::string& s = col < t.rows[row].size() ? t.rows[row][col] : std::string();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
    throw Error("'" + t.file + "' line " + std::to_string(row + 2) + ", column '" + t.header[col] +
                "': expected a finite number, got '" + s + "'");
  return v;
}

// The parameters of an earlier run, by name, from its parameters.csv (name,value rows); NaN
// for a parameter it did not have.
std::vector<double> run_parameters(const std::string& dir, const Problem& problem) {
  const std::string file = (fs::path(dir) / "parameters.csv").string();
  std::vector<double> out(problem.parameters.size(), kNaN);
  std::ifstream in(file);
  if (!in) return out;
  std::string line;
  if (!std::getline(in, line) || line != "name,value")
    throw Error("'" + file + "' is not a galileo parameter table (its header is not name,value)");
  for (int row = 2; std::getline(in, line); ++row) {
    const std::vector<std::string> cells = split(line);
    if (cells.empty()) continue;
    char* end = nullptr;
    const double v = cells.size() == 2 ? std::strtod(cells[1].c_str(), &end) : kNaN;
    if (cells.size() != 2 || end != cells[1].c_str() + cells[1].size() || !std::isfinite(v))
      throw Error("'" + file + "' line " + std::to_string(row) +
                  ": expected name,value with a finite value, got '" + line + "'");
    for (std::size_t i = 0; i < problem.parameters.size(); ++i)
      if (problem.parameters[i].name == cells[0]) out[i] = v;
  }
  return out;
}

}  // namespace

void guess_from_trajectory(Problem& problem, const Trajectory& run) {
  if (run.phases.size() < problem.phases.size())
    throw Error("the earlier run has " + std::to_string(run.phases.size()) +
                " phases, this problem " + std::to_string(problem.phases.size()));
  for (std::size_t p = 0; p < problem.phases.size(); ++p) {
    Phase& ph = problem.phases[p];
    const PhaseTrajectory& tr = run.phases[p];
    const std::string label = "phase " + std::to_string(p) + " ('" + ph.name + "')";
    // Another problem's run (a Python Result handed as the guess): its columns by name, as a
    // run's folder is read, and never rows of another length.
    for (const auto& [kind, run_names, names] :
         {std::tuple{"states", &tr.state_names, ph.dynamics->state_names()},
          std::tuple{"controls", &tr.control_names, ph.dynamics->control_names()}})
      if (!run_names->empty() && *run_names != names)
        throw Error("the earlier run's " + label + " has the " + kind + " " + join(*run_names) +
                    ", this problem's " + join(names));
    const std::size_t nx = static_cast<std::size_t>(ph.dynamics->nx());
    const std::size_t nu = static_cast<std::size_t>(ph.dynamics->nu());
    for (std::size_t i = 0; i < tr.t.size(); ++i)
      if (i >= tr.x.size() || i >= tr.u.size() || tr.x[i].size() != nx || tr.u[i].size() != nu)
        throw Error("the earlier run's " + label + " has points of another size than its " +
                    std::to_string(nx) + " states and " + std::to_string(nu) + " controls");
    if (tr.t.size() < 2 || !(tr.t.back() > tr.t.front()))
      throw Error("the earlier run has no trajectory of phase " + std::to_string(p) + " ('" +
                  ph.name + "')");
    const double t0 = tr.t.front(), tf = tr.t.back();
    PhaseGuess g;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      const double s = (tr.t[i] - t0) / (tf - t0);
      if (!g.s.empty() && s <= g.s.back()) continue;  // a repeated time (a segment's end)
      g.s.push_back(std::min(1.0, s));
      g.x.push_back(tr.x[i]);
      g.u.push_back(tr.u[i]);
    }
    ph.guess = std::move(g);
    if (ph.duration.free)
      ph.duration.value =
          std::clamp(tf - t0, std::max(ph.duration.lower, 1e-12), ph.duration.upper);
  }
  for (std::size_t i = 0; i < problem.parameters.size() && i < run.parameters.size(); ++i) {
    StaticParameter& sp = problem.parameters[i];
    if (std::isfinite(run.parameters[i]))
      sp.guess = std::clamp(run.parameters[i], sp.lower, sp.upper);
  }
}

void guess_from_run(Problem& problem, const std::string& dir) {
  const RunTable t = read_run(dir);
  auto column = [&](const std::string& name, std::size_t from) -> std::size_t {
    const auto it = std::find(t.header.begin() + static_cast<long>(from), t.header.end(), name);
    return it == t.header.end() ? std::string::npos
                                : static_cast<std::size_t>(it - t.header.begin());
  };
  // The run's rows of each phase, in this problem's state and control order.
  Trajectory run;
  for (std::size_t p = 0; p < problem.phases.size(); ++p) {
    const Phase& ph = problem.phases[p];
    const std::string label = "phase " + std::to_string(p) + " ('" + ph.name + "')";
    PhaseTrajectory tr;
    tr.state_names = ph.dynamics->state_names();
    tr.control_names = ph.dynamics->control_names();
    std::vector<std::size_t> xs, us;
    for (const std::string& n : tr.state_names) xs.push_back(column(n, 2));
    const std::size_t first_control = 2 + xs.size();
    for (const std::string& n : tr.control_names) {
      const std::size_t prefixed = column("u_" + n, 2);
      us.push_back(prefixed != std::string::npos ? prefixed : column(n, first_control));
    }
    for (std::size_t k = 0; k < xs.size(); ++k)
      if (xs[k] == std::string::npos)
        throw Error("'" + t.file + "' has no column '" + tr.state_names[k] + "' for " + label);
    for (std::size_t k = 0; k < us.size(); ++k)
      if (us[k] == std::string::npos)
        throw Error("'" + t.file + "' has no column '" + tr.control_names[k] + "' for " + label);
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      if (t.rows[r].empty() || t.rows[r][0] != std::to_string(p)) continue;
      tr.t.push_back(cell_number(t, r, 1));
      std::vector<double> x, u;
      for (std::size_t c : xs) x.push_back(cell_number(t, r, c));
      for (std::size_t c : us) u.push_back(cell_number(t, r, c));
      tr.x.push_back(std::move(x));
      tr.u.push_back(std::move(u));
    }
    if (tr.t.size() < 2)
      throw Error("'" + t.file + "' has no trajectory of " + label +
                  ": the earlier run solved another problem?");
    run.phases.push_back(std::move(tr));
  }
  if (!problem.parameters.empty()) run.parameters = run_parameters(dir, problem);
  try {
    guess_from_trajectory(problem, run);
  } catch (const Error& e) {
    throw Error("'" + t.file + "': " + e.what());
  }
}

}  // namespace galileo
