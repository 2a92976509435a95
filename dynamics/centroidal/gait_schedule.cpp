// The `gait` schedule: a contact schedule becomes the phase sequence (issue: legged robots).
// From a centroidal model and a gait it writes one phase per contact mode with
//   - the centroidal dynamics, mesh and fixed duration;
//   - joint position limits (state bounds) and joint-rate limits (control bounds);
//   - swing feet unloaded and stance normal forces in [0, max_force] (control bounds);
//   - a legged_contact constraint: no slip and friction in stance, clearance in swing;
//   - on terrain with steppable regions, a region for every stance of every foot: the one
//     that holds the foot's nominal position (the home stance carried along the nominal base
//     path, at mid-stance; for a foot swinging at the start, the one it is aimed at), so
//     that choosing regions stays out of the NLP;
//   - a quadratic cost towards a nominal stance (base moving linearly from start to goal,
//     joints at home, weight-sharing forces, slow joints);
//   - the start state (at rest in the model's home pose, or a given state, e.g. the one an
//     MPC measured) and the goal (the start pose plus a displacement and a yaw, or a velocity
//     and a yaw rate held over the schedule; at rest there unless at_rest is false);
//   - a guess that interpolates the nominal motion.
// Gaits for four feet given in the order (front right, front left, rear right, rear left):
// stand, trot (diagonal pairs), pace (lateral pairs), bound (front, rear), pronk (all, then
// flight); for two feet (left, right): stand, walk (double support, left stance, double
// support, right stance); or an explicit list of stance sets by site name. Optional all-feet
// phases before (settle) and after (finish, e.g. a landing).
#include <algorithm>
#include <cmath>

#include "centroidal.hpp"
#include "galileo/core/error.hpp"
#include "legged/terrain.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::legged {
namespace {

// NaN entries (free) as nulls.
Config numbers(const std::vector<double>& v) {
  if (std::none_of(v.begin(), v.end(), [](double x) { return std::isnan(x); })) return Config::numbers(v);
  Config seq = Config::sequence();
  for (double x : v) seq.push_back(std::isnan(x) ? Config() : Config::number(x));
  return seq;
}

Config names(const std::vector<std::string>& v) {
  Config seq = Config::sequence();
  for (const auto& s : v) seq.push_back(Config::scalar(s));
  return seq;
}

// Stance sets, as contact indices, of one cycle of a named gait.
std::vector<std::vector<int>> pattern(const Config& gait, int feet) {
  const std::string g = gait.as_string();
  if (g == "stand") {
    std::vector<int> all(feet);
    for (int i = 0; i < feet; ++i) all[i] = i;
    return {all};
  }
  if (feet == 4) {
    if (g == "trot") return {{1, 2}, {0, 3}};
    if (g == "pace") return {{1, 3}, {0, 2}};
    if (g == "bound") return {{2, 3}, {0, 1}};
    if (g == "pronk") return {{0, 1, 2, 3}, {}};
  }
  if (feet == 2 && g == "walk") return {{0, 1}, {0}, {0, 1}, {1}};
  gait.fail("gait '" + g + "' is not known for " + std::to_string(feet) +
            " feet (four feet: stand, trot, pace, bound, pronk; two feet: stand, walk; or a list "
            "of stance sets)");
}

// Base pose (x, y, z, quaternion) at yaw.
std::vector<double> pose(const Eigen::Vector3d& p, double yaw) {
  return {p.x(), p.y(), p.z(), std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)};
}

