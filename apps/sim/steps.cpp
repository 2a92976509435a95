// The scenario's steps: boxes in the simulated world, and the steppable regions between them
// that the MPC's gait schedule and the viewer get.
#include <mujoco/mujoco.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "galileo/core/error.hpp"
#include "galileo/sim/legged_simulation.hpp"

namespace galileo::sim {
namespace {

constexpr double kStepLength = 20.0;  // m: the last step, and the ground before the first, run on

// The model with the steps as boxes in its world. MuJoCo 2.2.2 cannot edit a model, so the
// MJCF text gets the geoms and is loaded from memory under its own path, so that its relative
// assets still resolve.
mjModel* load_with_steps(const std::string& path, const SimulationOptions::Steps& steps, char* err,
                         int err_size) {
  if (steps.at.empty()) return mj_loadXML(path.c_str(), nullptr, err, err_size);
  std::ifstream in(path);
  if (!in) throw Error("robot model '" + path + "' cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  const std::size_t end = xml.find("</worldbody>");
  if (end == std::string::npos)
    throw Error("robot model '" + path + "' has no <worldbody> to put the steps in");
  std::string geoms;
  for (const auto& st : steps.at) {
    char g[256];
    std::snprintf(g, sizeof g,
                  "<geom type=\"box\" pos=\"%.9g 0 %.9g\" size=\"%.9g %.9g %.9g\" rgba=\"0.6 0.6 "
                  "0.65 1\"/>\n",
                  st.x + 0.5 * kStepLength, 0.5 * st.height, 0.5 * kStepLength, 0.5 * steps.width,
                  0.5 * st.height);
    geoms += g;
  }
  xml.insert(end, geoms);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), path.c_str(), static_cast<int>(xml.size())) != 0)
    throw Error("robot model '" + path + "': MuJoCo's in-memory file system refused it");
  const int f = mj_findFileVFS(vfs.get(), path.c_str());
  std::memcpy(vfs->filedata[f], xml.data(), xml.size());
  mjModel* m = mj_loadXML(path.c_str(), vfs.get(), err, err_size);
  mj_deleteVFS(vfs.get());
  return m;
}

}  // namespace

mjModel* load_model(const std::string& path, const SimulationOptions::Steps& steps) {
  char err[1000] = "";
  mjModel* m = load_with_steps(path, steps, err, sizeof err);
  if (m == nullptr) throw Error("robot model '" + path + "' does not load: " + err);
  return m;
}

Config steps_terrain(const SimulationOptions::Steps& steps) {
  Config regions = Config::sequence();
  auto add = [&](double x0, double x1, double height) {
    const double y = 0.5 * steps.width;
    const double corners[4][2] = {{x0, -y}, {x1, -y}, {x1, y}, {x0, y}};
    Config r = Config::map();
    Config vs = Config::sequence();
    for (const auto& c : corners) {
      Config v = Config::sequence();
      v.push_back(Config::number(c[0]));
      v.push_back(Config::number(c[1]));
      vs.push_back(v);
    }
    r.set("vertices", vs);
    r.set("height", height);
    regions.push_back(r);
  };
  double x = steps.at.front().x - kStepLength, height = 0.0;
  for (const auto& st : steps.at) {
    add(x, st.x - steps.clearance, height);
    x = st.x + steps.clearance;
    height = st.height;
  }
  add(x, x + kStepLength, height);
  Config terrain = Config::map();
  terrain.set("regions", regions);
  terrain.set("margin", steps.margin);
  return terrain;
}

}  // namespace galileo::sim
