#include "galileo/legged/gait.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "galileo/core/error.hpp"
#include "galileo/legged/kinematics.hpp"
#include "gait_detail.hpp"

namespace galileo::legged {
namespace {

using detail::all_feet;
using detail::contains;
using detail::first_stance;
using detail::has_phases;

// The phases in order: the cycles between the all-feet settle and finish phases. Durations
// repeat along the cycles' stance sets.
struct PhaseSequence {
  std::vector<std::vector<int>> stances;
  std::vector<double> durations;
};

PhaseSequence phase_sequence(const GaitRequest& r, int feet) {
  PhaseSequence seq;
  for (int c = 0; c < r.cycles; ++c)
    seq.stances.insert(seq.stances.end(), r.gait.begin(), r.gait.end());
  for (std::size_t k = 0; k < seq.stances.size(); ++k)
    seq.durations.push_back(r.phase_duration[k % r.phase_duration.size()]);
  if (r.settle > 0) {
    seq.stances.insert(seq.stances.begin(), all_feet(feet));
    seq.durations.insert(seq.durations.begin(), r.settle);
  }
  if (r.finish > 0) {
    seq.stances.push_back(all_feet(feet));
    seq.durations.push_back(r.finish);
  }
  return seq;
}

// ---- Checking a request built in code (read_gait_request's are checked where they are read) ----

void check(const GaitRequest& r, const CentroidalModel& model) {
  const int nc = model.num_contacts(), nj = model.robot().num_joints();
  const auto need = [](bool ok, const std::string& what) {
    if (!ok) throw Error("gait request: " + what);
  };
  for (const auto& set : r.gait)
    for (int i : set)
      need(i >= 0 && i < nc, "stance sets hold contact indices in [0, " + std::to_string(nc) + ")");
  need(r.cycles >= 1, "cycles must be at least 1");
  need(static_cast<double>(r.cycles) * r.gait.size() <= GaitRequest::kMaxPhases,
       "cycles x the gait's phases must be at most " + std::to_string(GaitRequest::kMaxPhases));
  need(!r.phase_duration.empty(), "phase_duration: a duration or a non-empty list of them");
  for (double d : r.phase_duration) need(d > 0, "phase durations must be positive");
  need(r.settle >= 0 && r.finish >= 0, "settle and finish must not be negative");
  need(has_phases(r), "no phases: the gait is empty and there is no settle or finish phase");
  need(r.first_phase_elapsed >= 0, "first_phase_elapsed must not be negative");
  need(r.first_phase_number >= 0, "first_phase_number must not be negative");
  need(!model.robot().home.empty(), "the robot model has no 'home' keyframe to start from");
  need(r.start.joints.empty() || static_cast<int>(r.start.joints.size()) == nj,
       "start.joints: one per joint (" + std::to_string(nj) + ")");
  const int nx = 13 + (r.rigid_body ? 3 * nc : nj);
  need(r.start.state.empty() || static_cast<int>(r.start.state.size()) == nx,
       "start.state: " + std::to_string(nx) + " numbers");
  need(!r.start.feet_on_ground || (r.rigid_body && !r.start.state.empty()),
       "feet_on_ground applies to a given rigid-body state (start.state)");
  const std::vector<int> stance = first_stance(r, nc);
  for (const auto& target : r.start.swing_targets)
    need(target.first >= 0 && target.first < nc && !contains(stance, target.first),
         "swing_targets: only a foot swinging at the start has a target");
  const bool reach_ok = std::all_of(r.reach.begin(), r.reach.end(), [](double v) { return v > 0; });
  need(r.reach.empty() || (r.reach.size() == 3 && reach_ok),
       "reach: three positive half sizes (m)");
}

// ---- Writing ----

// NaN entries (free) as nulls.
Config numbers(const std::vector<double>& v) {
  if (std::none_of(v.begin(), v.end(), [](double x) { return std::isnan(x); }))
    return Config::numbers(v);
  Config seq = Config::sequence();
  for (double x : v) seq.push_back(std::isnan(x) ? Config() : Config::number(x));
  return seq;
}

Config names(const std::vector<std::string>& v) {
  Config seq = Config::sequence();
  for (const auto& s : v) seq.push_back(Config::scalar(s));
  return seq;
}

// Base pose (x, y, z, quaternion) at yaw.
std::vector<double> pose(const Eigen::Vector3d& p, double yaw) {
  return {p.x(), p.y(), p.z(), std::cos(yaw / 2), 0.0, 0.0, std::sin(yaw / 2)};
}

// The problem's text from a request: the nominal motion and the footholds are worked out
// once, then each phase's parts are written from them.
class GaitWriter {
 public:
  GaitWriter(const GaitRequest& r, const CentroidalModel& model);
  Config write(const SourceLocation& here) const;