// The problem's text from the parameters, for the model of params.dynamics.
Config write_gait(const Config& params, const CentroidalModel& model) {
  const Config& dyn_spec = params.at("dynamics");
  // The rigid body has foot positions where the centroidal model has joints, and foot
  // velocities where it has joint rates (its own layout: single_rigid_body.cpp).
  const bool srb = dyn_spec.at("type").as_string() == "single_rigid_body";
  const RobotModel& robot = model.robot();
  const int nc = model.num_contacts(), nj = robot.num_joints();
  const int n_tail = srb ? 3 * nc : nj;  // joints, or foot positions
  const int nu = model.num_contact_inputs() + n_tail;

  // The stance sets, in order.
  std::vector<std::vector<int>> stances;
  const Config& gait = params.at("gait");
  if (gait.is_sequence()) {
    for (std::size_t k = 0; k < gait.size(); ++k) {
      std::vector<int> set;
      for (const std::string& site : gait[k].as_strings()) {
        int found = -1;
        for (int i = 0; i < nc; ++i)
          if (robot.contacts[i].spec.site == site) found = i;
        if (found < 0) gait[k].fail("'" + site + "' is not one of the feet");
        set.push_back(found);
      }
      stances.push_back(set);
    }
  } else {
    const auto cycle = pattern(gait, nc);
    const int cycles = params.get("cycles", 1);
    if (cycles < 1) params.at("cycles").fail("cycles must be at least 1");
    for (int c = 0; c < cycles; ++c) stances.insert(stances.end(), cycle.begin(), cycle.end());
  }
  // Durations: one for every phase, or a list repeated along the stance sets (e.g. the
  // stance and flight times of a pronk).
  std::vector<double> cycle_durations{0.3};
  if (const Config* d = params.find("phase_duration"))
    cycle_durations = d->is_sequence() ? d->as_vector() : std::vector<double>{d->as_double()};
  for (double d : cycle_durations)
    if (!(d > 0)) params.at("phase_duration").fail("phase durations must be positive");
  std::vector<double> durations;
  for (std::size_t k = 0; k < stances.size(); ++k)
    durations.push_back(cycle_durations[k % cycle_durations.size()]);
  // All feet down for `settle` seconds first and `finish` seconds last (a landing).
  std::vector<int> all(nc);
  for (int i = 0; i < nc; ++i) all[i] = i;
  const double settle = params.get("settle", 0.05), finish = params.get("finish", 0.0);
  if (settle < 0 || finish < 0) params.fail("settle and finish must not be negative");
  if (settle > 0) {
    stances.insert(stances.begin(), all);
    durations.insert(durations.begin(), settle);
  }
  if (finish > 0) {
    stances.push_back(all);
    durations.push_back(finish);
  }

  // Start and goal.
  if (robot.home.empty()) params.fail("the robot model has no 'home' keyframe to start from");
  Eigen::Vector3d p0(robot.home[0], robot.home[1], robot.home[2]);
  std::vector<double> q0(robot.home.begin() + 7, robot.home.end());
  double yaw0 = 0.0;
  std::vector<double> start_state;  // all of it, when given
  bool start_position = false, start_yaw = false, feet_on_ground = false;
  if (const Config* s = params.find("start")) {
    if (const Config* p = s->find("position")) {
      const auto v = p->as_vector(3);
      p0 = Eigen::Vector3d(v[0], v[1], v[2]);
      start_position = true;
    }
    if (const Config* y = s->find("yaw")) {
      yaw0 = y->as_double();
      start_yaw = true;
    }
    // The nominal posture: given joints (or `home`, the keyframe's) win over a given
    // state's. An MPC's measured legs are mid-swing: as the posture they would lift the
    // nominal feet with them, cycle after cycle.
    const Config* q = s->find("joints");
    if (q != nullptr && !(q->is_scalar() && q->as_string() == "home")) q0 = q->as_vector(nj);
    if (const Config* x = s->find("state")) {
      start_state = x->as_vector(13 + n_tail);
      const double* qb = start_state.data() + 9;  // the base's yaw, from its quaternion
      if (!start_yaw) yaw0 = std::atan2(2 * (qb[0] * qb[3] + qb[1] * qb[2]), 1 - 2 * (qb[2] * qb[2] + qb[3] * qb[3]));
      if (!srb && q == nullptr) q0.assign(start_state.begin() + 13, start_state.end());
    }
    feet_on_ground = s->get("feet_on_ground", false);
    if (feet_on_ground && (!srb || start_state.empty()))
      s->at("feet_on_ground").fail("feet_on_ground applies to a given rigid-body state (start.state)");
  }
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
  double yaw_change = 0.0, yaw_rate = 0.0;
  bool at_rest = true;
  if (const Config* g = params.find("goal")) {
    if (const Config* d = g->find("displacement")) {
      const auto v = d->as_vector(3);
      displacement = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    if (const Config* v = g->find("velocity")) {
      const auto xy = v->as_vector(2);
      velocity = Eigen::Vector3d(xy[0], xy[1], 0.0);
    }
    yaw_change = g->get("yaw", 0.0);
    yaw_rate = g->get("yaw_rate", 0.0);
    at_rest = g->get("at_rest", true);
  }

  const double elapsed = params.get("first_phase_elapsed", 0.0);
  if (elapsed < 0) params.at("first_phase_elapsed").fail("first_phase_elapsed must not be negative");
  // Phases are named phase<first_phase_number + k>: an MPC numbers them by its gait clock,
  // so that a phase keeps its name from one horizon to the next (stage labels, warm starts).
  const int first_number = params.get("first_phase_number", 0);
  if (first_number < 0) params.at("first_phase_number").fail("first_phase_number must not be negative");
  auto phase_name = [first_number](std::size_t k) {
    return "phase" + std::to_string(first_number + static_cast<int>(k));
  };
  const double mu = params.get("friction", 0.7);
  const std::string cone = params.get("cone", "pyramid");
  const Terrain terrain = Terrain::from_config(params.find("terrain"));
  const double clearance = params.get("clearance", 0.08);
  const double weight = robot.total_mass * model.gravity().norm();
  const double fmax = params.get("max_force", 2.0 * weight);
  const double vmax = srb ? params.get("foot_velocity_limit", 5.0) : params.get("joint_velocity_limit", 20.0);
  const Config* reach = srb ? params.find("reach") : nullptr;
  const int segments = params.get("segments", 3), degree = params.get("degree", 3);
  // Controls of degree d by default: with piecewise-linear joint rates the stance feet's
  // no-slip conditions at d collocation points per segment over-determine the motion (every
  // example then hit the iteration limit).
  const int control_degree = params.get("control_degree", degree);
  // Weights are absolute (SI units squared inverse). Forces at 1e-2 N^-2 rather than 1e-4: the
  // lighter weight let forces chatter between collocation points and the Go1 pronk took 133
  // Ipopt iterations instead of 35.
  // The rigid body's feet weigh towards their footholds, its foot velocities towards zero.
  double w_mom = 1.0, w_pos = 100.0, w_rot = 100.0, w_joint = 1.0, w_force = 1e-2, w_rate = 1e-2;
  // The full kinematics' feet weigh nothing unless asked (legged_feet, below).
  double w_feet = srb ? 1.0 : 0.0;
  if (const Config* w = params.find("weights")) {
    w_mom = w->get("momentum", w_mom);
    w_pos = w->get("position", w_pos);
    w_rot = w->get("orientation", w_rot);
    w_force = w->get("force", w_force);
    if (srb) {
      w_feet = w->get("feet", w_feet);
      w_rate = w->get("foot_velocity", w_rate);
    } else {
      w_joint = w->get("joints", w_joint);
      w_rate = w->get("joint_rate", w_rate);
      w_feet = w->get("feet", w_feet);
    }
  }

  double total = 0;
  for (double d : durations) total += d;
  // A velocity goal in the start's heading frame becomes a displacement over the schedule.
  displacement += Eigen::AngleAxisd(yaw0, Eigen::Vector3d::UnitZ()) * velocity * total;
  const double yaw1 = yaw0 + yaw_change + yaw_rate * total;
  const Eigen::Vector3d v_avg = displacement / total;
  // Feet and CoM of the home stance, in the start's yaw frame relative to the base.
  std::vector<Eigen::Vector2d> foot_offset(nc);
  Eigen::Vector3d com_offset;
  {
    KinematicsData<double> kd(robot);
    const auto b = pose(Eigen::Vector3d::Zero(), 0.0);
    compute_kinematics(robot, b.data(), b.data() + 3, q0.data(), kd);
    for (int i = 0; i < nc; ++i) foot_offset[i] = contact_position(robot, kd, i).head<2>();
    com_offset = kd.com;
  }
  // From a given state: the base position (the rigid body's state holds its CoM).
  if (!start_state.empty() && !start_position) {
    p0 = Eigen::Vector3d(start_state[6], start_state[7], start_state[8]);
    if (srb) p0 -= Eigen::AngleAxisd(yaw0, Eigen::Vector3d::UnitZ()) * com_offset;
  }
  // The nominal base height: the start's, a number, or `home` (the keyframe's over the mean
  // ground of the feet, which climbs with them on steps), e.g. for an MPC that starts from a
  // measured state and should return to its standing height.
  bool home_height = false;
  if (const Config* h = params.find("height")) {
    if (h->is_scalar() && h->as_string() == "home") home_height = true;
    else p0.z() = h->as_double();
  }
  auto nominal_foot = [&](int i, double t) {
    const double s = t / total, yaw = yaw0 + s * (yaw1 - yaw0);
    const Eigen::Vector2d base = (p0 + s * displacement).head<2>();
    return Eigen::Vector2d(base + Eigen::Rotation2Dd(yaw) * foot_offset[i]);
  };
  // Per phase and foot: the steppable region of the stance it is in, lifts off from or lands
  // on (-1: flat ground). One region per stance: the foot does not slide.
  std::vector<double> t_start(stances.size() + 1, 0.0);
  for (std::size_t k = 0; k < stances.size(); ++k) t_start[k + 1] = t_start[k] + durations[k];
  auto in_stance = [&](std::size_t k, int i) {
    return std::find(stances[k].begin(), stances[k].end(), i) != stances[k].end();
  };
  std::vector<std::vector<int>> region(stances.size(), std::vector<int>(nc, -1));
  std::vector<std::vector<Eigen::Vector2d>> foothold(stances.size(), std::vector<Eigen::Vector2d>(nc));
  // A given state's stance foot is where it is, in its region or not (a foot an MPC measured
  // may have landed before a riser): no region is imposed on it. The full kinematics' feet
  // are where the state's kinematics puts them.
  std::vector<std::vector<bool>> given_foot(stances.size(), std::vector<bool>(nc, false));
  std::vector<Eigen::Vector2d> start_feet(nc);
  if (!start_state.empty() && srb) {
    for (int i = 0; i < nc; ++i) start_feet[i] = Eigen::Vector2d(start_state[13 + 3 * i], start_state[14 + 3 * i]);
  } else if (!start_state.empty()) {
    KinematicsData<double> kd(robot);
    compute_kinematics(robot, start_state.data() + 6, start_state.data() + 9, start_state.data() + 13, kd);
    for (int i = 0; i < nc; ++i) start_feet[i] = contact_position(robot, kd, i).head<2>();
  }
  // Where the feet swinging at the start are aimed (an MPC's last plan's landings): their
  // next stance keeps the region of that point. From the nominal path alone, a robot behind
  // or ahead of its command re-aims a swing over a riser midway, and the Go1 fell on steps.
  constexpr int kNotAimed = -2;
  std::vector<int> aimed_region(nc, kNotAimed);
  std::vector<bool> in_air(nc, false);  // never in stance in the schedule
  if (const Config* s = params.find("start"))
    if (const Config* targets = s->find("swing_targets")) {
      if (!targets->is_map()) targets->fail("swing_targets: a map {foot site: [x, y]}");
      std::vector<std::string> sites;
      for (int i = 0; i < nc; ++i) sites.push_back(robot.contacts[i].spec.site);
      for (const std::string& site : targets->keys()) {
        const Config& xy = targets->at(site);
        const auto it = std::find(sites.begin(), sites.end(), site);
        if (it == sites.end()) xy.fail("'" + site + "' is not one of the feet" + did_you_mean(site, sites));
        const int i = static_cast<int>(it - sites.begin());
        if (in_stance(0, i)) xy.fail("'" + site + "' is in stance at the start: only a swinging foot has a target");
        const auto aim = xy.as_vector(2);
        aimed_region[i] = terrain.region_for(Eigen::Vector2d(aim[0], aim[1]));
      }
    }
  for (int i = 0; i < nc; ++i) {
    bool landing = !in_stance(0, i);  // the next stance block is the current swing's landing
    for (std::size_t k = 0; k < stances.size();) {
      if (!in_stance(k, i)) {
        ++k;
        continue;
      }
      std::size_t e = k;
      while (e < stances.size() && in_stance(e, i)) ++e;
      // The first stance is where the foot starts (a rigid body's given feet are where they
      // are), the last where it ends.
      const double t = k == 0 ? 0.0 : e == stances.size() ? total : 0.5 * (t_start[k] + t_start[e]);
      Eigen::Vector2d xy = nominal_foot(i, t);
      const bool given = k == 0 && !start_state.empty();
      if (given) xy = start_feet[i];
      const int r = landing && aimed_region[i] != kNotAimed ? aimed_region[i] : terrain.region_for(xy);
      landing = false;
      // A nominal foothold off its region (in the gap before a riser) is moved into it: the
      // costs pulled a rigid body's swing foot towards the gap, over the riser's edge.
      if (r >= 0 && !given) xy = terrain.regions[r].inside(xy, terrain.margin);
      for (std::size_t j = k; j < e; ++j) {
        region[j][i] = r;
        foothold[j][i] = xy;
        given_foot[j][i] = given;
      }
      k = e;
    }
    in_air[i] = landing;
  }
  auto ground = [&](int r) { return r < 0 ? terrain.height : terrain.regions[r].height; };
  // The region under a foot in the air before the start (step -1) or after the end (+1): that
  // of its nominal position there, or the one it is aimed at if it never lands (-1: flat).
  auto beyond_region = [&](int i, int step) {
    if (step > 0 && in_air[i] && aimed_region[i] != kNotAimed) return aimed_region[i];
    return terrain.region_for(nominal_foot(i, step > 0 ? total : 0.0));
  };
  // The region a swinging foot left (step -1) or lands on (+1).
  auto swing_region = [&](std::size_t k, int i, int step) {
    for (std::ptrdiff_t j = static_cast<std::ptrdiff_t>(k); j >= 0 && j < static_cast<std::ptrdiff_t>(stances.size()); j += step)
      if (in_stance(j, i)) return region[j][i];
    return beyond_region(i, step);
  };

  // The nominal state at time t in phase k: the base on the line from start to goal, at the
  // average velocity; joints at home, or (rigid body) feet on their footholds, swing feet
  // between the one they left and the one they land on.
  auto foot_at = [&](std::size_t k, int i, double s) {
    auto hold = [&](std::ptrdiff_t j, int step) -> Eigen::Vector3d {
      for (; j >= 0 && j < static_cast<std::ptrdiff_t>(stances.size()); j += step)
        if (in_stance(j, i)) return {foothold[j][i].x(), foothold[j][i].y(), ground(region[j][i])};
      const Eigen::Vector2d xy = nominal_foot(i, step > 0 ? total : 0.0);
      return {xy.x(), xy.y(), ground(beyond_region(i, step))};
    };
    const auto kk = static_cast<std::ptrdiff_t>(k);
    Eigen::Vector3d p = in_stance(k, i) ? hold(kk, 1) : (1 - s) * hold(kk, -1) + s * hold(kk, 1);
    p.z() += robot.contacts[i].spec.radius;
    return p;
  };
  auto nominal_state = [&](double t, std::size_t k, double s_phase) {
    const double s = t / total, yaw = yaw0 + s * (yaw1 - yaw0);
    std::vector<double> x(6, 0.0);
    for (int i = 0; i < 3; ++i) x[i] = robot.total_mass * v_avg[i];
    Eigen::Vector3d p = p0 + s * displacement;
    if (home_height) {
      double ground_sum = 0.0;
      for (int i = 0; i < nc; ++i) ground_sum += foot_at(k, i, s_phase).z() - robot.contacts[i].spec.radius;
      p.z() = robot.home[2] + ground_sum / nc;
    }
    if (srb) p += Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * com_offset;
    const auto b = pose(p, yaw);
    x.insert(x.end(), b.begin(), b.end());
    if (!srb) {
      x.insert(x.end(), q0.begin(), q0.end());
      return x;
    }
    for (int i = 0; i < nc; ++i) {
      const Eigen::Vector3d f = foot_at(k, i, s_phase);
      x.insert(x.end(), {f.x(), f.y(), f.z()});
    }
    return x;
  };

  auto nominal_control = [&](const std::vector<int>& stance) {
    std::vector<double> u(nu, 0.0);
    for (int i : stance) u[model.contact_offset(i) + 2] = stance.empty() ? 0 : weight / stance.size();
    return u;
  };

  const SourceLocation& here = params.location();  // worked out from the parents once
  Config out = Config::map(here);
  Config phases = Config::sequence(here);
  Config boundary = Config::sequence(here);
  double t = 0.0;
  for (std::size_t k = 0; k < stances.size(); ++k) {
    const std::vector<int>& stance = stances[k];
    Config ph = Config::map(here);
    ph.set("name", phase_name(k));
    ph.set("dynamics", dyn_spec);
    ph.set("segments", static_cast<double>(segments));
    ph.set("degree", static_cast<double>(degree));
    ph.set("control_degree", static_cast<double>(control_degree));
    ph.set("duration", durations[k]);

    if (!srb) {
      std::vector<double> xl(13 + nj, kNaN), xu(13 + nj, kNaN);
      for (int j = 0; j < nj; ++j) {
        xl[13 + j] = robot.joints[j].lower;
        xu[13 + j] = robot.joints[j].upper;
      }
      Config sb = Config::map();
      sb.set("lower", numbers(xl));
      sb.set("upper", numbers(xu));
      ph.set("state_bounds", sb);
    }

    std::vector<double> ul(nu, 0.0), uh(nu, 0.0);
    for (int i : stance) {
      const int o = model.contact_offset(i);
      ul[o] = ul[o + 1] = -fmax;
      uh[o] = uh[o + 1] = fmax;
      uh[o + 2] = fmax;  // unilateral: 0 <= f_z <= max_force
      for (int a = 3; a < model.contact_inputs(i); ++a) {
        ul[o + a] = -fmax;
        uh[o + a] = fmax;
      }
    }
    // Joint rates within their limit; rigid-body feet still in stance, free in swing.
    for (int j = 0; j < n_tail; ++j) {
      const bool still = srb && in_stance(k, j / 3);
      ul[model.num_contact_inputs() + j] = still ? 0.0 : -vmax;
      uh[model.num_contact_inputs() + j] = still ? 0.0 : vmax;
    }
    Config cb = Config::map();
    cb.set("lower", numbers(ul));
    cb.set("upper", numbers(uh));
    ph.set("control_bounds", cb);

    std::vector<std::string> stance_names;
    for (int i : stance) stance_names.push_back(robot.contacts[i].spec.site);
    Config contact = Config::map();
    contact.set("type", "legged_contact");
    contact.set("stance", names(stance_names));
    contact.set("friction", mu);
    contact.set("cone", cone);
    contact.set("terrain_height", terrain.height);
    contact.set("clearance", clearance);
    Config footholds = Config::sequence(), swing = Config::sequence();
    for (int i = 0; i < nc && !terrain.flat(); ++i) {
      if (in_stance(k, i) && given_foot[k][i]) continue;
      if (in_stance(k, i)) {
        Config h = Config::map();
        h.set("foot", robot.contacts[i].spec.site);
        Config vs = Config::sequence();
        for (const Eigen::Vector2d& v : terrain.regions[region[k][i]].vertices)
          vs.push_back(numbers({v.x(), v.y()}));
        h.set("vertices", vs);
        h.set("margin", terrain.margin);
        footholds.push_back(h);
      } else {
        Config h = Config::map();
        h.set("foot", robot.contacts[i].spec.site);
        h.set("from", ground(swing_region(k, i, -1)));
        h.set("to", ground(swing_region(k, i, +1)));
        swing.push_back(h);
      }
    }
    if (footholds.size() > 0) contact.set("footholds", footholds);
    if (swing.size() > 0) contact.set("swing_heights", swing);
    // The swing profile runs over the whole contact phase: an MPC's first phase may have
    // begun `first_phase_elapsed` seconds before the schedule.
    const double before = k == 0 ? elapsed : 0.0;
    contact.set("start_time", t - before);
    contact.set("duration", durations[k] + before);
    if (reach) contact.set("reach", *reach);
    Config pcs = Config::sequence();
    pcs.push_back(contact);
    ph.set("path_constraints", pcs);

    std::vector<double> sw(6, w_mom);
    for (int i = 0; i < 3; ++i) sw.push_back(w_pos);
    for (int i = 0; i < 3; ++i) sw.push_back(w_rot);
    for (int j = 0; j < n_tail; ++j) sw.push_back(srb ? w_feet : w_joint);
    std::vector<double> cw(nu, w_force);
    for (int j = 0; j < n_tail; ++j) cw[model.num_contact_inputs() + j] = w_rate;
    Config cost = Config::map();
    cost.set("type", "quadratic");
    cost.set("state_weights", sw);
    // The base's reference is the nominal path's mid-phase point: of the constant references,
    // the one a base moving along that path at its velocity tracks best (the phase-end point
    // made an MPC's plans rush ahead, 0.8 m/s for a 0.5 m/s command). Feet: their footholds.
    cost.set("state_reference", nominal_state(t + 0.5 * durations[k], k, 1.0));
    cost.set("control_weights", cw);
    cost.set("control_reference", nominal_control(stance));
    if (!srb && w_feet > 0) {
      // The full kinematics' feet towards the rigid body's references: their footholds, a
      // swing foot's the one it lands on.
      Config feet_cost = Config::map(), targets = Config::sequence();
      std::vector<std::string> sites;
      for (int i = 0; i < nc; ++i) {
        sites.push_back(robot.contacts[i].spec.site);
        const Eigen::Vector3d f = foot_at(k, i, 1.0);
        targets.push_back(numbers({f.x(), f.y()}));
      }
      feet_cost.set("type", "legged_feet");
      feet_cost.set("feet", names(sites));
      feet_cost.set("targets", targets);
      feet_cost.set("weight", w_feet);
      Config costs = Config::sequence();
      costs.push_back(cost);
      costs.push_back(feet_cost);
      ph.set("running_cost", costs);
    } else {
      ph.set("running_cost", cost);
    }

    Config guess = Config::map();
    Config gx = Config::sequence(), gu = Config::sequence();
    gx.push_back(numbers(nominal_state(t, k, 0.0)));
    gx.push_back(numbers(nominal_state(t + durations[k], k, 1.0)));
    gu.push_back(numbers(nominal_control(stance)));
    gu.push_back(numbers(nominal_control(stance)));
    guess.set("state", gx);
    guess.set("control", gu);
    ph.set("guess", guess);

    if (k == 0) {  // the given state, or at rest in the nominal start
      std::vector<double> x0 = start_state;
      // An MPC's measured foot may still be in the air when its stance begins: it is taken
      // as landed on its region, at its measured xy (or where it is, if lower: before a riser).
      if (feet_on_ground)
        for (int i : stance)
          x0[15 + 3 * i] = std::min(x0[15 + 3 * i], ground(region[0][i]) + robot.contacts[i].spec.radius);
      if (x0.empty()) {
        x0 = nominal_state(0.0, 0, 0.0);
        std::fill(x0.begin(), x0.begin() + 6, 0.0);
      }
      ph.set("initial_state", numbers(x0));
    }
    if (k + 1 == stances.size() && at_rest) {  // at rest at the goal; joints or feet free
      std::vector<double> xf = nominal_state(total, k, 1.0);
      std::fill(xf.begin(), xf.begin() + 6, 0.0);
      std::fill(xf.begin() + 13, xf.end(), kNaN);
      ph.set("final_state", numbers(xf));
    }
    // Feet that swung in the previous phase land at this phase's start.
    if (k > 0) {
      std::vector<std::string> landing;
      for (int i : stance)
        if (std::find(stances[k - 1].begin(), stances[k - 1].end(), i) == stances[k - 1].end())
          landing.push_back(robot.contacts[i].spec.site);
      if (!landing.empty()) {
        Config td = Config::map();
        td.set("type", "legged_touchdown");
        td.set("feet", names(landing));
        std::vector<double> heights;
        for (const std::string& site : landing)
          for (int i = 0; i < nc; ++i)
            if (robot.contacts[i].spec.site == site) heights.push_back(ground(region[k][i]));
        td.set("heights", heights);
        Config pt = Config::map();
        pt.set("phase", phase_name(k));
        pt.set("at", "start");
        Config pts = Config::sequence();
        pts.push_back(pt);
        td.set("points", pts);
        boundary.push_back(td);
      }
    }
    phases.push_back(ph);
    t += durations[k];
  }
  out.set("phases", phases);
  if (boundary.size() > 0) out.set("boundary", boundary);
  return out;
}

// Building the robot model was a third of each MPC cycle's schedule (checks, tables, the
// model file's stat): it is kept while the dynamics spec's content is the same.
class GaitSchedule final : public Schedule {
 public:
  Config write(const Config& params) override {
    const Config& dyn_spec = params.at("dynamics");
    if (!dyn_spec.is_map()) dyn_spec.fail("dynamics: a legged dynamics spec {type: centroidal, ...}");
    if (model_ != nullptr && spec_.same_content(dyn_spec)) {
      dyn_spec.mark_used();  // a spec that passed the check below
      return write_gait(params, *model_);
    }
    model_.reset();
    const std::string dyn_type = dyn_spec.at("type").as_string();
    if (dyn_type != "centroidal" && dyn_type != "single_rigid_body")
      dyn_spec.at("type").fail("the gait schedule needs type: centroidal or single_rigid_body");
    auto model = std::make_unique<const CentroidalModel>(CentroidalModel::from_config(dyn_spec));
    dyn_spec.check_all_used();  // nothing else reads it: a spec kept is a spec checked
    spec_ = dyn_spec.clone();
    model_ = std::move(model);
    return write_gait(params, *model_);
  }

 private:
  Config spec_;
  std::unique_ptr<const CentroidalModel> model_;
};

}  // namespace

std::shared_ptr<Schedule> make_gait_schedule() { return std::make_shared<GaitSchedule>(); }

}  // namespace galileo::legged
