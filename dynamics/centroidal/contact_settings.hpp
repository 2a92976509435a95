#pragma once

// What a `legged_contact` constraint knows about each foot of its phase, parsed once from
// its parameters, shared by the centroidal and the single-rigid-body implementations.

#include <cmath>
#include <vector>

#include "galileo/core/config.hpp"
#include "legged/kinematics.hpp"
#include "legged/terrain.hpp"

namespace galileo::legged {

/// The index of a foot named by its site, or a located error listing the feet.
int foot_index(const RobotModel& r, const Config& where, const std::string& name);

struct ContactSettings {
  std::vector<bool> stance;              // per foot
  double mu = 0.7, yaw_mu = 0.05;        // friction; flat feet's yaw-torque coefficient
  bool smooth = false;                   // smooth cone instead of the pyramid
  double terrain = 0.0, clearance = 0.0, start = 0.0, duration = 1.0;
  std::vector<double> lift, land;        // per foot: ground heights a swing leaves and reaches
  std::vector<SteppableRegion> region;   // per stance foot: its foothold (no edges: anywhere)
  std::vector<double> margin;            // per foot: how far inside the region

  /// From the parameters stance, friction, cone, yaw_friction, terrain_height, clearance,
  /// start_time, duration, swing_heights, footholds.
  static ContactSettings parse(const Config& p, const RobotModel& r);
  /// Lowest height of swing foot i (its contact point, radius excluded) at time t:
  /// min(h0, h1) + (|h1 - h0| + clearance) 4 s (1 - s).
  double swing_floor(int i, double t) const;
};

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

}  // namespace galileo::legged
