// `single_rigid_body`: the cheaper legged model. The robot is one rigid body with the mass,
// centre of mass and composite inertia it has in its home pose (legs massless); the feet are
// points whose positions are states, moved by their velocities (controls):
//   x = (h = (L, K), the pose of the CoM frame (p, q): the CoM and the base's orientation,
//        foot positions p_i (world, 3 per foot));
//   u = (per foot a world force f_i, or a wrench (f_i, tau_i) for flat feet; then per foot
//        its velocity v_i);
//   L' = sum f_i + m g,   K' = sum (p_i - p) x f_i + tau_i,
//   body twist v_b = R^T L / m,  w_b = I_b^-1 R^T K  (I_b: the home inertia, base axes),
//   p_i' = v_i.
// The same parameters as `centroidal` (model, feet, base, gravity); the model file gives the
// mass and inertia. No joint kinematics: evaluation costs a few dozen flops, against the
// full tree's kinematics for `centroidal`. What it leaves out (leg inertia, reachability)
// legged_contact bounds (`reach`: a box on each foot relative to the CoM).
#include <galileo/plugin/plugin.hpp>

#include <limits>

#include "centroidal.hpp"
#include "contact_settings.hpp"
#include "galileo/core/error.hpp"
#include <galileo/core/constants.hpp>

namespace galileo::legged {
namespace {

struct SrbModel {
  explicit SrbModel(const Config& p) : legs(CentroidalModel::from_config(p)) {
    const RobotModel& r = legs.robot();
    if (r.home.empty())
      p.at("model").fail("single_rigid_body needs a 'home' keyframe for its inertia");
    // The home pose with the base at the origin, level: its CoM and composite inertia.
    KinematicsData<double> kd(r);
    const double pos[3] = {0, 0, 0}, quat[4] = {1, 0, 0, 0};
    compute_kinematics(r, pos, quat, r.home.data() + 7, kd);
    mass = kd.mass;
    inertia = kd.Ic;
    inertia_inv = inertia.inverse();
    for (int i = 0; i < legs.num_contacts(); ++i)
      home_feet.push_back(contact_position(r, kd, i) - kd.com);
  }
  int nf() const { return legs.num_contacts(); }
  int nx() const { return 13 + 3 * nf(); }
  int ndx() const { return 12 + 3 * nf(); }
  int nu() const { return legs.num_contact_inputs() + 3 * nf(); }

  template <class T>
  void operator()(double, const T* x, const T* u, T* xi) const {
    const Vec3<T> p(x[6], x[7], x[8]);
    const Mat3<T> R = rotation_of(x + 9);
    Vec3<T> force = T(mass) * legs.gravity().template cast<T>(), torque = Vec3<T>::Zero();
    for (int i = 0; i < nf(); ++i) {
      const T* fi = u + legs.contact_offset(i);
      const Vec3<T> f(fi[0], fi[1], fi[2]);
      const Vec3<T> foot(x[13 + 3 * i], x[14 + 3 * i], x[15 + 3 * i]);
      force += f;
      torque += (foot - p).cross(f);
      if (legs.contact_inputs(i) == 6) torque += Vec3<T>(fi[3], fi[4], fi[5]);
    }
    const Vec3<T> L(x[0], x[1], x[2]), K(x[3], x[4], x[5]);
    const Vec3<T> v_b = R.transpose() * L / T(mass);
    const Vec3<T> w_b = inertia_inv.template cast<T>() * (R.transpose() * K);
    for (int k = 0; k < 3; ++k) {
      xi[k] = force[k];
      xi[3 + k] = torque[k];
      xi[6 + k] = v_b[k];
      xi[9 + k] = w_b[k];
    }
    const T* v = u + legs.num_contact_inputs();
    for (int k = 0; k < 3 * nf(); ++k) xi[12 + k] = v[k];
  }

  std::vector<std::string> state_names() const {
    std::vector<std::string> n = {"Lx", "Ly", "Lz", "Kx", "Ky", "Kz", "px",
                                  "py", "pz", "qw", "qx", "qy", "qz"};
    for (const auto& c : legs.robot().contacts)
      for (const char* a : {"_x", "_y", "_z"}) n.push_back(c.spec.site + a);
    return n;
  }
  std::vector<std::string> control_names() const {
    std::vector<std::string> n = legs.control_names();
    n.resize(legs.num_contact_inputs());
    for (const auto& c : legs.robot().contacts)
      for (const char* a : {"_vx", "_vy", "_vz"}) n.push_back(c.spec.site + a);
    return n;
  }
  std::string default_manifold() const {
    return "[{type: euclidean, dim: 6}, " + legs.base_manifold() +
           ", {type: euclidean, dim: " + std::to_string(3 * nf()) + "}]";
  }

