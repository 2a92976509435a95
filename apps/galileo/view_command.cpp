// `galileo view DIR`: the run's model posed by its log, as JSON in one HTML file with
// three.js inlined. The only translation unit of the app that sees nlohmann/json.
#include "view_command.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"
#include "galileo/sim/legged_simulation.hpp"
#include "share_dir.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The viewer's page and the three.js files the build copied beside it.
struct Assets {
  std::string page, three, orbit_controls;
};

Assets load_assets() {
  const fs::path dir = share_dir() / "viewer";
  const fs::path three = dir / "three.module.min.js", controls = dir / "OrbitControls.js";
  if (!fs::exists(three) || !fs::exists(controls))
    throw Error("three.js is missing: '" + three.string() +
                "' not found. scripts/setup installs it with npm into the build folder (npm/, from "
                "apps/galileo/view/package.json) and the build copies it here; after `npm install "
                "--prefix BUILD/npm` rebuild");
  return {read_text(dir / "viewer.html"), read_text(three), read_text(controls)};
}

// Steppable regions (a terrain's `regions`: vertices and height) as the viewer draws them.
json regions_json(const Config& regions) {
  json out = json::array();
  for (std::size_t i = 0; i < regions.size(); ++i) {
    json vertices = json::array();
    const Config& vs = regions[i].at("vertices");
    for (std::size_t k = 0; k < vs.size(); ++k) {
      const std::vector<double> v = vs[k].as_vector(2);
      vertices.push_back({v[0], v[1]});
    }
    out.push_back({{"vertices", vertices}, {"height", regions[i].get("height", 0.0)}});
  }
  return out;
}

// What summary.json records of the run's world.
struct RunRecord {
  std::string scenario, model;
  sim::SimulationOptions::Steps steps;  ///< an mpc run's steps (MuJoCo geoms and regions)
  json regions = json::array();         ///< the steppable regions between steps, or a solve's
  json summary;
};

RunRecord read_summary(const fs::path& path) {
  if (!fs::exists(path))
    throw Error("'" + path.string() + "' is missing: galileo mpc writes it with log.csv");
  RunRecord r;
  try {
    r.summary = json::parse(read_text(path));
  } catch (const json::parse_error& e) {
    throw Error("'" + path.string() + "' is not JSON: " + e.what());
  }
  if (!r.summary.is_object() || !r.summary.contains("model") || !r.summary["model"].is_string())
    throw Error("'" + path.string() +
                "' names no robot model (\"model\"): written by an older galileo? Rerun "
                "galileo mpc");
  r.model = r.summary["model"].get<std::string>();
  r.scenario = r.summary.value("scenario", std::string("replay"));
  const json& terrain = r.summary.contains("terrain") ? r.summary["terrain"] : json();
  if (terrain.is_object()) {
    try {
      for (const json& s : terrain.at("steps"))
        r.steps.at.push_back({s.at("x").get<double>(), s.at("height").get<double>()});
      r.steps.width = terrain.at("width").get<double>();
      r.steps.clearance = terrain.at("clearance").get<double>();
      r.steps.margin = terrain.at("margin").get<double>();
    } catch (const json::exception& e) {
      throw Error("'" + path.string() + "': terrain: " + e.what());
    }
  }
  if (!r.steps.at.empty()) {  // the regions the MPC got, from the same function
    const Config world = sim::steps_terrain(r.steps);
    r.regions = regions_json(world.at("regions"));
  }
  return r;
}

