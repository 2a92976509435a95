// The only translation unit of the legged library that sees MuJoCo: a model file becomes a
// RobotModel.
#include "galileo/legged/robot_model.hpp"

#include <mujoco/mujoco.h>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

#include "galileo/core/error.hpp"

namespace galileo::legged {
namespace {

Eigen::Quaterniond quat_at(const mjtNum* q) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]); }
Eigen::Vector3d vec_at(const mjtNum* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

std::string name_of(const mjModel* m, int type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : "#" + std::to_string(id);
}

// mj_loadXML parses and compiles the file, milliseconds each time, and a problem makes one
// dynamics object per phase (an MPC, every cycle). Compiled models are kept per path and
// modification time of the file named (files it includes are not watched).
std::shared_ptr<const mjModel> compiled(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string,
                  std::pair<std::filesystem::file_time_type, std::shared_ptr<const mjModel>>>
      cache;
  std::error_code ec;
  const auto stamp = std::filesystem::last_write_time(path, ec);
  const std::lock_guard<std::mutex> lock(mutex);
  const auto it = cache.find(path);
  if (!ec && it != cache.end() && it->second.first == stamp) return it->second.second;
  char err[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (m == nullptr) throw Error("robot model '" + path + "' does not load: " + err);
  std::shared_ptr<const mjModel> model(
      m, [](const mjModel* p) { mj_deleteModel(const_cast<mjModel*>(p)); });
  if (!ec) cache[path] = {stamp, model};
  return model;
}

RobotModel build(const mjModel* m, const std::string& path,
                 const std::vector<ContactSpec>& contacts);

bool same_contacts(const std::vector<ContactSpec>& a, const std::vector<ContactSpec>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].site != b[i].site || a[i].type != b[i].type || a[i].radius != b[i].radius ||
        a[i].half_length != b[i].half_length || a[i].half_width != b[i].half_width ||
        a[i].body != b[i].body || a[i].offset != b[i].offset)
      return false;
  return true;
}

}  // namespace

// Built models are kept too, per compiled model and contacts: a legged MPC loads the same
// one several times a cycle, and building it was half of load(). The last few are kept;
// each holds its compiled model, so that a pointer is never that of a newer one.
RobotModel RobotModel::load(const std::string& path, const std::vector<ContactSpec>& contacts) {
  struct Built {
    std::shared_ptr<const mjModel> model;
    std::vector<ContactSpec> contacts;
    RobotModel robot;
  };
  static std::mutex mutex;
  static std::vector<Built> built;
  constexpr std::size_t kKept = 8;
  const std::shared_ptr<const mjModel> owner = compiled(path);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const Built& b : built)
      if (b.model == owner && same_contacts(b.contacts, contacts)) return b.robot;
  }
  RobotModel r = build(owner.get(), path, contacts);
  const std::lock_guard<std::mutex> lock(mutex);
  if (built.size() == kKept) built.erase(built.begin());
  built.push_back({owner, contacts, r});
  return r;
}