  CentroidalModel legs;  // the robot, its contacts and the input layout
  double mass = 0;
  Eigen::Matrix3d inertia, inertia_inv;    // about the CoM, base axes, home pose
  std::vector<Eigen::Vector3d> home_feet;  // relative to the CoM, base axes, home pose
};

// legged_contact on the rigid body, per foot: its position relative to the CoM in the base
// frame within `reach` of the home stance (3 rows, both sides); in stance the foothold
// region, the friction cone on the world force (terrain normal z) and, for flat feet, the
// centre of pressure and yaw torque in the base frame (the sole's orientation is not
// modelled: it is taken parallel to the base); in swing the clearance profile. Stance feet
// stand still by their velocity bounds (the gait schedule sets them).
class SrbContact final : public LeggedContactT<SrbContact> {
 public:
  SrbContact(const Config& p, const SrbModel& m)
      : LeggedContactT(ContactSettings::parse(p, m.legs.robot())), m_(&m) {
    const auto reach = p.get("reach", std::vector<double>{0.15, 0.1, 0.1}, 3);
    for (double v : reach)
      if (!(v > 0)) p.at("reach").fail("reach: three positive half sizes (m)");
    for (int i = 0; i < m.nf(); ++i) {
      const std::string& foot = m.legs.robot().contacts[i].spec.site;
      const char* axes[] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a)
        rows(foot, {std::string("from its hip ") + axes[a] + " (m)"}, -reach[a], reach[a]);
      if (!c_.stance[i]) {
        rows(foot, {"height above the swing profile (m)"}, 0.0, kInfinity);
        continue;
      }
      foothold_rows(foot, i);
      if (m.legs.contact_inputs(i) == 6) sole_rows(foot);
      friction_rows(foot);
    }
  }

  template <class T>
  void eval(double t, const T* x, const T* u, T* c) const {
    const RobotModel& r = m_->legs.robot();
    const Vec3<T> p(x[6], x[7], x[8]);
    const Mat3<T> R = rotation_of(x + 9);
    int k = 0;
    for (int i = 0; i < m_->nf(); ++i) {
      const ContactSpec& spec = r.contacts[i].spec;
      const Vec3<T> foot(x[13 + 3 * i], x[14 + 3 * i], x[15 + 3 * i]);
      const Vec3<T> rel = R.transpose() * (foot - p);
      for (int a = 0; a < 3; ++a) c[k++] = rel[a] - m_->home_feet[i][a];
      if (!c_.stance[i]) {
        c[k++] = foot.z() - (c_.swing_floor(i, t) + spec.radius);
        continue;
      }
      k += c_.foothold_rows(i, foot, c + k);
      const T* fi = u + m_->legs.contact_offset(i);
      const Vec3<T> f(fi[0], fi[1], fi[2]);
      if (m_->legs.contact_inputs(i) == 6)  // the sole taken parallel to the base
        k += c_.sole_rows(spec, Vec3<T>(R.transpose() * f),
                          Vec3<T>(R.transpose() * Vec3<T>(fi[3], fi[4], fi[5])), c + k);
      k += c_.friction_rows(f, c + k);
    }
  }

 private:
  const SrbModel* m_;
};

// legged_touchdown on the rigid body: the landing feet at their ground's height.
class SrbTouchdown final : public BoundaryConstraintT<SrbTouchdown> {
 public:
  SrbTouchdown(const Config& p, const SrbModel& m) : m_(&m) {
    const RobotModel& r = m.legs.robot();
    for (const std::string& name : p.at("feet").as_strings())
      feet_.push_back(foot_index(r, p.at("feet"), name));
    heights_.assign(feet_.size(), p.get("terrain_height", 0.0));
    if (const Config* h = p.find("heights"))
      heights_ = h->as_vector(static_cast<int>(feet_.size()));
  }
  int size() const override { return static_cast<int>(feet_.size()); }
  int num_points() const override { return 1; }
  std::vector<double> lower() const override { return std::vector<double>(feet_.size(), 0.0); }
  std::vector<double> upper() const override { return std::vector<double>(feet_.size(), 0.0); }
  template <class T>
  void eval(const T* const* points, T* b) const {
    const RobotModel& r = m_->legs.robot();
    for (std::size_t n = 0; n < feet_.size(); ++n)
      b[n] = points[0][15 + 3 * feet_[n]] - (heights_[n] + r.contacts[feet_[n]].spec.radius);
  }

 private:
  const SrbModel* m_;
  std::vector<int> feet_;
  std::vector<double> heights_;
};

const SrbModel* srb_of(const Dynamics* d) {
  const auto* srb = dynamic_cast<const DynamicsT<SrbModel>*>(d);
  return srb ? &srb->model() : nullptr;
}

}  // namespace

std::shared_ptr<PathConstraint> make_srb_contact(const Config& p, const TermContext& ctx) {
  const SrbModel* m = srb_of(ctx.dynamics);
  return m ? std::make_shared<SrbContact>(p, *m) : nullptr;
}

std::shared_ptr<BoundaryConstraint> make_srb_touchdown(const Config& p, const TermContext& point) {
  const SrbModel* m = srb_of(point.dynamics);
  return m ? std::make_shared<SrbTouchdown>(p, *m) : nullptr;
}

void register_single_rigid_body(PluginRegistrar& registrar) {
  registrar.add_dynamics(
      "single_rigid_body", GALILEO_VERSION,
      "a legged robot as one rigid body with its home-pose inertia and massless legs; foot "
      "positions are states; parameters model, feet, base, gravity",
      [](const Config& p) -> std::shared_ptr<Dynamics> {
        return std::make_shared<DynamicsT<SrbModel>>(p);
      });
}

}  // namespace galileo::legged
