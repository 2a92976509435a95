// The only translation unit that sees nlohmann/json.
#include "galileo/core/output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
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
nlohmann::ordered_json ordered_number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
}

std::string format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Writes `content` to `path` whole or throws Error with the reason (a full disk).
void write_bytes(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error("cannot write '" + path.string() + "': " + std::strerror(errno));
  out << content;
  out.flush();
  if (!out) throw Error("writing '" + path.string() + "' failed: " + std::strerror(errno));
}

std::string host_name() {
  char buf[256] = "";
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "host";
  return buf;
}

// ".NAME.partial.HOST." : the prefix of this host's staging folders for `dir`.
std::string staging_prefix(const fs::path& dir, const char* what) {
  return "." + dir.filename().string() + "." + what + "." + host_name() + ".";
}

// Removes staging folders that runs killed on this host left beside `dir` (their process
// is gone); a folder of a live process or of another host is left alone.
void remove_stale_staging(const fs::path& dir) {
  const std::string prefixes[] = {staging_prefix(dir, "partial"), staging_prefix(dir, "old")};
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    for (const std::string& prefix : prefixes) {
      if (name.rfind(prefix, 0) != 0) continue;
      char* end = nullptr;
      const long pid = std::strtol(name.c_str() + prefix.size(), &end, 10);
      if (pid <= 0 || end == nullptr || *end != '.') continue;
      if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
      std::error_code rm;
      fs::remove_all(entry.path(), rm);
    }
  }
}