// log.csv as text fields, checked against its header.
struct Log {
  std::string path;
  std::string hint = "not a log of this model (rerun galileo mpc)";  ///< for a missing column
  std::map<std::string, int> column;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  int find(const std::string& name) const {
    const auto it = column.find(name);
    return it == column.end() ? -1 : it->second;
  }
  int at(const std::string& name) const {
    const int c = find(name);
    if (c < 0) throw Error(path + ": no column '" + name + "': " + hint);
    return c;
  }
  double number(std::size_t row, int col) const {
    const std::string& text = rows[row][col];
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0')
      throw Error(path + ":" + std::to_string(row + 2) + ": column '" + header[col] +
                  "': expected a number, got '" + text + "'");
    return v;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

Log read_log(const fs::path& path) {
  Log log;
  log.path = path.string();
  std::istringstream in(read_text(path));
  std::string line;
  if (!std::getline(in, line) || line.empty())
    throw Error(log.path + ": empty, expected a header line");
  log.header = split(line);
  for (std::size_t k = 0; k < log.header.size(); ++k)
    log.column[log.header[k]] = static_cast<int>(k);
  for (int n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    log.rows.push_back(split(line));
    if (log.rows.back().size() != log.header.size())
      throw Error(log.path + ":" + std::to_string(n) + ": " +
                  std::to_string(log.rows.back().size()) + " fields, the header has " +
                  std::to_string(log.header.size()));
  }
  if (log.rows.empty()) throw Error(log.path + ": no rows after the header");
  return log;
}

double rounded(double v, double unit) {
  return std::isfinite(v) ? std::round(v / unit) * unit : 0.0;
}

constexpr double kLength = 1e-4;  // m: poses are kept to 0.1 mm
constexpr double kUnit = 1e-4;    // quaternions
constexpr double kForce = 0.1;    // N

const char* geom_type(int type) {
  switch (type) {
    case mjGEOM_PLANE:
      return "plane";
    case mjGEOM_SPHERE:
      return "sphere";
    case mjGEOM_CAPSULE:
      return "capsule";
    case mjGEOM_ELLIPSOID:
      return "ellipsoid";
    case mjGEOM_CYLINDER:
      return "cylinder";
    case mjGEOM_BOX:
      return "box";
    default:
      return nullptr;
  }
}

json vec(const double* v, int n, double unit) {
  json a = json::array();
  for (int i = 0; i < n; ++i) a.push_back(rounded(v[i], unit));
  return a;
}

// The bodies that move (not welded to the world), in model order.
std::vector<int> moving_bodies(const mjModel* m) {
  std::vector<int> out;
  for (int b = 1; b < m->nbody; ++b)
    if (m->body_weldid[b] != 0) out.push_back(b);
  return out;
}

// Each visible geom (groups 0-2, as MuJoCo's viewer shows by default) with its colour, in
// its moving body's frame, or in the world for the floor and the steps (d holds frame 0).
json geoms_json(const mjModel* m, const mjData* d, const std::vector<int>& bodies, int* skipped) {
  std::map<int, int> slot;
  for (std::size_t k = 0; k < bodies.size(); ++k) slot[bodies[k]] = static_cast<int>(k);
  json out = json::array();
  for (int g = 0; g < m->ngeom; ++g) {
    const float* rgba =
        m->geom_matid[g] >= 0 ? m->mat_rgba + 4 * m->geom_matid[g] : m->geom_rgba + 4 * g;
    if (m->geom_group[g] > 2 || rgba[3] <= 0) continue;
    const char* type = geom_type(m->geom_type[g]);
    if (type == nullptr) {
      ++*skipped;
      continue;
    }
    json j = {{"type", type}, {"size", vec(m->geom_size + 3 * g, 3, kLength)}};
    j["rgba"] = {rgba[0], rgba[1], rgba[2], rgba[3]};
    const auto it = slot.find(m->geom_bodyid[g]);
    if (it != slot.end()) {
      j["body"] = it->second;
      j["pos"] = vec(m->geom_pos + 3 * g, 3, kLength);
      j["quat"] = vec(m->geom_quat + 4 * g, 4, kUnit);
    } else {
      double q[4];
      mju_mat2Quat(q, d->geom_xmat + 9 * g);
      j["body"] = -1;
      j["pos"] = vec(d->geom_xpos + 3 * g, 3, kLength);
      j["quat"] = vec(q, 4, kUnit);
    }
    out.push_back(j);
  }
  return out;
}

// The contacts named by the log's plan_<foot>_fx columns, in order.
std::vector<std::string> feet_of(const Log& log) {
  std::vector<std::string> feet;
  for (const std::string& h : log.header)
    if (h.size() > 8 && h.compare(0, 5, "plan_") == 0 && h.compare(h.size() - 3, 3, "_fx") == 0)
      feet.push_back(h.substr(5, h.size() - 8));
  return feet;
}

// Rows about `rate` Hz apart, the first and the last among them.
std::vector<std::size_t> frames_of(const Log& log, double rate) {
  const int t = log.at("t");
  std::vector<std::size_t> out;
  double next = -kInfinity;
  for (std::size_t r = 0; r < log.rows.size(); ++r) {
    const double time = log.number(r, t);
    if (time + 1e-9 < next && r + 1 < log.rows.size()) continue;
    out.push_back(r);
    next = time + 1.0 / rate;
  }
  return out;
}

// Columns of qpos: the free base, then one per hinge or slide joint, q_<joint name>.
std::vector<std::pair<int, int>> qpos_columns(const mjModel* m, const Log& log) {
  if (m->njnt < 1 || m->jnt_type[0] != mjJNT_FREE)
    throw Error("the model's first joint must be its free base");
  std::vector<std::pair<int, int>> out;  // (qpos index, log column)
  const char* base[] = {"base_x", "base_y", "base_z", "qw", "qx", "qy", "qz"};
  for (int k = 0; k < 7; ++k) out.emplace_back(m->jnt_qposadr[0] + k, log.at(base[k]));
  for (int j = 1; j < m->njnt; ++j) {
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)
      throw Error("joint '" + std::string(name ? name : std::to_string(j)) +
                  "': the replay poses hinge and slide joints only");
    out.emplace_back(m->jnt_qposadr[j],
                     log.at("q_" + std::string(name ? name : std::to_string(j))));
  }
  return out;
}

// Numbers of the given columns at one row, rounded, appended to a flat array.
void append(const Log& log, std::size_t row, const std::vector<int>& cols, double unit, json* out) {
  for (int c : cols) out->push_back(rounded(log.number(row, c), unit));
}

std::vector<int> xyz_columns(const Log& log, const std::vector<std::string>& names,
                             const std::string& prefix, const std::string& x, const std::string& y,
                             const std::string& z) {
  std::vector<int> out;
  for (const std::string& n : names)
    for (const std::string& axis : {x, y, z}) out.push_back(log.at(prefix + n + axis));
  return out;
}

bool has_columns(const Log& log, const std::vector<std::string>& names) {
  for (const std::string& n : names)
    if (log.find(n) < 0) return false;
  return true;
}

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

json replay_json(const RunRecord& run, const Log& log, double rate, int* skipped_geoms) {
  std::unique_ptr<mjModel, MjModelDeleter> model(sim::load_model(run.model, run.steps));
  const mjModel* m = model.get();
  std::unique_ptr<mjData, MjDataDeleter> data(mj_makeData(m));
  mjData* d = data.get();
  const auto qpos = qpos_columns(m, log);
  const std::vector<std::size_t> frames = frames_of(log, rate);
  const std::vector<int> bodies = moving_bodies(m);
  const std::vector<std::string> feet = feet_of(log);
  json j;
  j["title"] = run.scenario;
  j["model"] = run.model;
  j["summary"] = run.summary;
  double mass = 0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  j["mass"] = mass;
  j["gravity"] = std::fabs(m->opt.gravity[2]);
  j["feet"] = feet;
  j["regions"] = run.regions;
  json times = json::array(), poses = json::array(), feet_at = json::array(),
       forces = json::array();
  json stance = json::array(), contact = json::array(), plan_feet = json::array(),
       plan_base = json::array();
  // A solve's log has no measured feet: they are where its joint angles put their sites.
  const bool measured = feet.empty() || log.find(feet.front() + "_x") >= 0;
  const std::vector<int> foot_cols =
      measured ? xyz_columns(log, feet, "", "_x", "_y", "_z") : std::vector<int>{};
  std::vector<int> foot_sites;
  for (const std::string& f : measured ? std::vector<std::string>{} : feet) {
    foot_sites.push_back(mj_name2id(m, mjOBJ_SITE, f.c_str()));
    if (foot_sites.back() < 0)
      throw Error("robot model '" + run.model + "' has no site '" + f + "'");
  }
  const std::vector<int> force_cols = xyz_columns(log, feet, "plan_", "_fx", "_fy", "_fz");
  const bool plan = has_columns(log, {"plan_base_x", "plan_base_y", "plan_base_z"});
  const std::vector<int> plan_cols =
      plan ? xyz_columns(log, feet, "plan_", "_x", "_y", "_z") : std::vector<int>{};
  const std::vector<int> base_cols =
      plan ? xyz_columns(log, {"base"}, "plan_", "_x", "_y", "_z") : std::vector<int>{};
  const int stance_col = log.find("stance"), contact_col = log.find("contact"), t_col = log.at("t");
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const std::size_t r = frames[f];
    for (const auto& [q, c] : qpos) d->qpos[q] = log.number(r, c);
    mj_kinematics(m, d);
    if (f == 0) j["geoms"] = geoms_json(m, d, bodies, skipped_geoms);
    json pose = json::array();
    for (int b : bodies) {
      for (int k = 0; k < 3; ++k) pose.push_back(rounded(d->xpos[3 * b + k], kLength));
      for (int k = 0; k < 4; ++k) pose.push_back(rounded(d->xquat[4 * b + k], kUnit));
    }
    times.push_back(log.number(r, t_col));
    poses.push_back(pose);
    json p = json::array(), fz = json::array();
    append(log, r, foot_cols, kLength, &p);
    for (int site : foot_sites)
      for (int k = 0; k < 3; ++k) p.push_back(rounded(d->site_xpos[3 * site + k], kLength));
    append(log, r, force_cols, kForce, &fz);
    feet_at.push_back(p);
    forces.push_back(fz);
    stance.push_back(stance_col >= 0 ? log.rows[r][stance_col] : std::string());
    contact.push_back(contact_col >= 0 ? log.rows[r][contact_col] : std::string());
    if (plan) {
      json pf = json::array(), pb = json::array();
      append(log, r, plan_cols, kLength, &pf);
      append(log, r, base_cols, kLength, &pb);
      plan_feet.push_back(pf);
      plan_base.push_back(pb);
    } else if (!measured) {  // a solve: its feet are the plan's, coloured by the schedule
      plan_feet.push_back(p);
      plan_base.push_back(vec(d->qpos, 3, kLength));
    }
  }
  j["t"] = times;
  j["poses"] = poses;
  j["feet_pos"] = feet_at;
  j["forces"] = forces;
  j["stance"] = stance;
  j["contact"] = contact;
  j["plan"] = plan || !measured ? json{{"feet", plan_feet}, {"base", plan_base}} : json();
  j["kind"] = measured ? "mpc" : "solve";
  return j;
}

