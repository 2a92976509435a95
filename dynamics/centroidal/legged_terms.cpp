// Contact constraints of legged phases. Path constraint `legged_contact`, per foot:
//  stance, point foot: the foot does not slide (its velocity is zero, 3 rows) and its force is
//    in the friction cone (pyramid: 4 rows |f_x|, |f_y| <= mu f_z; smooth: 1 row
//    f_x^2 + f_y^2 <= mu^2 f_z^2);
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
// Boundary constraint `legged_touchdown` at a phase start: the feet that land there are on
// the ground (height = ground + radius) and flat soles level. Heights are not repeated at
// every collocation point: with the feet not sliding they would be dependent rows (no LICQ).
// Unilateral normal forces and their upper bounds are control bounds (see the gait schedule).
// Ground heights default to terrain_height; the gait schedule sets them per foot from the
// problem's steppable regions.
#include <limits>

#include "centroidal.hpp"
#include "galileo/core/error.hpp"
#include "legged/terrain.hpp"

namespace galileo::legged {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The index of a foot named by its site, or a located error listing the feet.
int foot_index(const RobotModel& r, const Config& where, const std::string& name) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < r.contacts.size(); ++i) {
    if (r.contacts[i].spec.site == name) return static_cast<int>(i);
    names.push_back(r.contacts[i].spec.site);
  }
  where.fail("'" + name + "' is not one of the feet" + did_you_mean(name, names));
}

class LeggedContact final : public PathConstraintT<LeggedContact> {
 public:
  LeggedContact(const Config& p, const TermContext& ctx) {
    const auto* dyn = dynamic_cast<const Centroidal*>(ctx.dynamics);
    if (dyn == nullptr) p.fail("legged_contact needs the phase's dynamics to be 'centroidal'");
    model_ = &dyn->model();
    const RobotModel& r = model_->robot();
    stance_.assign(r.contacts.size(), false);
    if (const Config* s = p.find("stance"))
      for (const std::string& name : s->as_strings()) stance_[foot_index(r, *s, name)] = true;
    mu_ = p.get("friction", 0.7);
    if (!(mu_ > 0)) p.at("friction").fail("friction must be positive");
    const std::string cone = p.get("cone", "pyramid");
    if (cone != "pyramid" && cone != "smooth") p.at("cone").fail("cone: pyramid or smooth");
    smooth_ = cone == "smooth";
    terrain_ = p.get("terrain_height", 0.0);
    clearance_ = p.get("clearance", 0.0);
    start_ = p.get("start_time", 0.0);
    duration_ = p.get("duration", 1.0);
    yaw_mu_ = p.get("yaw_friction", 0.05);
    if (!(duration_ > 0)) p.at("duration").fail("duration must be positive");
    lift_.assign(r.contacts.size(), terrain_);
    land_.assign(r.contacts.size(), terrain_);
    region_.resize(r.contacts.size());
    margin_.assign(r.contacts.size(), 0.0);
    if (const Config* sw = p.find("swing_heights")) {
      for (std::size_t k = 0; k < sw->size(); ++k) {
        const int i = foot_index(r, (*sw)[k], (*sw)[k].at("foot").as_string());
        lift_[i] = (*sw)[k].at("from").as_double();
        land_[i] = (*sw)[k].at("to").as_double();
      }
    }
    if (const Config* fh = p.find("footholds")) {
      for (std::size_t k = 0; k < fh->size(); ++k) {
        const Config& h = (*fh)[k];
        const int i = foot_index(r, h, h.at("foot").as_string());
        if (!stance_[i]) h.fail("a foothold for a foot that is not in stance");
        const Config& vs = h.at("vertices");
        std::vector<Eigen::Vector2d> v;
        for (std::size_t j = 0; j < vs.size(); ++j) {
          const auto xy = vs[j].as_vector(2);
          v.emplace_back(xy[0], xy[1]);
        }
        try {
          region_[i] = SteppableRegion::make(std::move(v), 0.0);
        } catch (const Error& e) {
          vs.fail(e.what());
        }
        margin_[i] = h.get("margin", 0.02);
      }
    }
    for (std::size_t i = 0; i < r.contacts.size(); ++i) add_rows(static_cast<int>(i));
  }

  int size() const override { return static_cast<int>(lower_.size()); }
  std::vector<double> lower() const override { return lower_; }
  std::vector<double> upper() const override { return upper_; }
  bool time_varying() const override { return clearance_ > 0; }