// `dir`'s own name for the staging folder: this process, and a counter for runs in threads.
fs::path staging_path(const fs::path& dir, const char* what) {
  static std::atomic<int> counter{0};
  return dir.parent_path() / (staging_prefix(dir, what) + std::to_string(::getpid()) + "." +
                              std::to_string(counter.fetch_add(1)));
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& content) {
  const fs::path target(path);
  std::error_code is_dir;
  if (fs::is_directory(target, is_dir))
    throw Error("cannot write '" + path + "': it is a folder (a file name is needed)");
  const fs::path tmp =
      target.parent_path() / (target.filename().string() + ".tmp." + std::to_string(::getpid()));
  try {
    write_bytes(tmp, content);
  } catch (const Error&) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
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

OutputFolder::OutputFolder(const std::string& dir) {
  if (dir.empty()) throw Error("the output folder's name is empty");
  std::error_code ec;
  fs::path target = fs::absolute(dir, ec).lexically_normal();
  if (target.has_parent_path() && target.filename().empty()) target = target.parent_path();
  // A symbolic link to a folder: the folder it names is replaced, the link kept.
  if (fs::is_symlink(target, ec)) target = fs::weakly_canonical(target, ec);
  dir_ = target.string();
  if (fs::exists(target, ec)) {
    if (!fs::is_directory(target, ec))
      throw Error("output folder '" + dir + "' exists and is not a folder");
    if (!fs::is_empty(target, ec) && !fs::exists(target / "summary.json", ec))
      throw Error("output folder '" + dir +
                  "' exists and is not a Galileo output folder (it is not empty and has no "
                  "summary.json): name a new or empty folder, it is replaced whole");
  }
  make_output_dir(target.parent_path().string());
  remove_stale_staging(target);
  const fs::path staging = staging_path(target, "partial");
  if (!fs::create_directory(staging, ec) || ec)
    throw Error("output folder '" + dir + "' cannot be written: cannot create '" +
                staging.string() + "': " + (ec ? ec.message() : "it exists"));
  staging_ = staging.string();
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string OutputFolder::staged(const std::string& name) const {
  return (fs::path(staging_) / name).string();
}

void OutputFolder::write(const std::string& name, const std::string& content) const {
  write_bytes(staged(name), content);
}

void OutputFolder::commit() {
  if (committed_) return;
  const char* from = staging_.c_str();
  const char* to = dir_.c_str();
  // An empty folder of the same name (often made by hand) is not worth a swap.
  std::error_code ec;
  if (fs::is_directory(dir_, ec) && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
  if (::renameat2(AT_FDCWD, from, AT_FDCWD, to, RENAME_NOREPLACE) == 0) {
    committed_ = true;
    return;
  }
  const bool exists = errno == EEXIST || errno == ENOTEMPTY;
  if (exists && ::renameat2(AT_FDCWD, from, AT_FDCWD, to, RENAME_EXCHANGE) == 0) {
    committed_ = true;  // the staging path now holds the replaced run
    fs::remove_all(staging_, ec);
    return;
  }
  if (errno != EINVAL && errno != ENOSYS)
    throw Error("cannot put the outputs in place of '" + dir_ + "': " + std::strerror(errno));
  // A file system without exchange: the old folder aside, the new one in, the old one out.
  const fs::path old = staging_path(dir_, "old");
  fs::rename(dir_, old, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw Error("cannot move '" + dir_ + "' aside: " + ec.message());
  fs::rename(staging_, dir_, ec);
  if (ec) {
    std::error_code back;
    fs::rename(old, dir_, back);
    throw Error("cannot put the outputs in place of '" + dir_ + "': " + ec.message());
  }
  committed_ = true;
  fs::remove_all(old, ec);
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

std::string parameters_csv(const Problem& problem, const Trajectory& trajectory) {
  std::ostringstream out;
  out << "name,value\n";
  for (std::size_t i = 0; i < problem.parameters.size() && i < trajectory.parameters.size(); ++i)
    out << problem.parameters[i].name << ',' << format(trajectory.parameters[i]) << '\n';
  return out.str();
}

std::string costates_csv(const std::vector<PhaseCostates>& costates) {
  std::vector<std::string> names;
  for (const auto& pc : costates)
    for (const auto& n : pc.names)
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  std::ostringstream out;
  out << "phase,t,hamiltonian";
  for (const auto& n : names) out << ",lambda_" << n;
  out << '\n';
  for (std::size_t p = 0; p < costates.size(); ++p) {
    const PhaseCostates& pc = costates[p];
    std::vector<int> cols;
    for (const auto& n : names)
      cols.push_back(
          static_cast<int>(std::find(pc.names.begin(), pc.names.end(), n) - pc.names.begin()));
    for (std::size_t i = 0; i < pc.t.size(); ++i) {
      out << p << ',' << format(pc.t[i]) << ',' << format(pc.hamiltonian[i]);
      for (int k : cols)
        out << ',' << (k < static_cast<int>(pc.lambda[i].size()) ? format(pc.lambda[i][k]) : "");
      out << '\n';
    }
  }
  return out.str();
}

std::string summary_json(const SolveResult& r, const Problem& problem, const SolveOrigin& origin) {
  const SolverSummary& s = r.summary;
  nlohmann::json j;
  j["status"] = to_string(s.status);
  j["message"] = s.message;
  j["objective"] = number(s.objective);
  j["iterations"] = s.iterations;
  j["max_constraint_violation"] = number(s.max_constraint_violation);
  j["max_dense_violation"] = number(r.between_nodes.max_violation);
  if (!r.between_nodes.where.empty()) j["dense_violation_at"] = r.between_nodes.where;
  j["wall_time_s"] = s.wall_time_s;
  j["evaluation_time_s"] = s.evaluation_time_s;
  j["solver_time_s"] = s.solver_time_s;
  j["n_variables"] = s.n_variables;
  j["n_constraints"] = s.n_constraints;
  j["backend"] = s.backend;
  j["derivatives"] = to_string(r.derivatives);
  if (r.scaling.applied)
    j["scaling"] = {{"variables", {r.scaling.min_variable, r.scaling.max_variable}},
                    {"rows", {r.scaling.min_row, r.scaling.max_row}},
                    {"objective", r.scaling.objective}};
  j["problem"] = problem.name;
  if (!origin.problem_file.empty()) j["problem_file"] = origin.problem_file;
  if (!origin.overrides.empty()) j["overrides"] = origin.overrides;
  if (!origin.guess_from.empty()) j["guess_from"] = origin.guess_from;
  j["galileo_version"] = GALILEO_VERSION;
  nlohmann::json durations = nlohmann::json::array();
  for (double d : r.durations) durations.push_back(number(d));
  j["durations"] = durations;
  if (!problem.parameters.empty()) {
    nlohmann::json params = nlohmann::json::object();
    for (std::size_t i = 0; i < problem.parameters.size() && i < r.trajectory.parameters.size();
         ++i)
      params[problem.parameters[i].name] = number(r.trajectory.parameters[i]);
    j["parameters"] = params;
  }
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

void write_solve_outputs(const OutputFolder& out, const SolveResult& result, const Problem& problem,
                         const SolveOrigin& origin) {
  out.write("trajectory.csv", trajectory_csv(result.trajectory));
  out.write("trajectory_dense.csv", trajectory_csv(result.dense));
  if (!result.costates.empty()) out.write("costates.csv", costates_csv(result.costates));
  if (!problem.parameters.empty())
    out.write("parameters.csv", parameters_csv(problem, result.trajectory));
  out.write("summary.json", summary_json(result, problem, origin));
}

std::string mesh_history_json(const RefinedSolve& solve) {
  nlohmann::ordered_json passes = nlohmann::ordered_json::array();
  for (const MeshPass& p : solve.history) {
    nlohmann::ordered_json errors = nlohmann::ordered_json::array();
    for (const auto& phase : p.errors) {
      nlohmann::ordered_json e = nlohmann::ordered_json::array();
      for (double v : phase) e.push_back(ordered_number(v));
      errors.push_back(e);
    }
    passes.push_back({{"pass", p.pass},
                      {"segments", p.segments},
                      {"degrees", p.degrees},
                      {"max_error", ordered_number(p.max_error)},
                      {"status", to_string(p.summary.status)},
                      {"objective", ordered_number(p.summary.objective)},
                      {"iterations", p.summary.iterations},
                      {"n_variables", p.summary.n_variables},
                      {"errors", errors}});
  }
  nlohmann::ordered_json j;
  j["reached"] = solve.reached;
  j["message"] = solve.message;
  j["passes"] = passes;
  return j.dump(2) + "\n";
}

std::string records_json(const std::vector<JsonRecord>& records) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const auto& rec : records) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (const auto& [key, value] : rec) {
      if (const auto* d = std::get_if<double>(&value))
        o[key] = ordered_number(*d);
      else if (const auto* i = std::get_if<long long>(&value))
        o[key] = *i;
      else
        o[key] = std::get<std::string>(value);
    }
    arr.push_back(o);
  }
  return arr.dump(2) + "\n";
}

std::string plugins_json(const std::vector<PluginInfo>& plugins,
                         const std::vector<PluginRefusal>& refused,
                         const std::vector<std::string>& search_path) {
  nlohmann::ordered_json found = nlohmann::ordered_json::array();
  for (const auto& p : plugins)
    found.push_back({{"name", p.name},
                     {"kind", p.kind},
                     {"version", p.version},
                     {"path", p.path},
                     {"description", p.description}});
  nlohmann::ordered_json not_loaded = nlohmann::ordered_json::array();
  for (const auto& r : refused) not_loaded.push_back({{"path", r.path}, {"reason", r.reason}});
  nlohmann::ordered_json j;
  j["plugins"] = found;
  j["refused"] = not_loaded;
  j["search_path"] = search_path;
  return j.dump(2) + "\n";
}

}  // namespace galileo
