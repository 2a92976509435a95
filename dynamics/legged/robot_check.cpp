#include "galileo/legged/robot_check.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "galileo/legged/kinematics.hpp"

namespace galileo::legged {
namespace {

using Result = RobotCheck::Result;

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

void append(std::string* list, const std::string& item) {
  *list += (list->empty() ? "" : "; ") + item;
}

RobotCheck masses(const RobotModel& r) {
  RobotCheck c{"masses and inertias", Result::kPass, ""};
  std::string bad;
  for (const RobotModel::Body& b : r.bodies) {
    if (b.mass < 0) append(&bad, b.name + format(" has mass %g kg", b.mass));
    if (b.mass <= 0) continue;
    // Principal moments: positive, and each at most the sum of the other two.
    const Eigen::Vector3d e =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b.inertia).eigenvalues();
    if (!(e[0] > 0) || e[2] > (e[0] + e[1]) * (1 + 1e-9))
      append(&bad, b.name + format(" has principal inertias %g, %g, %g kg m^2", e[0], e[1], e[2]));
  }
  if (!(r.total_mass > 0)) append(&bad, format("the total mass is %g kg", r.total_mass));
  if (!bad.empty()) {
    c.result = Result::kFail;
    c.detail = bad;
  } else {
    c.detail =
        format("%.3f kg over %.0f bodies", r.total_mass, static_cast<double>(r.bodies.size()));
  }
  return c;
}

RobotCheck home_keyframe(const RobotModel& r, const RobotCheckOptions& o) {
  RobotCheck c{"home keyframe", Result::kPass, ""};
  if (r.home.empty()) {
    c.result = o.closed_loop ? Result::kFail : Result::kWarn;
    c.detail = "no keyframe named 'home': the gait and the closed loop start from it";
    return c;
  }
  const double n = std::sqrt(r.home[3] * r.home[3] + r.home[4] * r.home[4] + r.home[5] * r.home[5] +
                             r.home[6] * r.home[6]);
  if (std::fabs(n - 1) > 1e-6) {
    c.result = Result::kFail;
    c.detail = format("the base quaternion (qpos 3-6) has norm %.6f, not 1", n);
    return c;
  }
  c.detail = format("base at (%.3f, %.3f, %.3f) m", r.home[0], r.home[1], r.home[2]);
  return c;
}

RobotCheck joint_limits(const RobotModel& r) {
  RobotCheck c{"joint limits around home", Result::kPass, ""};
  if (r.home.empty()) {
    c.result = Result::kWarn;
    c.detail = "not checked: no home keyframe";
    return c;
  }
  std::string bad;
  int limited = 0;
  for (int k = 0; k < r.num_joints(); ++k) {
    const RobotModel::Joint& j = r.joints[k];
    if (!std::isfinite(j.lower) && !std::isfinite(j.upper)) continue;
    ++limited;
    const double q = r.home[7 + k];
    if (q < j.lower - 1e-9 || q > j.upper + 1e-9)
      append(&bad, j.name + format(" is at %.4f rad, outside [%.4f, %.4f]", q, j.lower, j.upper));
  }
  if (!bad.empty()) {
    c.result = Result::kFail;
    c.detail = bad;
  } else {
    c.detail = format("%.0f limited joints, home inside every range", limited);
  }
  return c;
}

RobotCheck contacts_on_ground(const RobotModel& r, const RobotCheckOptions& o) {
  RobotCheck c{"contacts on the ground at home", Result::kPass, ""};
  if (r.contacts.empty()) {
    c.detail = "no contacts named";
    return c;
  }
  if (r.home.empty()) {
    c.result = Result::kWarn;
    c.detail = "not checked: no home keyframe";
    return c;
  }
  KinematicsData<double> d(r);
  compute_kinematics(r, r.home.data(), r.home.data() + 3, r.home.data() + 7, d);
  std::string bad;
  bool below = false;
  double worst = 0, lo = kInfinity, hi = -kInfinity;
  for (int i = 0; i < static_cast<int>(r.contacts.size()); ++i) {
    const ContactSpec& s = r.contacts[i].spec;
    const double z = contact_position(r, d, i).z();
    const bool flat = s.type == ContactType::kFlat;
    // A point foot's sphere touches the ground with its site `radius` above it; a sole's
    // centre lies on it, its normal up.
    const double gap = flat ? z : z - s.radius;
    lo = std::min(lo, gap);
    hi = std::max(hi, gap);
    worst = std::max(worst, std::fabs(gap));
    if (std::fabs(gap) > o.ground_tolerance) {
      below = below || gap < 0;
      const char* how = gap < 0 ? " is %.4f m below the ground" : " is %.4f m above the ground";
      append(&bad, s.site + format(how, std::fabs(gap)) +
                       (flat ? format(" (sole centre at z = %.4f)", z)
                             : format(" (site at z = %.4f, radius %.4f)", z, s.radius)));
    }
    if (flat) {
      const double tilt = std::acos(std::clamp(contact_rotation(r, d, i)(2, 2), -1.0, 1.0));
      if (tilt > o.ground_tilt) {
        below = true;  // a tilted sole's edge is in the ground
        append(&bad, s.site + format(" is tilted %.3f rad from flat", tilt));
      }
    }
  }
  if (bad.empty()) {
    c.detail = format("%.0f contacts within %.4f m of z = 0",
                      static_cast<double>(r.contacts.size()), worst);
    return c;
  }
  // Feet in the ground are never meant; feet in the air may be (a robot held up), offline.
  c.result = below || o.closed_loop ? Result::kFail : Result::kWarn;
  c.detail = bad;
  // One offset for all: the keyframe's base height is off by it.
  if (hi - lo <= o.ground_tolerance)
    c.detail += format("; a home base height of %.4f m puts them on it", r.home[2] - (lo + hi) / 2);
  const bool no_radius = std::all_of(r.contacts.begin(), r.contacts.end(), [](const auto& k) {
    return k.spec.type == ContactType::kPoint && k.spec.radius == 0.0;
  });
  if (lo > 0 && no_radius) c.detail += " (or the feet need their sphere's radius)";
  return c;
}

RobotCheck motors(const RobotModel& r, const RobotCheckOptions& o) {
  RobotCheck c{"torque motors", Result::kPass, ""};
  std::string none, servo;
  for (const RobotModel::Joint& j : r.joints) {
    if (j.drive == RobotModel::Joint::Drive::kNone) append(&none, j.name);
    if (j.drive == RobotModel::Joint::Drive::kServo) append(&servo, j.name);
  }
  if (none.empty() && servo.empty()) {
    c.detail = format("every one of %.0f joints", static_cast<double>(r.joints.size()));
    return c;
  }
  c.result = o.closed_loop ? Result::kFail : Result::kWarn;
  if (!none.empty()) c.detail = "no actuator: " + none;
  if (!servo.empty())
    append(&c.detail,
           "a servo, not a torque <motor> (the whole-body controller commands torques): " + servo);
  return c;
}

}  // namespace

std::vector<RobotCheck> check_robot(const RobotModel& robot, const RobotCheckOptions& options) {
  return {masses(robot), home_keyframe(robot, options), joint_limits(robot),
          contacts_on_ground(robot, options), motors(robot, options)};
}

const char* to_string(RobotCheck::Result r) {
  switch (r) {
    case Result::kPass:
      return "pass";
    case Result::kWarn:
      return "warn";
    case Result::kFail:
      return "fail";
  }
  return "?";
}

std::string failures(const std::vector<RobotCheck>& checks) {
  std::string out;
  for (const RobotCheck& c : checks)
    if (c.result == Result::kFail) out += (out.empty() ? "" : "\n") + c.name + ": " + c.detail;
  return out;
}

}  // namespace galileo::legged
