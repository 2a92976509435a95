#include "galileo/legged/terrain.hpp"

#include <cmath>
#include <limits>

#include "galileo/core/error.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::legged {

SteppableRegion SteppableRegion::make(std::vector<Eigen::Vector2d> v, double height) {
  const std::size_t n = v.size();
  if (n < 3) throw Error("a steppable region needs at least 3 vertices, got " + std::to_string(n));
  if (!std::isfinite(height)) throw Error("a steppable region's height must be finite");
  double area2 = 0;  // twice the signed area (shoelace)
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d& b = v[(i + 1) % n];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  if (!(std::fabs(area2) > 1e-12)) throw Error("a steppable region must have a positive area");
  if (area2 < 0) std::reverse(v.begin(), v.end());
  SteppableRegion r;
  r.height = height;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = v[(i + 1) % n] - v[i];
    const Eigen::Vector2d f = v[(i + 2) % n] - v[(i + 1) % n];
    if (e.x() * f.y() - e.y() * f.x() < -1e-12)
      throw Error("a steppable region must be convex (vertex " + std::to_string((i + 1) % n) +
                  " turns the wrong way)");
    if (!(e.norm() > 1e-9)) throw Error("a steppable region has two equal vertices");
    const Eigen::Vector2d nrm = Eigen::Vector2d(e.y(), -e.x()).normalized();
    r.normals.push_back(nrm);
    r.offsets.push_back(nrm.dot(v[i]));
  }
  r.vertices = std::move(v);
  return r;
}

double SteppableRegion::signed_distance(const Eigen::Vector2d& p) const {
  double d = -kInfinity;
  for (std::size_t i = 0; i < normals.size(); ++i) d = std::max(d, normals[i].dot(p) - offsets[i]);
  return d;
}

Eigen::Vector2d SteppableRegion::inside(Eigen::Vector2d p, double margin) const {
  for (int sweep = 0; sweep < 50 && signed_distance(p) > -margin + 1e-12; ++sweep)
    for (std::size_t i = 0; i < normals.size(); ++i) {
      const double excess = normals[i].dot(p) - offsets[i] + margin;
      if (excess > 0) p -= excess * normals[i];
    }
  return p;
}

Terrain Terrain::from_config(const Config* c) {
  Terrain t;
  if (c == nullptr || c->is_null()) return t;
  if (!c->is_map()) c->fail("terrain: a map {height} or {regions: [...], margin}");
  t.height = c->get("height", 0.0);
  t.margin = c->get("margin", t.margin);
  if (!(t.margin >= 0)) c->at("margin").fail("margin must not be negative");
  if (const Config* rs = c->find("regions")) {
    if (!rs->is_sequence() || rs->size() == 0)
      rs->fail("regions: a list of {vertices: [[x, y], ...], height}");
    for (std::size_t k = 0; k < rs->size(); ++k) {
      const Config& r = (*rs)[k];
      const Config& vs = r.at("vertices");
      if (!vs.is_sequence()) vs.fail("vertices: a list of [x, y]");
      std::vector<Eigen::Vector2d> v;
      for (std::size_t i = 0; i < vs.size(); ++i) {
        const auto xy = vs[i].as_vector(2);
        v.emplace_back(xy[0], xy[1]);
      }
      try {
        t.regions.push_back(SteppableRegion::make(std::move(v), r.get("height", 0.0)));
      } catch (const Error& e) {
        r.fail(e.what());
      }
    }
  }
  c->check_all_used();
  return t;
}

int Terrain::region_for(const Eigen::Vector2d& p) const {
  int best = -1;
  double best_d = kInfinity;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const double d = regions[i].signed_distance(p);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

double Terrain::height_at(const Eigen::Vector2d& p) const {
  const int r = region_for(p);
  return r < 0 ? height : regions[r].height;
}

}  // namespace galileo::legged