// ---- a galileo solve --out folder, replayed like a run ----

// The robot model a problem file's legged dynamics names (the gait schedule's or the first
// phase's `dynamics: {model: ...}`, relative to the file) and its terrain's regions.
RunRecord solve_record(const fs::path& summary_path) {
  RunRecord run;
  try {
    run.summary = json::parse(read_text(summary_path));
  } catch (const json::parse_error& e) {
    throw Error("'" + summary_path.string() + "' is not JSON: " + e.what());
  }
  if (!run.summary.is_object() || !run.summary.contains("problem_file") ||
      !run.summary["problem_file"].is_string())
    throw Error("'" + summary_path.string() +
                "' names no problem file (\"problem_file\"): written by an older galileo? Rerun "
                "galileo solve");
  const std::string file = run.summary["problem_file"].get<std::string>();
  run.scenario = run.summary.value("problem", std::string("solve"));
  if (!fs::exists(file))
    throw Error("'" + file +
                "', the problem file this solve read, is gone: galileo view finds "
                "the robot there");
  const Config root = Config::from_yaml_file(file);
  const Config* schedule = root.find("schedule");
  const Config* dynamics =
      schedule != nullptr && schedule->is_map() ? schedule->find("dynamics") : nullptr;
  const Config* phases = root.find("phases");
  if (dynamics == nullptr && phases != nullptr && phases->is_sequence() && phases->size() > 0 &&
      (*phases)[0].is_map())
    dynamics = (*phases)[0].find("dynamics");
  const Config* model =
      dynamics != nullptr && dynamics->is_map() ? dynamics->find("model") : nullptr;
  if (model == nullptr)
    throw Error("'" + file +
                "' has no robot model (a dynamics with 'model'): galileo view "
                "shows legged robots");
  fs::path path(model->as_string());
  if (path.is_relative()) path = fs::path(file).parent_path() / path;
  run.model = path.lexically_normal().string();
  const Config* terrain =
      schedule != nullptr && schedule->is_map() ? schedule->find("terrain") : nullptr;
  const Config* regions =
      terrain != nullptr && terrain->is_map() ? terrain->find("regions") : nullptr;
  if (regions != nullptr) run.regions = regions_json(*regions);
  return run;
}

