#pragma once

// What a `legged_contact` constraint knows about each foot of its phase, parsed once from
// its parameters, shared by the centroidal and the single-rigid-body implementations.

#include <cmath>
#include <string>
#include <vector>

#include "galileo/core/config.hpp"
#include "galileo/core/terms.hpp"
#include "galileo/legged/kinematics.hpp"
#include "galileo/legged/terrain.hpp"

namespace galileo::legged {

/// The index of a foot named by its site, or a located error listing the feet.
int foot_index(const RobotModel& r, const Config& where, const std::string& name);

/// The smooth friction cone as a constraint c <= 0: sqrt(f_x^2 + f_y^2 + eps^2) - mu f_z, the
/// second-order cone (convex, unlike f_x^2 + f_y^2 - mu^2 f_z^2, whose indefinite Hessian
/// made Ipopt stall), smoothed at its apex by eps = 1e-3 N: a stance foot then carries at
/// least eps / mu.
inline constexpr double kConeSmoothing = 1e-3;
template <class T>
T smooth_cone(const Vec3<T>& f, double mu) {
  using std::sqrt;
  return sqrt(f.x() * f.x() + f.y() * f.y() + kConeSmoothing * kConeSmoothing) - mu * f.z();
}

struct ContactSettings {
  std::vector<bool> stance;        // per foot
  double mu = 0.7, yaw_mu = 0.05;  // friction; flat feet's yaw-torque coefficient
  bool smooth = false;             // smooth cone instead of the pyramid
  double terrain = 0.0, clearance = 0.0, start = 0.0, duration = 1.0;
  std::vector<double> lift, land;       // per foot: ground heights a swing leaves and reaches
  std::vector<SteppableRegion> region;  // per stance foot: its foothold (no edges: anywhere)
  std::vector<double> margin;           // per foot: how far inside the region

  /// From the parameters stance, friction, cone, yaw_friction, terrain_height, clearance,
  /// start_time, duration, swing_heights, footholds.
  static ContactSettings parse(const Config& p, const RobotModel& r);
  /// Lowest height of swing foot i (its contact point, radius excluded) at time t:
  /// h + (max(h0, h1) + clearance - h) 4 s (1 - s), h = h0 in the first half, h1 in the second.
  double swing_floor(int i, double t) const;

  /// Rows (<= 0) keeping stance foot i at `pos` inside its foothold: one per region edge.
  template <class T>
  int foothold_rows(int i, const Vec3<T>& pos, T* c) const {
    const SteppableRegion& reg = region[i];
    for (std::size_t e = 0; e < reg.normals.size(); ++e)
      c[e] = reg.normals[e].x() * pos.x() + reg.normals[e].y() * pos.y() -
             (reg.offsets[e] - margin[i]);
    return static_cast<int>(reg.normals.size());
  }
  /// Rows (<= 0) of a sole's wrench in its frame (f, tau): the centre of pressure inside the
  /// rectangle and the yaw torque bound. 6 rows.
  template <class T>
  int sole_rows(const ContactSpec& spec, const Vec3<T>& f, const Vec3<T>& tau, T* c) const {
    c[0] = tau.x() - spec.half_width * f.z();
    c[1] = -tau.x() - spec.half_width * f.z();
    c[2] = tau.y() - spec.half_length * f.z();
    c[3] = -tau.y() - spec.half_length * f.z();
    c[4] = tau.z() - yaw_mu * f.z();
    c[5] = -tau.z() - yaw_mu * f.z();
    return 6;
  }
  /// Rows (<= 0) of the friction cone on f, z along the terrain normal: 1 (smooth) or 4.
  template <class T>
  int friction_rows(const Vec3<T>& f, T* c) const {
    if (smooth) {
      c[0] = smooth_cone(f, mu);
      return 1;
    }
    c[0] = f.x() - mu * f.z();
    c[1] = -f.x() - mu * f.z();
    c[2] = f.y() - mu * f.z();
    c[3] = -f.y() - mu * f.z();
    return 4;
  }
};

/// What both models' legged_contact share: the settings and the row bounds, appended group
/// by group as the rows are laid out.
template <class Derived>
class LeggedContactT : public PathConstraintT<Derived> {
 public:
  int size() const override { return static_cast<int>(lower_.size()); }
  std::vector<double> lower() const override { return lower_; }
  std::vector<double> upper() const override { return upper_; }
  std::vector<std::string> row_names() const override { return names_; }
  bool time_varying() const override { return c_.clearance > 0; }

 protected:
  explicit LeggedContactT(ContactSettings c) : c_(std::move(c)) {}
  /// One row per name, each "<foot> <name>", all with these bounds.
  void rows(const std::string& foot, const std::vector<std::string>& names, double lo, double hi) {
    lower_.insert(lower_.end(), names.size(), lo);
    upper_.insert(upper_.end(), names.size(), hi);
    for (const std::string& n : names) names_.push_back(foot + " " + n);
  }
  /// The rows foothold_rows, sole_rows and friction_rows lay out for foot i.
  void foothold_rows(const std::string& foot, int i) {
    std::vector<std::string> edges;
    for (std::size_t e = 0; e < c_.region[i].normals.size(); ++e)
      edges.push_back("past foothold edge " + std::to_string(e) + " (m)");
    rows(foot, edges, -kInfinity, 0.0);
  }
  void sole_rows(const std::string& foot) {
    rows(foot,
         {"CoP past +x edge (N m)", "CoP past -x edge (N m)", "CoP past +y edge (N m)",
          "CoP past -y edge (N m)", "yaw torque past +bound (N m)", "yaw torque past -bound (N m)"},
         -kInfinity, 0.0);
  }
  void friction_rows(const std::string& foot) {
    if (c_.smooth)
      rows(foot, {"friction cone (N)"}, -kInfinity, 0.0);
    else
      rows(foot, {"friction +x (N)", "friction -x (N)", "friction +y (N)", "friction -y (N)"},
           -kInfinity, 0.0);
  }
  ContactSettings c_;

 private:
  std::vector<double> lower_, upper_;
  std::vector<std::string> names_;
};

}  // namespace galileo::legged
