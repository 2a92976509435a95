#include "contact_settings.hpp"

#include <algorithm>
#include <cmath>

#include "galileo/core/error.hpp"

namespace galileo::legged {

int foot_index(const RobotModel& r, const Config& where, const std::string& name) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < r.contacts.size(); ++i) {
    if (r.contacts[i].spec.site == name) return static_cast<int>(i);
    names.push_back(r.contacts[i].spec.site);
  }
  where.fail("'" + name + "' is not one of the feet" + did_you_mean(name, names));
}

ContactSettings ContactSettings::parse(const Config& p, const RobotModel& r) {
  ContactSettings c;
  const std::size_t n = r.contacts.size();
  c.stance.assign(n, false);
  if (const Config* s = p.find("stance"))
    for (const std::string& name : s->as_strings()) c.stance[foot_index(r, *s, name)] = true;
  c.mu = p.get("friction", c.mu);
  if (!(c.mu > 0)) p.at("friction").fail("friction must be positive");
  const std::string cone = p.get("cone", "pyramid");
  if (cone != "pyramid" && cone != "smooth") p.at("cone").fail("cone: pyramid or smooth");
  c.smooth = cone == "smooth";
  c.yaw_mu = p.get("yaw_friction", c.yaw_mu);
  c.terrain = p.get("terrain_height", 0.0);
  c.clearance = p.get("clearance", 0.0);
  c.start = p.get("start_time", 0.0);
  c.duration = p.get("duration", 1.0);
  if (!(c.duration > 0)) p.at("duration").fail("duration must be positive");
  c.lift.assign(n, c.terrain);
  c.land.assign(n, c.terrain);
  c.region.resize(n);
  c.margin.assign(n, 0.0);
  if (const Config* sw = p.find("swing_heights")) {
    for (std::size_t k = 0; k < sw->size(); ++k) {
      const int i = foot_index(r, (*sw)[k], (*sw)[k].at("foot").as_string());
      c.lift[i] = (*sw)[k].at("from").as_double();
      c.land[i] = (*sw)[k].at("to").as_double();
    }
  }
  if (const Config* fh = p.find("footholds")) {
    for (std::size_t k = 0; k < fh->size(); ++k) {
      const Config& h = (*fh)[k];
      const int i = foot_index(r, h, h.at("foot").as_string());
      if (!c.stance[i]) h.fail("a foothold for a foot that is not in stance");
      const Config& vs = h.at("vertices");
      std::vector<Eigen::Vector2d> v;
      for (std::size_t j = 0; j < vs.size(); ++j) {
        const auto xy = vs[j].as_vector(2);
        v.emplace_back(xy[0], xy[1]);
      }
      try {
        c.region[i] = SteppableRegion::make(std::move(v), 0.0);
      } catch (const Error& e) {
        vs.fail(e.what());
      }
      c.margin[i] = h.get("margin", 0.02);
    }
  }
  return c;
}

double ContactSettings::swing_floor(int i, double t) const {
  const double s = std::min(1.0, std::max(0.0, (t - start) / duration));
  const double h0 = lift[i], h1 = land[i];
  // Rising from the height left to the peak, then falling to the height landed on: a foot
  // stepping up stays above the step until it is over it (the symmetric profile from the
  // lower height let the Go1 catch its toes on a riser).
  const double top = std::max(h0, h1) + clearance, from = s < 0.5 ? h0 : h1;
  return from + (top - from) * 4.0 * s * (1.0 - s);
}

}  // namespace galileo::legged