// trajectory_dense.csv as the log of the same motion: the base (px -> base_x, ...), the
// joints (q_<joint>), the planned forces (<foot>_fx -> plan_<foot>_fx) and the stance from
// bounds.csv (a foot whose fz is held at 0 in a phase swings there).
Log solve_log(const fs::path& dir) {
  Log log = read_log(dir / "trajectory_dense.csv");
  log.hint = "the plan has no joint angles: galileo view replays solves of the centroidal model";
  std::vector<std::string> feet;
  for (std::string& h : log.header) {
    const auto ends = [&](const char* tail) {
      return h.size() > 3 && h.compare(h.size() - 3, 3, tail) == 0;
    };
    if (h == "px" || h == "py" || h == "pz") {
      h = std::string("base_") + h[1];
    } else if (ends("_fx") || ends("_fy") || ends("_fz") || ends("_tx") || ends("_ty") ||
               ends("_tz")) {
      if (ends("_fx")) feet.push_back(h.substr(0, h.size() - 3));
      h = "plan_" + h;
    } else if (h != "phase" && h != "t" && h != "qw" && h != "qx" && h != "qy" && h != "qz") {
      h = "q_" + h;
    }
  }
  log.column.clear();
  for (std::size_t k = 0; k < log.header.size(); ++k)
    log.column[log.header[k]] = static_cast<int>(k);
  std::map<int, std::string> stance;  // per phase, one '1' or '0' per foot
  if (fs::exists(dir / "bounds.csv")) {
    const Log b = read_log(dir / "bounds.csv");
    std::map<std::pair<int, std::string>, bool> swing;
    for (std::size_t r = 0; r < b.rows.size(); ++r)
      swing[{static_cast<int>(b.number(r, b.at("phase"))), b.rows[r][b.at("column")]}] =
          b.number(r, b.at("lower")) == 0.0 && b.number(r, b.at("upper")) == 0.0;
    for (const auto& [key, held] : swing) {
      if (key.second.size() < 3 || key.second.compare(key.second.size() - 3, 3, "_fz") != 0)
        continue;
      const auto f =
          std::find(feet.begin(), feet.end(), key.second.substr(0, key.second.size() - 3));
      if (f == feet.end()) continue;
      std::string& mask = stance[key.first];
      mask.resize(feet.size(), '1');
      mask[f - feet.begin()] = held ? '0' : '1';
    }
  }
  log.header.push_back("stance");
  log.column["stance"] = static_cast<int>(log.header.size()) - 1;
  const int phase = log.at("phase");
  for (std::size_t r = 0; r < log.rows.size(); ++r) {
    const auto it = stance.find(static_cast<int>(log.number(r, phase)));
    log.rows[r].push_back(it == stance.end() ? std::string() : it->second);
  }
  return log;
}

