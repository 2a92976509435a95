#include "galileo/legged/centroidal_model.hpp"

#include <filesystem>

#include "galileo/core/error.hpp"
#include "galileo/legged/robot_check.hpp"

namespace galileo::legged {
namespace {

namespace fs = std::filesystem;

// A model path relative to the file the parameter was written in.
std::string resolve_model(const Config& c) {
  const fs::path p(c.as_string());
  if (p.is_absolute()) return p.string();
  const std::string& file = c.location().file;
  const fs::path base = file.empty() ? fs::current_path() : fs::path(file).parent_path();
  const fs::path full = base / p;
  std::error_code ec;
  if (!fs::exists(full, ec)) c.fail("robot model '" + full.string() + "' does not exist");
  return full.string();
}

std::string replace_newlines(std::string s) {
  for (std::size_t at = s.find('\n'); at != std::string::npos; at = s.find('\n', at + 3))
    s.replace(at, 1, "\n  ");
  return s;
}

ContactSpec read_contact(const Config& c) {
  ContactSpec s;
  if (c.is_scalar()) {
    s.site = c.as_string();
    return s;
  }
  if (const Config* b = c.find("body")) {
    // URDF files have no sites: a contact is then a point fixed on a body.
    if (c.has("site")) c.fail("a contact is given by a site or by a body, not both");
    s.body = b->as_string();
    const auto o = c.get("offset", std::vector<double>{0, 0, 0}, 3);
    s.offset = Eigen::Vector3d(o[0], o[1], o[2]);
    s.site = c.get("name", s.body);
  } else {
    s.site = c.at("site").as_string();
  }
  const std::string type = c.get("type", "point");
  if (type == "point") {
    s.type = ContactType::kPoint;
    s.radius = c.get("radius", 0.0);
  } else if (type == "flat") {
    s.type = ContactType::kFlat;
    s.half_length = c.at("half_length").as_double();
    s.half_width = c.at("half_width").as_double();
    if (s.half_length <= 0 || s.half_width <= 0) c.fail("a flat foot needs positive half sizes");
  } else {
    c.at("type").fail("a contact is 'point' or 'flat', got '" + type + "'");
  }
  return s;
}

}  // namespace

CentroidalModel CentroidalModel::from_config(const Config& p) {
  const std::string path = resolve_model(p.at("model"));
  std::vector<ContactSpec> specs;
  const Config& feet = p.at("feet");
  if (!feet.is_sequence() || feet.size() == 0) feet.fail("feet: a non-empty list of contacts");
  for (std::size_t i = 0; i < feet.size(); ++i) specs.push_back(read_contact(feet[i]));
  RobotModel robot;
  try {
    robot = RobotModel::load(path, specs);
  } catch (const Error& e) {
    p.at("model").fail(e.what());
  }
  // What MuJoCo compiles the planner may still not stand on (feet under the floor at home).
  const std::string failed = failures(check_robot(robot));
  if (!failed.empty())
    p.at("model").fail("robot model '" + path + "' fails galileo check-robot:\n  " +
                       replace_newlines(failed));
  const std::string base = p.get("base", "r3xso3");
  if (base != "r3xso3" && base != "se3")
    p.at("base").fail("base: r3xso3 or se3, got '" + base + "'");
  const std::vector<double> g = p.get("gravity", std::vector<double>{0, 0, -9.81}, 3);
  return CentroidalModel(std::move(robot), base, Eigen::Vector3d(g[0], g[1], g[2]));
}

CentroidalModel::CentroidalModel(RobotModel robot, std::string base_manifold,
                                 Eigen::Vector3d gravity)
    : robot_(std::move(robot)), base_(std::move(base_manifold)), gravity_(gravity) {
  offsets_.push_back(0);
  for (int i = 0; i < num_contacts(); ++i) offsets_.push_back(offsets_.back() + contact_inputs(i));
}

std::vector<std::string> CentroidalModel::state_names() const {
  std::vector<std::string> n = {"Lx", "Ly", "Lz", "Kx", "Ky", "Kz", "px",
                                "py", "pz", "qw", "qx", "qy", "qz"};
  for (const auto& j : robot_.joints) n.push_back(j.name);
  return n;
}

std::vector<std::string> CentroidalModel::control_names() const {
  std::vector<std::string> n;
  for (const auto& c : robot_.contacts) {
    for (const char* a : {"fx", "fy", "fz"}) n.push_back(c.spec.site + "_" + a);
    if (c.spec.type == ContactType::kFlat)
      for (const char* a : {"tx", "ty", "tz"}) n.push_back(c.spec.site + "_" + a);
  }
  for (const auto& j : robot_.joints) n.push_back("v_" + j.name);
  return n;
}

}  // namespace galileo::legged
