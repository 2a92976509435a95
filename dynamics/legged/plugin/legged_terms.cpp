// Contact constraints of legged phases. Path constraint `legged_contact`, per foot:
//  stance, point foot: the foot does not slide (its velocity is zero, 3 rows) and its force is
//    in the friction cone (pyramid: 4 rows |f_x|, |f_y| <= mu f_z; smooth: 1 row, the
//    second-order cone sqrt(f_x^2 + f_y^2 + eps^2) <= mu f_z, contact_settings.hpp);
//  stance, flat foot: zero linear and angular velocity (6), the friction cone on the
//    sole-frame force, the centre of pressure inside the sole (|tau_x| <= half_width f_z,
//    |tau_y| <= half_length f_z) and a yaw-torque bound (|tau_z| <= yaw_friction f_z), all in
//    the sole's frame;
//  stance on a steppable region (`footholds`): the foot inside the region's polygon, `margin`
//    from its edges (one row per edge);
//  swing: the foot above a clearance profile over the normalized phase time s: from the
//    height it lifts off from, h0, to the height it lands on, h1,
//    min(h0, h1) + (|h1 - h0| + clearance) 4 s (1 - s), so it peaks `clearance` above the
//    higher one (forces are zeroed by control bounds, not here).
// Running cost `legged_feet` (the full kinematics): each listed foot's horizontal position
// towards its target, L = w/2 sum_i |p_i,xy - target_i|^2, as the residuals sqrt(w) (p - t).
// Boundary constraint `legged_touchdown` at a phase start: the feet that land there are on
// the ground (height = ground + radius) and flat soles level. Heights are not repeated at
// every collocation point: with the feet not sliding they would be dependent rows (no LICQ).
// Unilateral normal forces and their upper bounds are control bounds (see the gait schedule).
// Ground heights default to terrain_height; the gait schedule sets them per foot from the
// problem's steppable regions.
#include <array>
#include <cmath>
#include <limits>

#include "centroidal.hpp"
#include "galileo/core/error.hpp"
#include "contact_settings.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::legged {
namespace {

class LeggedContact final : public LeggedContactT<LeggedContact> {
 public:
  LeggedContact(const Config& p, const CentroidalModel& model)
      : LeggedContactT(ContactSettings::parse(p, model.robot())), model_(&model) {
    const RobotModel& r = model_->robot();
    for (std::size_t i = 0; i < r.contacts.size(); ++i) add_rows(static_cast<int>(i));
  }

  template <class T>
  void eval(double t, const T* x, const T* u, T* c) const {
    const RobotModel& r = model_->robot();
    const KinematicsData<T>& kd = model_->kinematics(x, model_->shared_data());
    const T* vj = u + model_->num_contact_inputs();
    Vec3<T> v_b, w_b;
    base_twist(kd, x + CentroidalModel::kMomentum, vj, &v_b, &w_b);
    const Vec3<T> v_p = kd.R[0] * v_b, w = kd.R[0] * w_b;
    int k = 0;
    for (int i = 0; i < model_->num_contacts(); ++i) {
      const ContactSpec& spec = r.contacts[i].spec;
      const Vec3<T> pos = contact_position(r, kd, i);
      if (!c_.stance[i]) {
        c[k++] = pos.z() - (c_.swing_floor(i, t) + spec.radius);
        continue;
      }
      const Vec3<T> vel = contact_velocity(r, kd, i, v_p, w, vj);
      for (int a = 0; a < 3; ++a) c[k++] = vel[a];
      k += c_.foothold_rows(i, pos, c + k);
      const T* fi = u + model_->contact_offset(i);
      Vec3<T> f(fi[0], fi[1], fi[2]);
      if (spec.type == ContactType::kFlat) {
        const Vec3<T> wf = contact_angular_velocity(r, kd, i, w, vj);
        for (int a = 0; a < 3; ++a) c[k++] = wf[a];
        const Mat3<T> Rs = contact_rotation(r, kd, i);
        f = Rs.transpose() * f;  // the sole's frame, for friction too
        k += c_.sole_rows(spec, f, Vec3<T>(Rs.transpose() * Vec3<T>(fi[3], fi[4], fi[5])), c + k);
      }
      k += c_.friction_rows(f, c + k);
    }
  }

 private:
  void add_rows(int i) {
    const ContactSpec& spec = model_->robot().contacts[i].spec;
    if (!c_.stance[i]) {
      rows(spec.site, {"height above the swing profile (m)"}, 0.0, kInfinity);
      return;
    }
    rows(spec.site, {"velocity x (m/s)", "velocity y (m/s)", "velocity z (m/s)"}, 0.0, 0.0);
    foothold_rows(spec.site, i);
    if (spec.type == ContactType::kFlat) {
      rows(spec.site,
           {"angular velocity x (rad/s)", "angular velocity y (rad/s)",
            "angular velocity z (rad/s)"},
           0.0, 0.0);
      sole_rows(spec.site);
    }
    friction_rows(spec.site);
  }

