#pragma once

// Terrain for legged problems: flat ground at one height, or convex steppable regions
// (polygons in the horizontal plane, each at its own height: stairs, steps, stepping
// stones). Feet may stand only inside a region; what lies between regions (a gap, a riser)
// is not described and no foot stands there.

#include <Eigen/Core>
#include <vector>

#include "galileo/core/config.hpp"

namespace galileo::legged {

/// A convex polygon at a height. Edges are stored as half-planes n . p <= b with unit outward
/// normals n, vertex order counter-clockwise.
struct SteppableRegion {
  std::vector<Eigen::Vector2d> vertices;
  double height = 0.0;
  std::vector<Eigen::Vector2d> normals;
  std::vector<double> offsets;

  /// From vertices in either order; throws galileo::Error if they do not make a convex
  /// polygon of positive area.
  static SteppableRegion make(std::vector<Eigen::Vector2d> vertices, double height);
  /// max over edges of n . p - b: negative inside (minus the distance to the nearest edge),
  /// positive outside.
  double signed_distance(const Eigen::Vector2d& p) const;
  /// p if it lies `margin` inside, else a point that does (the edges' half-planes projected
  /// onto in turn; the nearest for rectangles). The region must be wider than 2 margin.
  Eigen::Vector2d inside(Eigen::Vector2d p, double margin) const;
};

struct Terrain {
  double height = 0.0;                   ///< flat ground, when there are no regions
  std::vector<SteppableRegion> regions;  ///< if any, the only places a foot may stand
  double margin = 0.02;                  ///< footholds keep this far inside the edges

  /// From a problem file's `terrain` block: {height} or {regions: [{vertices, height}],
  /// margin}. A null config is flat ground at 0.
  static Terrain from_config(const Config* c);
  bool flat() const { return regions.empty(); }
  /// The region a foot at p stands in: the one p is deepest inside, or, if p is in none, the
  /// nearest one. -1 on flat ground.
  int region_for(const Eigen::Vector2d& p) const;
  /// The height of the ground for a foot at p: its region's, or the flat height.
  double height_at(const Eigen::Vector2d& p) const;
};

}  // namespace galileo::legged