namespace {

RobotModel build(const mjModel* m, const std::string& path,
                 const std::vector<ContactSpec>& contacts) {
  using Body = RobotModel::Body;
  using Joint = RobotModel::Joint;
  using Contact = RobotModel::Contact;
  RobotModel r;
  r.path = path;
  // The floating base: the one child of the world with a free joint.
  int base = -1;
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_parentid[b] != 0 || m->body_jntnum[b] == 0) continue;
    if (m->jnt_type[m->body_jntadr[b]] != mjJNT_FREE) continue;
    if (base >= 0)
      throw Error("robot model '" + path + "' has more than one floating body ('" +
                  name_of(m, mjOBJ_BODY, base) + "', '" + name_of(m, mjOBJ_BODY, b) + "')");
    base = b;
  }
  if (base < 0)
    throw Error("robot model '" + path + "' has no floating base (a body with a free joint)");

  // Bodies of the base's tree, parents before children (MuJoCo orders them so).
  std::vector<int> index(m->nbody, -1);
  for (int b = base; b < m->nbody; ++b) {
    if (b != base && (m->body_parentid[b] < base || index[m->body_parentid[b]] < 0)) continue;
    Body body;
    body.name = name_of(m, mjOBJ_BODY, b);
    body.source_id = b;
    body.parent = b == base ? -1 : index[m->body_parentid[b]];
    body.pos = b == base ? Eigen::Vector3d::Zero() : vec_at(m->body_pos + 3 * b);
    body.quat =
        b == base ? Eigen::Quaterniond::Identity() : quat_at(m->body_quat + 4 * b).normalized();
    body.mass = m->body_mass[b];
    body.com = vec_at(m->body_ipos + 3 * b);
    const Eigen::Matrix3d Ri = quat_at(m->body_iquat + 4 * b).normalized().toRotationMatrix();
    body.inertia = Ri * vec_at(m->body_inertia + 3 * b).asDiagonal() * Ri.transpose();
    if (b != base) {
      if (m->body_jntnum[b] > 1)
        throw Error("robot model '" + path + "': body '" + body.name +
                    "' has several joints; one hinge per body is supported");
      if (m->body_jntnum[b] == 1) {
        const int j = m->body_jntadr[b];
        if (m->jnt_type[j] != mjJNT_HINGE)
          throw Error("robot model '" + path + "': joint '" + name_of(m, mjOBJ_JOINT, j) +
                      "' is not a hinge; only hinge joints are supported below the base");
        Joint joint;
        joint.name = name_of(m, mjOBJ_JOINT, j);
        joint.body = static_cast<int>(r.bodies.size());
        joint.axis = vec_at(m->jnt_axis + 3 * j).normalized();
        joint.anchor = vec_at(m->jnt_pos + 3 * j);
        if (m->jnt_limited[j]) {
          joint.lower = m->jnt_range[2 * j];
          joint.upper = m->jnt_range[2 * j + 1];
        }
        for (int a = 0; a < m->nu; ++a) {
          if (m->actuator_trntype[a] != mjTRN_JOINT || m->actuator_trnid[2 * a] != j) continue;
          const bool torque =
              m->actuator_gaintype[a] == mjGAIN_FIXED && m->actuator_biastype[a] == mjBIAS_NONE;
          if (joint.drive != Joint::Drive::kTorque)
            joint.drive = torque ? Joint::Drive::kTorque : Joint::Drive::kServo;
          if (m->actuator_ctrllimited[a])
            joint.effort = std::abs(m->actuator_gear[6 * a]) *
                           std::max(std::abs(m->actuator_ctrlrange[2 * a]),
                                    std::abs(m->actuator_ctrlrange[2 * a + 1]));
        }
        body.joint = static_cast<int>(r.joints.size());
        r.joints.push_back(joint);
      }
    }
    index[b] = static_cast<int>(r.bodies.size());
    r.bodies.push_back(body);
    r.total_mass += body.mass;
  }
  // Joints in qpos order: MuJoCo numbers them in body order, which is ours.

  for (const ContactSpec& spec : contacts) {
    if (!spec.body.empty()) {
      const int b = mj_name2id(m, mjOBJ_BODY, spec.body.c_str());
      if (b < 0 || index[b] < 0) {
        std::string known;
        for (int i = 1; i < m->nbody; ++i) known += (i > 1 ? ", " : "") + name_of(m, mjOBJ_BODY, i);
        throw Error("robot model '" + path + "' has no body '" + spec.body +
                    "' on the robot (bodies: " + known + ")");
      }
      Contact c;
      c.spec = spec;
      c.body = index[b];
      c.pos = spec.offset;
      c.rot = Eigen::Matrix3d::Identity();
      r.contacts.push_back(c);
      continue;
    }
    const int s = mj_name2id(m, mjOBJ_SITE, spec.site.c_str());
    if (s < 0) {
      std::string known;
      for (int i = 0; i < m->nsite; ++i) known += (i ? ", " : "") + name_of(m, mjOBJ_SITE, i);
      throw Error("robot model '" + path + "' has no site '" + spec.site +
                  "' (sites: " + (known.empty() ? "none" : known) + ")");
    }
    const int b = m->site_bodyid[s];
    if (index[b] < 0) throw Error("site '" + spec.site + "' is not on the robot of '" + path + "'");
    Contact c;
    c.spec = spec;
    c.body = index[b];
    c.pos = vec_at(m->site_pos + 3 * s);
    c.rot = quat_at(m->site_quat + 4 * s).normalized().toRotationMatrix();
    r.contacts.push_back(c);
  }

  const int key = mj_name2id(m, mjOBJ_KEY, "home");
  if (key >= 0) r.home.assign(m->key_qpos + key * m->nq, m->key_qpos + (key + 1) * m->nq);
  if (m->nq != 7 + r.num_joints())
    throw Error("robot model '" + path + "' has " + std::to_string(m->nq) +
                " position coordinates, expected 7 + " + std::to_string(r.num_joints()) +
                " (a free base and hinges)");
  r.name = name_of(m, mjOBJ_BODY, base);
  return r;
}

}  // namespace
}  // namespace galileo::legged