 private:
  void plan_path();
  void choose_regions();
  std::vector<Eigen::Vector2d> start_feet() const;
  std::vector<int> aimed_regions() const;

  std::string phase_name(std::size_t k) const {
    return "phase" + std::to_string(r_.first_phase_number + static_cast<int>(k));
  }
  bool in_stance(std::size_t k, int i) const { return contains(stances_[k], i); }
  double ground(int region) const {
    return region < 0 ? terrain_.height : terrain_.regions[region].height;
  }
  Eigen::Vector2d nominal_foot(int i, double t) const;
  int beyond_region(int i, int step) const;
  int swing_region(std::size_t k, int i, int step) const;
  Eigen::Vector3d foot_at(std::size_t k, int i, double s) const;
  std::vector<double> nominal_state(double t, std::size_t k, double s_phase) const;
  std::vector<double> nominal_control(const std::vector<int>& stance) const;

  Config phase(std::size_t k, double t, const SourceLocation& here) const;
  Config state_bounds() const;
  Config control_bounds(std::size_t k) const;
  Config contact(std::size_t k, double t) const;
  void terrain_rows(std::size_t k, Config* footholds, Config* swing) const;
  Config running_cost(std::size_t k, double t) const;
  Config guess(std::size_t k, double t) const;
  std::vector<double> initial_state() const;
  std::vector<double> final_state() const;
  Config touchdown(std::size_t k) const;

  static constexpr int kNotAimed = -2;

