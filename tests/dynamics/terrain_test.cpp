// Steppable regions: convex polygons in either vertex order, distances to their edges, the
// region a foot is given, and located errors for polygons that are not convex.
#include <gtest/gtest.h>

#include "galileo/core/error.hpp"
#include "galileo/legged/terrain.hpp"

namespace galileo::legged {
namespace {

std::vector<Eigen::Vector2d> square(double x0, double x1) {
  return {{x0, 0}, {x1, 0}, {x1, 1}, {x0, 1}};
}

TEST(Terrain, SignedDistanceToASquareInEitherOrder) {
  auto cw = square(0, 1);
  std::reverse(cw.begin(), cw.end());
  for (const auto& v : {square(0, 1), cw}) {
    const SteppableRegion r = SteppableRegion::make(v, 0.5);
    EXPECT_NEAR(r.signed_distance({0.5, 0.5}), -0.5, 1e-15);  // centre: half a side inside
    EXPECT_NEAR(r.signed_distance({0.9, 0.5}), -0.1, 1e-15);
    EXPECT_NEAR(r.signed_distance({1.25, 0.5}), 0.25, 1e-15);
    EXPECT_EQ(r.height, 0.5);
    for (const auto& n : r.normals) EXPECT_NEAR(n.norm(), 1.0, 1e-15);
  }
}

TEST(Terrain, TriangleEdgesAreItsHalfPlanes) {
  const SteppableRegion r = SteppableRegion::make({{0, 0}, {2, 0}, {0, 2}}, 0.0);
  // The hypotenuse x + y <= 2: the point (1, 1) is on it, (0.5, 0.5) is 1/sqrt(2) inside.
  EXPECT_NEAR(r.signed_distance({1, 1}), 0.0, 1e-15);
  EXPECT_NEAR(r.signed_distance({0.5, 0.5}), -0.5, 1e-15);  // nearest edges: the axes
  EXPECT_NEAR(r.signed_distance({1.5, 1.5}), 1.0 / std::sqrt(2.0), 1e-15);
}

TEST(Terrain, RefusesPolygonsThatAreNotConvexOrHaveNoArea) {
  EXPECT_THROW(SteppableRegion::make({{0, 0}, {2, 0}, {1, 0.2}, {2, 2}, {0, 2}}, 0), Error);
  EXPECT_THROW(SteppableRegion::make({{0, 0}, {1, 1}, {2, 2}}, 0), Error);
  EXPECT_THROW(SteppableRegion::make({{0, 0}, {1, 0}}, 0), Error);
}

TEST(Terrain, AFootGoesToTheRegionItIsInOrTheNearest) {
  const Config c = Config::from_yaml_string(
      "{margin: 0.03, regions: [{height: 0, vertices: [[0, 0], [1, 0], [1, 1], [0, 1]]},"
      " {height: 0.1, vertices: [[1.2, 0], [2, 0], [2, 1], [1.2, 1]]}]}");
  const Terrain t = Terrain::from_config(&c);
  EXPECT_FALSE(t.flat());
  EXPECT_EQ(t.margin, 0.03);
  EXPECT_EQ(t.region_for({0.5, 0.5}), 0);
  EXPECT_EQ(t.region_for({1.5, 0.5}), 1);
  EXPECT_EQ(t.region_for({1.05, 0.5}), 0);  // in the gap, nearer the first
  EXPECT_EQ(t.region_for({1.15, 0.5}), 1);
  EXPECT_EQ(t.height_at({1.5, 0.5}), 0.1);
  const Terrain flat = Terrain::from_config(nullptr);
  EXPECT_TRUE(flat.flat());
  EXPECT_EQ(flat.height_at({3, 4}), 0.0);
}

TEST(Terrain, APointIsMovedInsideItsRegionByTheMargin) {
  const SteppableRegion sq = SteppableRegion::make(square(0, 1), 0.0);
  EXPECT_EQ(sq.inside({0.5, 0.5}, 0.1), Eigen::Vector2d(0.5, 0.5));  // already inside
  // Beyond an edge, and beyond a corner: the nearest point 0.1 inside.
  EXPECT_TRUE(sq.inside({1.3, 0.5}, 0.1).isApprox(Eigen::Vector2d(0.9, 0.5), 1e-14));
  EXPECT_TRUE(sq.inside({-1, 2}, 0.1).isApprox(Eigen::Vector2d(0.1, 0.9), 1e-14));
  // A triangle, from outside its hypotenuse x + y <= 2 and beyond its corner (2, 0).
  const SteppableRegion tri = SteppableRegion::make({{0, 0}, {2, 0}, {0, 2}}, 0.0);
  for (const Eigen::Vector2d p : {Eigen::Vector2d(1.5, 1.5), Eigen::Vector2d(3, -1)})
    EXPECT_LE(tri.signed_distance(tri.inside(p, 0.05)), -0.05 + 1e-9) << p.transpose();
}

TEST(Terrain, BadRegionsAreLocatedErrors) {
  const Config c = Config::from_yaml_string(
      "regions:\n  - {height: 0, vertices: [[0, 0], [1, 0], [0.5, 0.1], [1, 1], [0, 1]]}\n",
      "terrain.yaml");
  try {
    Terrain::from_config(&c);
    FAIL() << "a concave region was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("terrain.yaml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("convex"), std::string::npos) << m;
  }
  const Config typo = Config::from_yaml_string(
      "{regions: [{height: 0, vertices: [[0, 0], [1, 0], [0, 1]]}], margn: 1}");
  EXPECT_THROW(Terrain::from_config(&typo), Error);
}

}  // namespace
}  // namespace galileo::legged