  const CentroidalModel* model_ = nullptr;
};

class LeggedFeet final : public LeastSquaresRunningCostT<LeggedFeet> {
 public:
  LeggedFeet(const Config& p, const CentroidalModel& model) : model_(&model) {
    const Config& feet = p.at("feet");
    const Config& targets = p.at("targets");
    const std::vector<std::string> names = feet.as_strings();
    if (targets.size() != names.size())
      targets.fail("one target [x, y] per foot: " + std::to_string(names.size()) + " feet, " +
                   std::to_string(targets.size()) + " targets");
    for (std::size_t n = 0; n < names.size(); ++n) {
      feet_.push_back(foot_index(model.robot(), feet, names[n]));
      const std::vector<double> xy = targets[n].as_vector(2);
      targets_.push_back({xy[0], xy[1]});
    }
    const double w = p.get("weight", 1.0);
    if (!(w >= 0)) p.at("weight").fail("the weight must not be negative");
    root_ = std::sqrt(w);
  }
  int num_residuals() const override { return static_cast<int>(2 * feet_.size()); }
  template <class T>
  void residuals_t(double, const T* x, const T*, T* r) const {
    const KinematicsData<T>& kd = model_->kinematics(x, model_->shared_data());
    for (std::size_t n = 0; n < feet_.size(); ++n) {
      const Vec3<T> pos = contact_position(model_->robot(), kd, feet_[n]);
      r[2 * n] = root_ * (pos.x() - targets_[n][0]);
      r[2 * n + 1] = root_ * (pos.y() - targets_[n][1]);
    }
  }

 private:
  const CentroidalModel* model_ = nullptr;
  std::vector<int> feet_;
  std::vector<std::array<double, 2>> targets_;
  double root_ = 1.0;
};

// The feet landing at a phase start stand on the terrain; flat soles are level.
class LeggedTouchdown final : public BoundaryConstraintT<LeggedTouchdown> {
 public:
  LeggedTouchdown(const Config& p, const CentroidalModel& model) : model_(&model) {
    const RobotModel& r = model_->robot();
    for (const std::string& name : p.at("feet").as_strings()) {
      const int found = foot_index(r, p.at("feet"), name);
      feet_.push_back(found);
      rows_ += r.contacts[found].spec.type == ContactType::kFlat ? 3 : 1;
    }
    heights_.assign(feet_.size(), p.get("terrain_height", 0.0));
    if (const Config* h = p.find("heights"))
      heights_ = h->as_vector(static_cast<int>(feet_.size()));
  }
  int size() const override { return rows_; }
  int num_points() const override { return 1; }
  std::vector<double> lower() const override { return std::vector<double>(rows_, 0.0); }
  std::vector<double> upper() const override { return std::vector<double>(rows_, 0.0); }
  template <class T>
  void eval(const T* const* points, T* b) const {
    const RobotModel& r = model_->robot();
    const KinematicsData<T>& kd = model_->kinematics(points[0], model_->shared_data());
    int k = 0;
    for (std::size_t n = 0; n < feet_.size(); ++n) {
      const int i = feet_[n];
      b[k++] = contact_position(r, kd, i).z() - (heights_[n] + r.contacts[i].spec.radius);
      if (r.contacts[i].spec.type == ContactType::kFlat) {
        const Mat3<T> Rs = contact_rotation(r, kd, i);
        b[k++] = Rs(0, 2);  // the sole's normal is vertical
        b[k++] = Rs(1, 2);
      }
    }
  }

 private:
  const CentroidalModel* model_ = nullptr;
  std::vector<int> feet_;
  std::vector<double> heights_;  // per landing foot: the ground's height
  int rows_ = 0;
};

}  // namespace

std::shared_ptr<Schedule> make_gait_schedule();

void register_legged_terms(PluginRegistrar& registrar) {
  registrar.add_path_constraint(
      "legged_contact", GALILEO_VERSION,
      "stance feet fixed on the terrain inside the friction cone, swing feet above a clearance "
      "profile; parameters stance, friction, cone, yaw_friction, terrain_height, clearance, "
      "start_time, duration, footholds, swing_heights",
      [](const Config& p, const TermContext& ctx) -> std::shared_ptr<PathConstraint> {
        if (const auto* dyn = dynamic_cast<const Centroidal*>(ctx.dynamics))
          return std::make_shared<LeggedContact>(p, dyn->model());
        if (auto srb = make_srb_contact(p, ctx)) return srb;
        p.fail(
            "legged_contact needs the phase's dynamics to be 'centroidal' or 'single_rigid_body'");
      });
  registrar.add_running_cost(
      "legged_feet", GALILEO_VERSION,
      "the feet's horizontal positions towards targets (centroidal; the rigid body's feet are "
      "states: use a quadratic cost); parameters feet, targets, weight",
      [](const Config& p, const TermContext& ctx) -> std::shared_ptr<RunningCost> {
        if (const auto* dyn = dynamic_cast<const Centroidal*>(ctx.dynamics))
          return std::make_shared<LeggedFeet>(p, dyn->model());
        p.fail("legged_feet needs the phase's dynamics to be 'centroidal'");
      });
  registrar.add_boundary_constraint(
      "legged_touchdown", GALILEO_VERSION,
      "feet landing at a phase start are on the terrain, flat soles level; parameters feet, "
      "terrain_height, heights",
      [](const Config& p,
         const std::vector<TermContext>& points) -> std::shared_ptr<BoundaryConstraint> {
        if (points.size() != 1) p.fail("legged_touchdown takes one point (a phase start)");
        if (const auto* dyn = dynamic_cast<const Centroidal*>(points[0].dynamics))
          return std::make_shared<LeggedTouchdown>(p, dyn->model());
        if (auto srb = make_srb_touchdown(p, points[0])) return srb;
        p.fail(
            "legged_touchdown needs the phase's dynamics to be 'centroidal' or "
            "'single_rigid_body'");
      });
  registrar.add_schedule("gait", GALILEO_VERSION,
                         "a legged robot's contact schedule as phases (stand, trot, pace, bound, "
                         "pronk, walk, or an explicit list)",
                         make_gait_schedule);
}

}  // namespace galileo::legged