  const GaitRequest& r_;
  const CentroidalModel& model_;
  const RobotModel& robot_;
  const Terrain& terrain_;
  const bool srb_;
  const int nc_, nj_, n_tail_, nu_;  // n_tail_: joints, or foot positions
  std::vector<std::vector<int>> stances_;
  std::vector<double> durations_, t_start_;
  double total_ = 0.0;
  double weight_, fmax_;
  // The nominal path: the base from p0_ at yaw0_ to p0_ + displacement_ at yaw1_, the
  // posture q0_; the home stance's feet and CoM in the start's yaw frame, from the base.
  Eigen::Vector3d p0_, displacement_, v_avg_, com_offset_;
  double yaw0_ = 0.0, yaw1_ = 0.0;
  std::vector<double> q0_;
  std::vector<Eigen::Vector2d> foot_offset_;
  // Per phase and foot: the steppable region of the stance it is in, lifts off from or
  // lands on (-1: flat ground), its foothold, and whether that is a given state's.
  std::vector<std::vector<int>> region_;
  std::vector<std::vector<Eigen::Vector2d>> foothold_;
  std::vector<std::vector<bool>> given_foot_;
  std::vector<int> aimed_region_;  // per foot swinging at the start, or kNotAimed
  std::vector<bool> in_air_;       // never in stance in the schedule
};

GaitWriter::GaitWriter(const GaitRequest& r, const CentroidalModel& model)
    : r_(r),
      model_(model),
      robot_(model.robot()),
      terrain_(r.terrain),
      srb_(r.rigid_body),
      nc_(model.num_contacts()),
      nj_(model.robot().num_joints()),
      n_tail_(r.rigid_body ? 3 * nc_ : nj_),
      nu_(model.num_contact_inputs() + n_tail_) {
  PhaseSequence seq = phase_sequence(r, nc_);
  stances_ = std::move(seq.stances);
  durations_ = std::move(seq.durations);
  t_start_.assign(stances_.size() + 1, 0.0);
  for (std::size_t k = 0; k < stances_.size(); ++k) t_start_[k + 1] = t_start_[k] + durations_[k];
  for (double d : durations_) total_ += d;
  weight_ = robot_.total_mass * model.gravity().norm();
  fmax_ = std::isnan(r.max_force) ? 2.0 * weight_ : r.max_force;
  plan_path();
  choose_regions();
}

// The start (the home pose, or what the request or its state gives), the goal and the
// home stance's offsets.
void GaitWriter::plan_path() {
  const GaitStart& start = r_.start;
  const std::vector<double>& x = start.state;
  const bool start_position = !start.position.hasNaN();
  p0_ = start_position ? start.position
                       : Eigen::Vector3d(robot_.home[0], robot_.home[1], robot_.home[2]);
  q0_.assign(robot_.home.begin() + 7, robot_.home.end());
  if (!start.joints.empty())
    q0_ = start.joints;
  else if (!x.empty() && !srb_)
    q0_.assign(x.begin() + 13, x.end());
  yaw0_ = std::isnan(start.yaw) ? 0.0 : start.yaw;
  if (!x.empty() && std::isnan(start.yaw)) {
    const double* qb = x.data() + 9;  // the base's yaw, from its quaternion
    yaw0_ =
        std::atan2(2 * (qb[0] * qb[3] + qb[1] * qb[2]), 1 - 2 * (qb[2] * qb[2] + qb[3] * qb[3]));
  }
  // A velocity goal in the start's heading frame becomes a displacement over the schedule.
  const Eigen::Vector3d velocity(r_.goal.velocity.x(), r_.goal.velocity.y(), 0.0);
  displacement_ = r_.goal.displacement;
  displacement_ += Eigen::AngleAxisd(yaw0_, Eigen::Vector3d::UnitZ()) * velocity * total_;
  yaw1_ = yaw0_ + r_.goal.yaw + r_.goal.yaw_rate * total_;
  v_avg_ = displacement_ / total_;
  foot_offset_.resize(nc_);
  {
    KinematicsData<double> kd(robot_);
    const auto b = pose(Eigen::Vector3d::Zero(), 0.0);
    compute_kinematics(robot_, b.data(), b.data() + 3, q0_.data(), kd);
    for (int i = 0; i < nc_; ++i) foot_offset_[i] = contact_position(robot_, kd, i).head<2>();
    com_offset_ = kd.com;
  }
  // From a given state: the base position (the rigid body's state holds its CoM).
  if (!x.empty() && !start_position) {
    p0_ = Eigen::Vector3d(x[6], x[7], x[8]);
    if (srb_) p0_ -= Eigen::AngleAxisd(yaw0_, Eigen::Vector3d::UnitZ()) * com_offset_;
  }
  if (!std::isnan(r_.height)) p0_.z() = r_.height;
}

// A given state's stance foot is where it is, in its region or not (a foot an MPC measured
// may have landed before a riser): no region is imposed on it. The full kinematics' feet
// are where the state's kinematics puts them.
std::vector<Eigen::Vector2d> GaitWriter::start_feet() const {
  const std::vector<double>& x = r_.start.state;
  std::vector<Eigen::Vector2d> feet(nc_);
  if (!x.empty() && srb_) {
    for (int i = 0; i < nc_; ++i) feet[i] = Eigen::Vector2d(x[13 + 3 * i], x[14 + 3 * i]);
  } else if (!x.empty()) {
    KinematicsData<double> kd(robot_);
    compute_kinematics(robot_, x.data() + 6, x.data() + 9, x.data() + 13, kd);
    for (int i = 0; i < nc_; ++i) feet[i] = contact_position(robot_, kd, i).head<2>();
  }
  return feet;
}

// Where the feet swinging at the start are aimed (an MPC's last plan's landings): their
// next stance keeps the region of that point. From the nominal path alone, a robot behind
// or ahead of its command re-aims a swing over a riser midway, and the Go1 fell on steps.
std::vector<int> GaitWriter::aimed_regions() const {
  std::vector<int> aimed(nc_, kNotAimed);
  for (const auto& [i, xy] : r_.start.swing_targets) aimed[i] = terrain_.region_for(xy);
  return aimed;
}

// One region per stance (the foot does not slide): the one holding the foot's nominal
// position at mid-stance; the first stance is where the foot starts (a rigid body's given
// feet are where they are), the last where it ends.
void GaitWriter::choose_regions() {
  const std::size_t n = stances_.size();
  region_.assign(n, std::vector<int>(nc_, -1));
  foothold_.assign(n, std::vector<Eigen::Vector2d>(nc_));
  given_foot_.assign(n, std::vector<bool>(nc_, false));
  const std::vector<Eigen::Vector2d> feet = start_feet();
  aimed_region_ = aimed_regions();
  in_air_.assign(nc_, false);
  for (int i = 0; i < nc_; ++i) {
    bool landing = !in_stance(0, i);  // the next stance block is the current swing's landing
    for (std::size_t k = 0; k < n;) {
      if (!in_stance(k, i)) {
        ++k;
        continue;
      }
      std::size_t e = k;
      while (e < n && in_stance(e, i)) ++e;
      const double t = k == 0 ? 0.0 : e == n ? total_ : 0.5 * (t_start_[k] + t_start_[e]);
      Eigen::Vector2d xy = nominal_foot(i, t);
      const bool given = k == 0 && !r_.start.state.empty();
      if (given) xy = feet[i];
      const int r =
          landing && aimed_region_[i] != kNotAimed ? aimed_region_[i] : terrain_.region_for(xy);
      landing = false;
      // A nominal foothold off its region (in the gap before a riser) is moved into it: the
      // costs pulled a rigid body's swing foot towards the gap, over the riser's edge.
      if (r >= 0 && !given) xy = terrain_.regions[r].inside(xy, terrain_.margin);
      for (std::size_t j = k; j < e; ++j) {
        region_[j][i] = r;
        foothold_[j][i] = xy;
        given_foot_[j][i] = given;
      }
      k = e;
    }
    in_air_[i] = landing;
  }
}

Eigen::Vector2d GaitWriter::nominal_foot(int i, double t) const {
  const double s = t / total_, yaw = yaw0_ + s * (yaw1_ - yaw0_);
  const Eigen::Vector2d base = (p0_ + s * displacement_).head<2>();
  return Eigen::Vector2d(base + Eigen::Rotation2Dd(yaw) * foot_offset_[i]);
}

// The region under a foot in the air before the start (step -1) or after the end (+1): that
// of its nominal position there, or the one it is aimed at if it never lands (-1: flat).
int GaitWriter::beyond_region(int i, int step) const {
  if (step > 0 && in_air_[i] && aimed_region_[i] != kNotAimed) return aimed_region_[i];
  return terrain_.region_for(nominal_foot(i, step > 0 ? total_ : 0.0));
}

// The region a swinging foot left (step -1) or lands on (+1).
int GaitWriter::swing_region(std::size_t k, int i, int step) const {
  const auto n = static_cast<std::ptrdiff_t>(stances_.size());
  for (auto j = static_cast<std::ptrdiff_t>(k); j >= 0 && j < n; j += step)
    if (in_stance(j, i)) return region_[j][i];
  return beyond_region(i, step);
}

// A foot at fraction s of phase k: on its foothold, or a swing foot between the one it left
// and the one it lands on.
Eigen::Vector3d GaitWriter::foot_at(std::size_t k, int i, double s) const {
  auto hold = [&](std::ptrdiff_t j, int step) -> Eigen::Vector3d {
    for (; j >= 0 && j < static_cast<std::ptrdiff_t>(stances_.size()); j += step)
      if (in_stance(j, i)) return {foothold_[j][i].x(), foothold_[j][i].y(), ground(region_[j][i])};
    const Eigen::Vector2d xy = nominal_foot(i, step > 0 ? total_ : 0.0);
    return {xy.x(), xy.y(), ground(beyond_region(i, step))};
  };
  const auto kk = static_cast<std::ptrdiff_t>(k);
  Eigen::Vector3d p = in_stance(k, i) ? hold(kk, 1) : (1 - s) * hold(kk, -1) + s * hold(kk, 1);
  p.z() += robot_.contacts[i].spec.radius;
  return p;
}

// The nominal state at time t in phase k: the base on the line from start to goal, at the
// average velocity; joints at home, or (rigid body) feet on their footholds, swing feet
// between the one they left and the one they land on.
std::vector<double> GaitWriter::nominal_state(double t, std::size_t k, double s_phase) const {
  const double s = t / total_, yaw = yaw0_ + s * (yaw1_ - yaw0_);
  std::vector<double> x(6, 0.0);
  for (int i = 0; i < 3; ++i) x[i] = robot_.total_mass * v_avg_[i];
  Eigen::Vector3d p = p0_ + s * displacement_;
  if (r_.home_height) {
    double ground_sum = 0.0;
    for (int i = 0; i < nc_; ++i)
      ground_sum += foot_at(k, i, s_phase).z() - robot_.contacts[i].spec.radius;
    p.z() = robot_.home[2] + ground_sum / nc_;
  }
  if (srb_) p += Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * com_offset_;
  const auto b = pose(p, yaw);
  x.insert(x.end(), b.begin(), b.end());
  if (!srb_) {
    x.insert(x.end(), q0_.begin(), q0_.end());
    return x;
  }
  for (int i = 0; i < nc_; ++i) {
    const Eigen::Vector3d f = foot_at(k, i, s_phase);
    x.insert(x.end(), {f.x(), f.y(), f.z()});
  }
  return x;
}

// The weight shared by the stance feet.
std::vector<double> GaitWriter::nominal_control(const std::vector<int>& stance) const {
  std::vector<double> u(nu_, 0.0);
  for (int i : stance)
    u[model_.contact_offset(i) + 2] = stance.empty() ? 0 : weight_ / stance.size();
  return u;
}

Config GaitWriter::write(const SourceLocation& here) const {
  Config out = Config::map(here);
  Config phases = Config::sequence(here);
  Config boundary = Config::sequence(here);
  double t = 0.0;
  for (std::size_t k = 0; k < stances_.size(); ++k) {
    phases.push_back(phase(k, t, here));
    // Feet that swung in the previous phase land at this phase's start.
    if (k > 0) {
      Config td = touchdown(k);
      if (!td.is_null()) boundary.push_back(td);
    }
    t += durations_[k];
  }
  out.set("phases", phases);
  if (boundary.size() > 0) out.set("boundary", boundary);
  return out;
}

Config GaitWriter::phase(std::size_t k, double t, const SourceLocation& here) const {
  Config ph = Config::map(here);
  ph.set("name", phase_name(k));
  ph.set("dynamics", r_.dynamics);
  ph.set("segments", static_cast<double>(r_.segments));
  ph.set("degree", static_cast<double>(r_.degree));
  ph.set("control_degree", static_cast<double>(r_.control_degree.value_or(r_.degree)));
  ph.set("duration", durations_[k]);
  if (!srb_) ph.set("state_bounds", state_bounds());
  ph.set("control_bounds", control_bounds(k));
  Config pcs = Config::sequence();
  pcs.push_back(contact(k, t));
  ph.set("path_constraints", pcs);
  ph.set("running_cost", running_cost(k, t));
  ph.set("guess", guess(k, t));
  if (k == 0) ph.set("initial_state", numbers(initial_state()));
  if (k + 1 == stances_.size() && r_.goal.at_rest) ph.set("final_state", numbers(final_state()));
  return ph;
}

// Joint position limits; the rest of the state is free.
Config GaitWriter::state_bounds() const {
  std::vector<double> xl(13 + nj_, kNaN), xu(13 + nj_, kNaN);
  for (int j = 0; j < nj_; ++j) {
    xl[13 + j] = robot_.joints[j].lower;
    xu[13 + j] = robot_.joints[j].upper;
  }
  Config sb = Config::map();
  sb.set("lower", numbers(xl));
  sb.set("upper", numbers(xu));
  return sb;
}

// Stance forces within max_force, normal ones unilateral; swing feet unloaded. Joint rates
// within their limit; rigid-body feet still in stance, free in swing.
Config GaitWriter::control_bounds(std::size_t k) const {
  std::vector<double> ul(nu_, 0.0), uh(nu_, 0.0);
  for (int i : stances_[k]) {
    const int o = model_.contact_offset(i);
    ul[o] = ul[o + 1] = -fmax_;
    uh[o] = uh[o + 1] = fmax_;
    uh[o + 2] = fmax_;  // unilateral: 0 <= f_z <= max_force
    for (int a = 3; a < model_.contact_inputs(i); ++a) {
      ul[o + a] = -fmax_;
      uh[o + a] = fmax_;
    }
  }
  const double vmax = srb_ ? r_.foot_velocity_limit : r_.joint_velocity_limit;
  for (int j = 0; j < n_tail_; ++j) {
    const bool still = srb_ && in_stance(k, j / 3);
    ul[model_.num_contact_inputs() + j] = still ? 0.0 : -vmax;
    uh[model_.num_contact_inputs() + j] = still ? 0.0 : vmax;
  }
  Config cb = Config::map();
  cb.set("lower", numbers(ul));
  cb.set("upper", numbers(uh));
  return cb;
}

Config GaitWriter::contact(std::size_t k, double t) const {
  std::vector<std::string> stance_names;
  for (int i : stances_[k]) stance_names.push_back(robot_.contacts[i].spec.site);
  Config contact = Config::map();
  contact.set("type", "legged_contact");
  contact.set("stance", names(stance_names));
  contact.set("friction", r_.friction);
  contact.set("cone", r_.cone);
  contact.set("terrain_height", terrain_.height);
  contact.set("clearance", r_.clearance);
  Config footholds = Config::sequence(), swing = Config::sequence();
  terrain_rows(k, &footholds, &swing);
  if (footholds.size() > 0) contact.set("footholds", footholds);
  if (swing.size() > 0) contact.set("swing_heights", swing);
  // The swing profile runs over the whole contact phase: an MPC's first phase may have
  // begun `first_phase_elapsed` seconds before the schedule.
  const double before = k == 0 ? r_.first_phase_elapsed : 0.0;
  contact.set("start_time", t - before);
  contact.set("duration", durations_[k] + before);
  if (!r_.reach.empty()) contact.set("reach", r_.reach);
  return contact;
}

// On steppable regions: each stance foot's region (but a given state's), each swing foot's
// ground heights it leaves and lands on.
void GaitWriter::terrain_rows(std::size_t k, Config* footholds, Config* swing) const {
  for (int i = 0; i < nc_ && !terrain_.flat(); ++i) {
    if (in_stance(k, i) && given_foot_[k][i]) continue;
    Config h = Config::map();
    h.set("foot", robot_.contacts[i].spec.site);
    if (in_stance(k, i)) {
      Config vs = Config::sequence();
      for (const Eigen::Vector2d& v : terrain_.regions[region_[k][i]].vertices)
        vs.push_back(numbers({v.x(), v.y()}));
      h.set("vertices", vs);
      h.set("margin", terrain_.margin);
      footholds->push_back(h);
    } else {
      h.set("from", ground(swing_region(k, i, -1)));
      h.set("to", ground(swing_region(k, i, +1)));
      swing->push_back(h);
    }
  }
}

// A quadratic cost towards the nominal state and control; for the full kinematics with
// weighted feet, a legged_feet cost too.
Config GaitWriter::running_cost(std::size_t k, double t) const {
  const GaitWeights& w = r_.weights;
  const double w_feet = std::isnan(w.feet) ? (srb_ ? 1.0 : 0.0) : w.feet;
  std::vector<double> sw(6, w.momentum);
  for (int i = 0; i < 3; ++i) sw.push_back(w.position);
  for (int i = 0; i < 3; ++i) sw.push_back(w.orientation);
  for (int j = 0; j < n_tail_; ++j) sw.push_back(srb_ ? w_feet : w.joints);
  std::vector<double> cw(nu_, w.force);
  for (int j = 0; j < n_tail_; ++j)
    cw[model_.num_contact_inputs() + j] = srb_ ? w.foot_velocity : w.joint_rate;
  Config cost = Config::map();
  cost.set("type", "quadratic");
  cost.set("state_weights", sw);
  // The base's reference is the nominal path's mid-phase point: of the constant references,
  // the one a base moving along that path at its velocity tracks best (the phase-end point
  // made an MPC's plans rush ahead, 0.8 m/s for a 0.5 m/s command). Feet: their footholds.
  cost.set("state_reference", nominal_state(t + 0.5 * durations_[k], k, 1.0));
  cost.set("control_weights", cw);
  cost.set("control_reference", nominal_control(stances_[k]));
  if (srb_ || !(w_feet > 0)) return cost;
  // The full kinematics' feet towards the rigid body's references: their footholds, a swing
  // foot's the one it lands on.
  Config feet_cost = Config::map(), targets = Config::sequence();
  std::vector<std::string> sites;
  for (int i = 0; i < nc_; ++i) {
    sites.push_back(robot_.contacts[i].spec.site);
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
  return costs;
}

// The nominal motion at the phase's ends.
Config GaitWriter::guess(std::size_t k, double t) const {
  Config guess = Config::map();
  Config gx = Config::sequence(), gu = Config::sequence();
  gx.push_back(numbers(nominal_state(t, k, 0.0)));
  gx.push_back(numbers(nominal_state(t + durations_[k], k, 1.0)));
  gu.push_back(numbers(nominal_control(stances_[k])));
  gu.push_back(numbers(nominal_control(stances_[k])));
  guess.set("state", gx);
  guess.set("control", gu);
  return guess;
}

// The given state, or at rest in the nominal start.
std::vector<double> GaitWriter::initial_state() const {
  std::vector<double> x0 = r_.start.state;
  // An MPC's measured foot may still be in the air when its stance begins: it is taken as
  // landed on its region, at its measured xy (or where it is, if lower: before a riser).
  if (r_.start.feet_on_ground)
    for (int i : stances_[0])
      x0[15 + 3 * i] =
          std::min(x0[15 + 3 * i], ground(region_[0][i]) + robot_.contacts[i].spec.radius);
  if (x0.empty()) {
    x0 = nominal_state(0.0, 0, 0.0);
    std::fill(x0.begin(), x0.begin() + 6, 0.0);
  }
  return x0;
}

// At rest at the goal; joints or feet free.
std::vector<double> GaitWriter::final_state() const {
  std::vector<double> xf = nominal_state(total_, stances_.size() - 1, 1.0);
  std::fill(xf.begin(), xf.begin() + 6, 0.0);
  std::fill(xf.begin() + 13, xf.end(), kNaN);
  return xf;
}

// The feet landing at phase k's start put down on their ground; null if none lands.
Config GaitWriter::touchdown(std::size_t k) const {
  std::vector<std::string> landing;
  std::vector<double> heights;
  for (int i : stances_[k])
    if (!contains(stances_[k - 1], i)) {
      landing.push_back(robot_.contacts[i].spec.site);
      heights.push_back(ground(region_[k][i]));
    }
  if (landing.empty()) return Config();
  Config td = Config::map();
  td.set("type", "legged_touchdown");
  td.set("feet", names(landing));
  td.set("heights", heights);
  Config pt = Config::map();
  pt.set("phase", phase_name(k));
  pt.set("at", "start");
  Config pts = Config::sequence();
  pts.push_back(pt);
  td.set("points", pts);
  return td;
}

}  // namespace

std::vector<std::vector<int>> named_gait(const std::string& name, int feet) {
  if (name == "stand") return {all_feet(feet)};
  if (feet == 4) {
    if (name == "trot") return {{1, 2}, {0, 3}};
    if (name == "pace") return {{1, 3}, {0, 2}};
    if (name == "bound") return {{2, 3}, {0, 1}};
    if (name == "pronk") return {{0, 1, 2, 3}, {}};
  }
  if (feet == 2 && name == "walk") return {{0, 1}, {0}, {0, 1}, {1}};
  return {};
}

int foot_index(const CentroidalModel& model, const std::string& site) {
  for (int i = 0; i < model.num_contacts(); ++i)
    if (model.robot().contacts[i].spec.site == site) return i;
  return -1;
}

Config write_gait(const GaitRequest& request, const CentroidalModel& model,
                  const SourceLocation& where) {
  check(request, model);
  return GaitWriter(request, model).write(where);
}

}  // namespace galileo::legged