  template <class T>
  void eval(double t, const T* x, const T* u, T* c) const {
    const RobotModel& r = model_->robot();
    const KinematicsData<T>& kd = model_->kinematics(x, model_->shared_data());
    const T* vj = u + model_->num_contact_inputs();
    Vec3<T> v_b, w_b;
    base_twist(kd, x + CentroidalModel::kMomentum, vj, &v_b, &w_b);
    const Vec3<T> v_p = kd.R[0] * v_b, w = kd.R[0] * w_b;
    const double s = std::min(1.0, std::max(0.0, (t - start_) / duration_));
    int k = 0;
    for (int i = 0; i < model_->num_contacts(); ++i) {
      const ContactSpec& spec = r.contacts[i].spec;
      const Vec3<T> pos = contact_position(r, kd, i);
      if (!stance_[i]) {
        const double h0 = lift_[i], h1 = land_[i];
        const double bump = (std::fabs(h1 - h0) + clearance_) * 4.0 * s * (1.0 - s);
        c[k++] = pos.z() - (std::min(h0, h1) + spec.radius + bump);
        continue;
      }
      const Vec3<T> vel = contact_velocity(r, kd, i, v_p, w, vj);
      for (int a = 0; a < 3; ++a) c[k++] = vel[a];
      const SteppableRegion& reg = region_[i];
      for (std::size_t e = 0; e < reg.normals.size(); ++e)
        c[k++] = reg.normals[e].x() * pos.x() + reg.normals[e].y() * pos.y() - (reg.offsets[e] - margin_[i]);
      const T* fi = u + model_->contact_offset(i);
      Vec3<T> f(fi[0], fi[1], fi[2]);
      if (spec.type == ContactType::kFlat) {
        const Vec3<T> wf = contact_angular_velocity(r, kd, i, w, vj);
        for (int a = 0; a < 3; ++a) c[k++] = wf[a];
        const Mat3<T> Rs = contact_rotation(r, kd, i);
        const Vec3<T> tau(fi[3], fi[4], fi[5]);
        f = Rs.transpose() * f;
        const Vec3<T> ts = Rs.transpose() * tau;
        c[k++] = ts.x() - spec.half_width * f.z();
        c[k++] = -ts.x() - spec.half_width * f.z();
        c[k++] = ts.y() - spec.half_length * f.z();
        c[k++] = -ts.y() - spec.half_length * f.z();
        c[k++] = ts.z() - yaw_mu_ * f.z();
        c[k++] = -ts.z() - yaw_mu_ * f.z();
      }
      if (smooth_) {
        c[k++] = f.x() * f.x() + f.y() * f.y() - mu_ * mu_ * f.z() * f.z();
      } else {
        c[k++] = f.x() - mu_ * f.z();
        c[k++] = -f.x() - mu_ * f.z();
        c[k++] = f.y() - mu_ * f.z();
        c[k++] = -f.y() - mu_ * f.z();
      }
    }
  }

 private:
  void rows(int n, double lo, double hi) {
    lower_.insert(lower_.end(), n, lo);
    upper_.insert(upper_.end(), n, hi);
  }
  void add_rows(int i) {
    if (!stance_[i]) {
      rows(1, 0.0, kInf);  // clearance
      return;
    }
    const bool flat = model_->robot().contacts[i].spec.type == ContactType::kFlat;
    rows(3, 0.0, 0.0);                                                // no slip
    rows(static_cast<int>(region_[i].normals.size()), -kInf, 0.0);  // inside the foothold
    if (flat) rows(3, 0.0, 0.0);                                      // no turning
    if (flat) rows(6, -kInf, 0.0);          // centre of pressure, yaw torque
    rows(smooth_ ? 1 : 4, -kInf, 0.0);      // friction
  }

  const CentroidalModel* model_ = nullptr;
  std::vector<bool> stance_;
  double mu_ = 0.7, terrain_ = 0.0, clearance_ = 0.0, start_ = 0.0, duration_ = 1.0, yaw_mu_ = 0.05;
  std::vector<double> lift_, land_, margin_;   // per foot: swing heights, foothold margin
  std::vector<SteppableRegion> region_;        // per stance foot: its foothold (no edges: any)
  bool smooth_ = false;
  std::vector<double> lower_, upper_;
};

// The feet landing at a phase start stand on the terrain; flat soles are level.
class LeggedTouchdown final : public BoundaryConstraintT<LeggedTouchdown> {
 public:
  LeggedTouchdown(const Config& p, const std::vector<TermContext>& points) {
    if (points.size() != 1) p.fail("legged_touchdown takes one point (a phase start)");
    const auto* dyn = dynamic_cast<const Centroidal*>(points[0].dynamics);
    if (dyn == nullptr) p.fail("legged_touchdown needs the phase's dynamics to be 'centroidal'");
    model_ = &dyn->model();
    const RobotModel& r = model_->robot();
    for (const std::string& name : p.at("feet").as_strings()) {
      const int found = foot_index(r, p.at("feet"), name);
      feet_.push_back(found);
      rows_ += r.contacts[found].spec.type == ContactType::kFlat ? 3 : 1;
    }
    heights_.assign(feet_.size(), p.get("terrain_height", 0.0));
    if (const Config* h = p.find("heights")) heights_ = h->as_vector(static_cast<int>(feet_.size()));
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

Config make_gait_schedule(const Config& params);

void register_legged_terms(PluginRegistrar& registrar) {
  registrar.add_path_constraint(
      "legged_contact", GALILEO_VERSION,
      "stance feet fixed on the terrain inside the friction cone, swing feet above a clearance "
      "profile; parameters stance, friction, cone, yaw_friction, terrain_height, clearance, "
      "start_time, duration, footholds, swing_heights",
      [](const Config& p, const TermContext& ctx) { return std::make_shared<LeggedContact>(p, ctx); });
  registrar.add_boundary_constraint(
      "legged_touchdown", GALILEO_VERSION,
      "feet landing at a phase start are on the terrain, flat soles level; parameters feet, "
      "terrain_height, heights",
      [](const Config& p, const std::vector<TermContext>& points) {
        return std::make_shared<LeggedTouchdown>(p, points);
      });
  registrar.add_schedule("gait", GALILEO_VERSION,
                         "a legged robot's contact schedule as phases (stand, trot, pace, bound, "
                         "pronk, walk, or an explicit list)",
                         make_gait_schedule);
}

}  // namespace galileo::legged