// JSON inside <script type="application/json">: with no '<' left, the text cannot close the
// element or open a comment; JSON.parse reads \u003c back as '<'.
std::string embeddable(const json& value) {
  const std::string text = value.dump();
  std::string out;
  out.reserve(text.size() + text.size() / 50);
  for (const char c : text) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

std::string html_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

void fill(std::string* page, const std::string& token, const std::string& value) {
  const std::size_t at = page->find(token);
  if (at == std::string::npos)
    throw Error("the viewer page has no " + token + ": reinstall galileo");
  page->replace(at, token.size(), value);
}

}  // namespace

int run_view(const ViewArgs& a) {
  const fs::path dir(a.dir);
  if (!fs::is_directory(dir)) throw Error("run folder '" + a.dir + "' does not exist");
  const bool solve = !fs::exists(dir / "log.csv") && fs::exists(dir / "trajectory_dense.csv");
  if (!solve && !fs::exists(dir / "log.csv"))
    throw Error("'" + a.dir +
                "' has neither log.csv nor trajectory_dense.csv: galileo view replays what "
                "galileo mpc --out DIR or galileo solve --out DIR writes");
  if (!(a.rate > 0)) throw Error("--rate must be positive (Hz)");
  if (solve && !fs::exists(dir / "summary.json"))
    throw Error("'" + (dir / "summary.json").string() +
                "' is missing: galileo solve writes it with trajectory_dense.csv");
  const Assets assets = load_assets();
  const RunRecord run =
      solve ? solve_record(dir / "summary.json") : read_summary(dir / "summary.json");
  const Log log = solve ? solve_log(dir) : read_log(dir / "log.csv");
  int skipped = 0;
  const json replay = replay_json(run, log, a.rate, &skipped);
  std::string page = assets.page;
  fill(&page, "__GALILEO_TITLE__", html_escaped(run.scenario + " - galileo view"));
  fill(&page, "__GALILEO_THREE__", embeddable(json(assets.three)));
  fill(&page, "__GALILEO_ORBIT_CONTROLS__", embeddable(json(assets.orbit_controls)));
  fill(&page, "__GALILEO_REPLAY__", embeddable(replay));
  const std::string out = a.out.empty() ? (dir / "replay.html").string() : a.out;
  write_file_atomically(out, page);
  if (skipped > 0) std::printf("note: %d mesh or height-field geoms are not drawn\n", skipped);
  std::printf("wrote %s: %zu frames over %.2f s, %.1f MB\n", out.c_str(), replay["t"].size(),
              replay["t"].back().get<double>() - replay["t"].front().get<double>(),
              page.size() / 1e6);
  return 0;
}

}  // namespace galileo::app
