#include "galileo/sim/legged_simulation.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "galileo/core/error.hpp"
#include "galileo/legged/robot_check.hpp"

namespace galileo::sim {

using mpc::heading_of;
using mpc::merge_defaults;
namespace {

using Clock = std::chrono::steady_clock;

// The MuJoCo warning raised by the last step that makes the rest of a run meaningless, or
// null: a non-finite state, acceleration or control (MuJoCo then resets the state), or a
// full contact or constraint buffer (contacts dropped).
const char* unstable_warning(mjData* d) {
  static constexpr std::pair<int, const char*> kFatal[] = {
      {mjWARN_BADQPOS, "a non-finite position (simulation unstable)"},
      {mjWARN_BADQVEL, "a non-finite velocity (simulation unstable)"},
      {mjWARN_BADQACC, "a non-finite acceleration (simulation unstable)"},
      {mjWARN_BADCTRL, "a non-finite control"},
      {mjWARN_CONTACTFULL, "too many contacts for the contact buffer (contacts dropped)"},
      {mjWARN_CNSTRFULL, "too many constraints for the constraint buffer"}};
  for (const auto& [warning, what] : kFatal)
    if (d->warning[warning].number > 0) return what;
  return nullptr;
}
// m: a late foot is driven this far below its planned foothold, so that it lands rather than
// hovers over it.
constexpr double kLandingDepth = 0.02;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string name_of(const mjModel* m, int type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : std::to_string(id);
}

// What the constructor checks before it loads anything; throws Error.
void check_options(const SimulationOptions& o) {
  if (o.planner != "single_rigid_body" && o.planner != "centroidal")
    throw Error("the closed loop plans on 'single_rigid_body' or 'centroidal', not '" + o.planner +
                "'");
  for (std::size_t i = 0; i < o.steps.at.size(); ++i) {
    const auto& st = o.steps.at[i];
    if (!std::isfinite(st.x) || !(st.height > 0))
      throw Error("steps[" + std::to_string(i) +
                  "]: a step needs a finite x and a positive height");
    if (i > 0 && !(st.x - o.steps.at[i - 1].x > 2 * o.steps.clearance))
      throw Error("steps[" + std::to_string(i) +
                  "]: risers must follow by increasing x, more than twice the clearance apart");
  }
  if (!(o.duration > 0 && o.duration <= SimulationOptions::kMaxDuration)) {
    char why[120];
    std::snprintf(why, sizeof why, "the simulated duration must be in (0, %g] s, got %g",
                  SimulationOptions::kMaxDuration, o.duration);
    throw Error(why);
  }
  if (!(o.mpc_rate > 0 && std::isfinite(o.mpc_rate)))
    throw Error("the MPC's rate must be a positive number of Hz");
}

// The closed loop starts from the home keyframe with the feet on the ground and drives every
// joint by torque: what the planner's own checks let pass with a warning fails here.
void check_closed_loop_robot(const std::string& path,
                             const std::vector<legged::ContactSpec>& contacts) {
  legged::RobotCheckOptions o;
  o.closed_loop = true;
  const std::string failed =
      legged::failures(legged::check_robot(legged::RobotModel::load(path, contacts), o));
  if (!failed.empty())
    throw Error("robot model '" + path + "' fails galileo check-robot for the closed loop:\n  " +
                failed);
}

}  // namespace

SimulationOptions::SimulationOptions() {
  solver.tolerance = 1e-4;
  solver.constraint_tolerance = 1e-5;
  solver.max_iterations = 30;
  // On the rigid body's tracking costs Gauss-Newton converges too, and the Go1's trot in place
  // then plans 3x faster (median 96 ms against 280 ms) with the same tilt and no failures.
  solver.hessian = HessianStrategy::kGaussNewton;
}

void SimulationOptions::use_real_time_iteration() {
  solver.max_iterations = 1;
  if (solver.backend_options.is_null()) solver.backend_options = Config::map();
  solver.backend_options.set("line_search", "false");
  // Each cycle's QP starts from the last cycle's multipliers (7.9 interior-point iterations
  // a QP instead of 10.7 cold). Its tolerance stays the SQP's (1e-6): at 1e-4 it took 6.9,
  // but the Go1 pitched up to 0.41 rad on the steps instead of 0.16.
  solver.backend_options.set("qp_warm_start", "across");
  usable_violation = 10.0;
}

Config SimulationOptions::default_schedule(const std::string& planner) {
  // The full kinematics' legs held near their home posture: at the offline weight (1) the
  // trot's plans flung the swing legs up to 0.4 m, above the base, to turn the body, and the
  // Go1 fell within 2 s; at 100, 300 and 1000 it trotted the 10 s at 0.40, 0.39 and 0.35 m/s.
  // Its feet towards the rigid body's footholds (legged_feet): at 0, 100, 1000 and 1e4 it
  // went 3.93, 4.06, 4.72 and 6.07 m (tilt 0.033, 0.033, 0.064, 0.19 rad).
  if (planner == "centroidal")
    return Config::from_yaml_string("{weights: {joints: 300, feet: 1000}}", "simulation defaults");
  // Feet weighted towards their nominal footholds: at 1 (the offline default) the forward
  // trot's plans put them 0.26 m ahead of the hips and the base sank and fell in 2 s.
  return Config::from_yaml_string("{reach: [0.25, 0.2, 0.15], weights: {feet: 100}}",
                                  "simulation defaults");
}

Mpc::Command ramp_command(const Mpc::Command& current, const Mpc::Command& target,
                          const SimulationOptions::CommandRamp& ramp, double dt) {
  const auto toward = [dt](double from, double to, double rate) {
    const double step = rate * dt;
    return std::fabs(to - from) <= step ? to : from + std::copysign(step, to - from);
  };
  Mpc::Command c = current;
  c.forward = toward(current.forward, target.forward, ramp.forward);
  c.lateral = toward(current.lateral, target.lateral, ramp.lateral);
  c.yaw_rate = toward(current.yaw_rate, target.yaw_rate, ramp.yaw_rate);
  c.height = std::isnan(current.height) || std::isnan(target.height)
                 ? target.height
                 : toward(current.height, target.height, ramp.height);
  return c;
}

Distribution Distribution::of(std::vector<double> v) {
  Distribution d;
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  d.median = v[v.size() / 2];
  d.p95 = v[std::min(v.size() - 1, v.size() * 95 / 100)];
  d.max = v.back();
  return d;
}

LeggedSimulation::LeggedSimulation(PluginHost& host, SimulationOptions options)
    : host_(host), options_(std::move(options)) {
  check_options(options_);
  m_ = load_model(options_.model, options_.steps);
  // A constructor that throws runs no destructor: until the end, this frees MuJoCo's objects.
  struct Release {
    LeggedSimulation* sim;
    ~Release() {
      if (sim != nullptr) sim->release();
    }
  } release_on_error{this};
  // The control loop runs at the model's timestep: one MPC period must hold at least one.
  const double dt = m_->opt.timestep;
  if (!(dt > 0 && dt <= 1.0 / options_.mpc_rate)) {
    char why[200];
    std::snprintf(why, sizeof why,
                  "its timestep (<option timestep>) is %g s; it must be positive and at most the "
                  "MPC's period, %g s",
                  dt, 1.0 / options_.mpc_rate);
    throw Error("robot model '" + options_.model + "': " + why);
  }
  d_ = mj_makeData(m_);
  const int key = mj_name2id(m_, mjOBJ_KEY, "home");
  if (key < 0) throw Error("robot model '" + options_.model + "' has no 'home' keyframe");
  mj_resetDataKeyframe(m_, d_, key);
  mj_forward(m_, d_);
  if (m_->njnt < 1 || m_->jnt_type[0] != mjJNT_FREE)
    throw Error("robot model '" + options_.model + "' needs a free base as its first joint");
  base_ = m_->jnt_bodyid[0];
  centroidal_ = options_.planner == "centroidal";
  if (centroidal_) plan_data_ = mj_makeData(m_);
  for (int b = 0; b < m_->nbody; ++b) mass_ += m_->body_mass[b];
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * base_);
  com_b_ = R.transpose() * (Eigen::Map<const Eigen::Vector3d>(d_->subtree_com + 3 * base_) -
                            Eigen::Map<const Eigen::Vector3d>(d_->xpos + 3 * base_));
  home_joints_ = Eigen::Map<const Eigen::VectorXd>(d_->qpos + 7, m_->nq - 7);
  // The home pose's inertia about the CoM in the base frame (the rigid body's, by the
  // parallel-axis theorem), to turn planned angular momentum into angular velocity.
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d com = Eigen::Map<const Eigen::Vector3d>(d_->subtree_com + 3 * base_);
  for (int b = 1; b < m_->nbody; ++b) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Ri(d_->ximat + 9 * b);
    const Eigen::Vector3d r = Eigen::Map<const Eigen::Vector3d>(d_->xipos + 3 * b) - com;
    I += Ri * Eigen::Map<const Eigen::Vector3d>(m_->body_inertia + 3 * b).asDiagonal() *
             Ri.transpose() +
         m_->body_mass[b] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  inertia_b_inverse_ = (R.transpose() * I * R).inverse();
  auto site = [&](const std::string& name) {
    const int s = mj_name2id(m_, mjOBJ_SITE, name.c_str());
    if (s < 0) throw Error("robot model '" + options_.model + "' has no site '" + name + "'");
    return s;
  };
  std::vector<std::string> points;  // the WBC's
  Config feet = Config::sequence();
  std::vector<legged::ContactSpec> specs;
  for (const std::string& f : options_.feet) {
    Contact c;
    c.site = site(f);
    c.inputs = contact_inputs_;
    c.first_point = static_cast<int>(points.size());
    contact_inputs_ += 3;
    points.push_back(f);
    contacts_.push_back(c);
    Config spec = Config::map();
    spec.set("site", f);
    spec.set("radius", options_.foot_radius);
    feet.push_back(spec);
    specs.push_back(legged::ContactSpec::point(f, options_.foot_radius));
  }
  for (const std::string& name : options_.soles) {
    Contact c;
    c.site = site(name);
    c.flat = true;
    c.points = 4;
    c.inputs = contact_inputs_;
    c.first_point = static_cast<int>(points.size());
    contact_inputs_ += 6;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rs(d_->site_xmat +
                                                                            9 * c.site);
    const Eigen::Map<const Eigen::Vector3d> ps(d_->site_xpos + 3 * c.site);
    for (const char* corner : {"_fl", "_fr", "_bl", "_br"}) {
      const int s = site(name + corner);
      c.corners.push_back(Rs.transpose() *
                          (Eigen::Map<const Eigen::Vector3d>(d_->site_xpos + 3 * s) - ps));
      c.half_length = std::max(c.half_length, std::fabs(c.corners.back().x()));
      c.half_width = std::max(c.half_width, std::fabs(c.corners.back().y()));
      points.push_back(name + corner);
    }
    for (const Eigen::Vector3d& r : c.corners)
      if (!(std::fabs(r.x()) > 0 && std::fabs(r.y()) > 0))
        throw Error("sole '" + name +
                    "': its corner sites must lie off the sole's axes, around its site");
    contacts_.push_back(c);
    Config spec = Config::map();
    spec.set("site", name);
    spec.set("type", "flat");
    spec.set("half_length", c.half_length);
    spec.set("half_width", c.half_width);
    feet.push_back(spec);
    specs.push_back(legged::ContactSpec::flat(name, c.half_length, c.half_width));
  }
  if (contacts_.empty()) throw Error("the simulation needs feet or soles");
  check_closed_loop_robot(options_.model, specs);
  wbc_ = std::make_unique<WholeBodyController>(m_, points, options_.wbc);
  Mpc::Options o;
  o.dynamics = Config::map();
  o.dynamics.set("type", options_.planner);
  o.dynamics.set("model", options_.model);
  o.dynamics.set("feet", feet);
  o.gait = options_.gait;
  o.phase_duration = options_.phase_duration;
  o.horizon_phases = options_.horizon_phases;
  o.segments = options_.segments;
  o.degree = options_.degree;
  if (!options_.steps.at.empty()) {
    if (options_.schedule.has("terrain"))
      options_.schedule.find("terrain")->fail(
          "the terrain comes from the steps; give it there only");
    options_.schedule.set("terrain", steps_terrain(options_.steps));
  }
  merge_defaults(options_.schedule, SimulationOptions::default_schedule(options_.planner));
  o.schedule = options_.schedule;
  o.solver = options_.solver;
  o.usable_violation = options_.usable_violation;
  o.backend = options_.backend;
  o.backend_instance = options_.backend_instance;
  if (centroidal_)
    o.feet_positions = [this](const std::vector<double>& x) {
      std::vector<Eigen::Vector3d> feet;
      plan_kinematics(x, &feet);
      std::vector<double> p;
      for (const Eigen::Vector3d& f : feet) p.insert(p.end(), f.data(), f.data() + 3);
      return p;
    };
  mpc_ = std::make_unique<Mpc>(host_, std::move(o));
  release_on_error.sim = nullptr;
}

LeggedSimulation::~LeggedSimulation() { release(); }

void LeggedSimulation::release() {
  wbc_.reset();  // it refers to the model
  if (plan_data_ != nullptr) mj_deleteData(plan_data_);
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
  plan_data_ = d_ = nullptr;
  m_ = nullptr;
}

// The planner's state: momentum about the CoM; the rigid body's CoM, base orientation and
// feet, or the centroidal model's base pose and joints (MuJoCo's qpos, in its order).
std::vector<double> LeggedSimulation::measure() {
  mj_subtreeVel(m_, d_);
  const int nf = static_cast<int>(contacts_.size());
  std::vector<double> x(centroidal_ ? 6 + m_->nq : 13 + 3 * nf);
  for (int i = 0; i < 3; ++i) {
    x[i] = mass_ * d_->subtree_linvel[3 * base_ + i];
    x[3 + i] = d_->subtree_angmom[3 * base_ + i];
  }
  if (centroidal_) {
    std::copy(d_->qpos, d_->qpos + m_->nq, x.begin() + 6);
    return x;
  }
  for (int i = 0; i < 3; ++i) x[6 + i] = d_->subtree_com[3 * base_ + i];
  for (int i = 0; i < 4; ++i) x[9 + i] = d_->qpos[3 + i];
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) x[13 + 3 * f + i] = d_->site_xpos[3 * contacts_[f].site + i];
  return x;
}

std::vector<double> LeggedSimulation::planner_state(const std::vector<double>& qpos,
                                                    const std::vector<double>& qvel) {
  if (qpos.size() != static_cast<std::size_t>(m_->nq) ||
      qvel.size() != static_cast<std::size_t>(m_->nv))
    throw Error("the planner's state needs the model's " + std::to_string(m_->nq) +
                " positions and " + std::to_string(m_->nv) + " velocities, got " +
                std::to_string(qpos.size()) + " and " + std::to_string(qvel.size()));
  for (const std::vector<double>* v : {&qpos, &qvel})
    for (double e : *v)
      if (!std::isfinite(e))
        throw Error("the planner's state: a position or velocity is not finite");
  std::copy(qpos.begin(), qpos.end(), d_->qpos);
  std::copy(qvel.begin(), qvel.end(), d_->qvel);
  mj_forward(m_, d_);
  return measure();
}

std::vector<double> LeggedSimulation::initial_planner_state() {
  mj_resetDataKeyframe(m_, d_, mj_name2id(m_, mjOBJ_KEY, "home"));
  mj_forward(m_, d_);
  return measure();
}

void LeggedSimulation::plan_kinematics(const std::vector<double>& x,
                                       std::vector<Eigen::Vector3d>* feet) {
  std::copy(x.begin() + 6, x.begin() + 6 + m_->nq, plan_data_->qpos);
  mj_kinematics(m_, plan_data_);
  feet->resize(contacts_.size());
  for (std::size_t c = 0; c < contacts_.size(); ++c)
    (*feet)[c] = Eigen::Map<const Eigen::Vector3d>(plan_data_->site_xpos + 3 * contacts_[c].site);
}

// What the WBC tracks from the plan: the base (the rigid body's from its CoM and
// orientation), its velocities, the CoM's acceleration from the planned forces, forces,
// stance and swing feet; the centroidal plan's joints.
void LeggedSimulation::reference(const std::vector<double>& x, const std::vector<double>& u,
                                 const std::vector<double>& x_ahead,
                                 const std::vector<bool>& stance,
                                 WholeBodyController::Reference* ref) {
  const int np = num_points();
  const double dt = m_->opt.timestep;
  ref->base_orientation = Eigen::Quaterniond(x[9], x[10], x[11], x[12]).normalized();
  // The rigid body's soles are parallel to its base: level, at its heading.
  const double heading = heading_of(x.data() + 9);
  const Eigen::Matrix3d Ry =
      Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  planned_feet_.resize(contacts_.size());
  if (centroidal_) {
    // The plan's own kinematics (MuJoCo's), its velocities over the next control step.
    ref->base_position = Eigen::Vector3d(x[6], x[7], x[8]);
    ref->base_velocity =
        (Eigen::Vector3d(x_ahead[6], x_ahead[7], x_ahead[8]) - ref->base_position) / dt;
    const Eigen::Quaterniond q1 =
        Eigen::Quaterniond(x_ahead[9], x_ahead[10], x_ahead[11], x_ahead[12]).normalized();
    const Eigen::AngleAxisd turn(q1 * ref->base_orientation.conjugate());
    ref->base_angular_velocity = turn.angle() / dt * turn.axis();
    const int nj = m_->nq - 7;
    ref->joints = Eigen::Map<const Eigen::VectorXd>(x.data() + 13, nj);
    ref->joint_velocities = Eigen::Map<const Eigen::VectorXd>(u.data() + contact_inputs_, nj);
    plan_kinematics(x_ahead, &planned_ahead_);
    plan_kinematics(x, &planned_feet_);  // last: its frames are the soles'
  } else {
    const Eigen::Matrix3d Rb = ref->base_orientation.toRotationMatrix();
    ref->base_position = Eigen::Vector3d(x[6], x[7], x[8]) - ref->base_orientation * com_b_;
    ref->base_velocity = Eigen::Vector3d(x[0], x[1], x[2]) / mass_;
    ref->base_angular_velocity =
        Rb * inertia_b_inverse_ * Rb.transpose() * Eigen::Vector3d(x[3], x[4], x[5]);
    ref->joints = home_joints_;
    ref->joint_velocities = Eigen::VectorXd::Zero(home_joints_.size());
  }
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  ref->forces.resize(np);
  ref->foot_positions.resize(np);
  ref->foot_velocities.resize(np);
  ref->foot_accelerations.assign(np, Eigen::Vector3d::Zero());
  ref->stance.resize(np);
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    const Contact& k = contacts_[c];
    const Eigen::Vector3d f(u[k.inputs], u[k.inputs + 1], u[k.inputs + 2]);
    Eigen::Vector3d v;
    Eigen::Matrix3d Rs = Ry;  // a sole's frame
    if (centroidal_) {
      v = (planned_ahead_[c] - planned_feet_[c]) / dt;
      Rs = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(plan_data_->site_xmat +
                                                                          9 * k.site);
    } else {
      planned_feet_[c] = Eigen::Vector3d(x[13 + 3 * c], x[14 + 3 * c], x[15 + 3 * c]);
      v = Eigen::Vector3d(u[contact_inputs_ + 3 * c], u[contact_inputs_ + 3 * c + 1],
                          u[contact_inputs_ + 3 * c + 2]);
    }
    const Eigen::Vector3d& p = planned_feet_[c];
    total += f;
    if (!k.flat) {
      ref->forces[k.first_point] = f;
      ref->foot_positions[k.first_point] = p;
      ref->foot_velocities[k.first_point] = v;
      ref->stance[k.first_point] = stance[c];
      continue;
    }
    // A sole's wrench shared by its corners: the force evenly, the torque's x and y by the
    // normal forces (the least-squares split on a rectangle), in the sole's frame.
    const Eigen::Vector3d tau =
        Rs.transpose() * Eigen::Vector3d(u[k.inputs + 3], u[k.inputs + 4], u[k.inputs + 5]);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d& r = k.corners[i];
      const double fz = f.z() / 4 + tau.x() / (4 * r.y()) - tau.y() / (4 * r.x());
      ref->forces[k.first_point + i] = Eigen::Vector3d(f.x() / 4, f.y() / 4, fz);
      ref->foot_positions[k.first_point + i] = p + Rs * r;
      ref->foot_velocities[k.first_point + i] = v;
      ref->stance[k.first_point + i] = stance[c];
    }
  }
  ref->base_acceleration =
      total / mass_ + Eigen::Vector3d(m_->opt.gravity[0], m_->opt.gravity[1], m_->opt.gravity[2]);
  // A foot the plan has in stance that has not touched down yet stays a swing foot, driven to
  // its planned foothold: forces on a foot in the air would kick the leg away.
  for (std::size_t c = 0; c < contacts_.size(); ++c) {
    if (!stance[c] || touching(static_cast<int>(c))) continue;
    const Contact& k = contacts_[c];
    for (int i = k.first_point; i < k.first_point + k.points; ++i) {
      ref->stance[i] = false;
      ref->foot_positions[i].z() -= kLandingDepth;
      ref->foot_velocities[i].setZero();
    }
  }
}

int LeggedSimulation::num_points() const {
  return contacts_.back().first_point + contacts_.back().points;
}

bool LeggedSimulation::touching(int foot) const {
  const int body = m_->site_bodyid[contacts_[foot].site];
  for (int c = 0; c < d_->ncon; ++c)
    if (m_->geom_bodyid[d_->contact[c].geom1] == body ||
        m_->geom_bodyid[d_->contact[c].geom2] == body)
      return true;
  return false;
}

// run()'s state between control steps.
struct LeggedSimulation::Loop {
  SimulationSummary sum;
  int mpc_every = 1;               // control steps per MPC update
  Eigen::Vector3d start, heading;  // the base's start and heading
  std::vector<double> mpc_ms, prepare_ms, wbc_ms;
  Mpc::Plan active;   // the plan in use
  Mpc::Plan pending;  // a newer one, waiting out its compute delay
  double pending_from = 0.0, busy_until = 0.0;
  double last_prepare_s = 0.0;  // wall time of the last preparation
  std::string last_failure;     // the status and message of the last failed update
  double prepared_for = -1.0;   // the tick a preparation waits for (with the compute delay)
  double last_mpc_ms = 0.0, last_wbc_us = 0.0;
  std::vector<double> x, u, x_ahead, u_ahead;
  std::vector<bool> stance, stance_ahead;
  WholeBodyController::Reference ref;
  Mpc::Command command, scheduled;  // what the MPC gets, ramped towards the scenario's
  std::size_t gaits_applied = 0;    // commands whose gait change has been handed to the MPC
  double commanded_heading = 0.0;   // the yaw rate's integral
  Eigen::Vector3d end;              // the base at the last good step
  Eigen::Vector3d path_point;       // the last point of the path's length
  double path_time = 0.0;           // and its time
  double yaw = 0.0;                 // the base's heading at the last good step
};

SimulationSummary LeggedSimulation::run(const std::function<void(const std::string&)>& status,
                                        std::string* log) {
  Loop l;
  SimulationSummary& sum = l.sum;
  const auto wall0 = Clock::now();
  const double dt = m_->opt.timestep;
  const long long steps = std::llround(options_.duration / dt);
  sum.requested_time = options_.duration;
  l.mpc_every = std::max(1, static_cast<int>(std::lround(1.0 / (options_.mpc_rate * dt))));
  l.start = Eigen::Vector3d(d_->qpos[0], d_->qpos[1], d_->qpos[2]);
  l.end = l.start;
  const Eigen::Quaterniond q0(d_->qpos[3], d_->qpos[4], d_->qpos[5], d_->qpos[6]);
  l.heading = q0.normalized() * Eigen::Vector3d::UnitX();
  l.commanded_heading = std::atan2(l.heading.y(), l.heading.x());
  l.path_point = l.start;
  l.yaw = heading_of(d_->qpos + 3);
  if (log != nullptr) write_log_header(log);
  sum.min_base_height = d_->qpos[2];
  sum.max_foot_lift.assign(contacts_.size(), 0.0);
  long long steps_done = 0;
  for (long long i = 0; i < steps; ++i) {
    if (options_.interrupt != nullptr && options_.interrupt->load()) {
      sum.interrupted = true;
      break;
    }
    const double t = d_->time;
    apply_commands(l, t, dt);
    mj_step1(m_, d_);
    mpc_tick(l, i, t, dt);
    track(l, t, dt);
    mj_step2(m_, d_);
    // MuJoCo resets the state after a bad number (time back to 0) and goes on: the run ends
    // at the step before, saying why.
    if (const char* warning = unstable_warning(d_)) {
      char why[160];
      std::snprintf(why, sizeof why, "MuJoCo: %s at t = %.4f s", warning, t);
      sum.unstable = why;
      d_->time = t;
      break;
    }
    record(l);
    l.end = Eigen::Vector3d(d_->qpos[0], d_->qpos[1], d_->qpos[2]);
    const double yaw = heading_of(d_->qpos + 3);
    sum.turned_rad += std::remainder(yaw - l.yaw, 2 * M_PI);
    l.yaw = yaw;
    // The path sampled every 0.05 s: finer would add the gait's sway to its length.
    if (d_->time - l.path_time >= 0.05) {
      sum.path_length_m += (l.end - l.path_point).head<2>().norm();
      l.path_point = l.end;
      l.path_time = d_->time;
    }
    ++steps_done;
    if (log != nullptr && i % options_.log_every == 0) write_log_row(l, log);
    if (status && i % 100 == 0) {
      char line[160];
      std::snprintf(line, sizeof line,
                    "t %6.2f s  vx %5.2f m/s  z %.3f m  mpc %6.1f ms  wbc %5.0f us  failures %d",
                    d_->time, d_->qvel[0], d_->qpos[2], l.last_mpc_ms, l.last_wbc_us,
                    mpc_->failures());
      status(line);
    }
    if (sum.fell) break;
  }
  sum.completed = steps_done == steps && !sum.fell;
  sum.sim_time = d_->time;
  const Eigen::Vector3d& end = l.end;
  sum.distance_m = (end - l.start).head<2>().norm();
  sum.path_length_m += (end - l.path_point).head<2>().norm();
  sum.final_yaw_rad = l.yaw;
  sum.mean_forward_velocity =
      sum.sim_time > 0 ? (end - l.start).dot(l.heading) / sum.sim_time : 0.0;
  sum.mpc_solve_ms = Distribution::of(l.mpc_ms);
  sum.mpc_prepare_ms = Distribution::of(l.prepare_ms);
  sum.wbc_solve_ms = Distribution::of(l.wbc_ms);
  sum.mpc_failures = mpc_->failures();
  const double wall = seconds_since(wall0);
  sum.real_time_factor = wall > 0 ? sum.sim_time / wall : 0.0;
  return sum;
}

// The log's columns.
void LeggedSimulation::write_log_header(std::string* log) const {
  *log = "t,base_x,base_y,base_z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz";
  for (int j = 1; j < m_->njnt; ++j) *log += ",q_" + name_of(m_, mjOBJ_JOINT, j);
  for (int j = 1; j < m_->njnt; ++j) *log += ",qd_" + name_of(m_, mjOBJ_JOINT, j);
  for (int a = 0; a < m_->nu; ++a) *log += ",tau_" + name_of(m_, mjOBJ_ACTUATOR, a);
  std::vector<std::string> names = options_.feet;
  names.insert(names.end(), options_.soles.begin(), options_.soles.end());
  for (const std::string& f : names)
    *log += ",plan_" + f + "_fx,plan_" + f + "_fy,plan_" + f + "_fz";
  for (const std::string& f : names) *log += "," + f + "_x," + f + "_y," + f + "_z";
  for (const std::string& f : names) *log += ",plan_" + f + "_x,plan_" + f + "_y,plan_" + f + "_z";
  *log +=
      ",plan_base_x,plan_base_y,plan_base_z,plan_vx,plan_vy,plan_vz,stance,contact,mpc_ms,mpc_"
      "failures,wbc_us";
  *log += ",cmd_forward,cmd_lateral,cmd_yaw_rate,cmd_height,cmd_heading\n";
}

// The scenario's commands due at t (and their gait changes), ramped into l.command; the
// pushes on the base.
void LeggedSimulation::apply_commands(Loop& l, double t, double dt) {
  for (std::size_t c = 0; c < options_.commands.size(); ++c) {
    const SimulationOptions::CommandAt& at = options_.commands[c];
    if (at.time > t + 1e-12) continue;
    l.scheduled = at.command;
    if (c >= l.gaits_applied && !at.gait.empty()) {
      mpc_->set_gait(
          at.time, at.gait,
          std::isfinite(at.phase_duration) ? at.phase_duration : options_.phase_duration);
    }
    l.gaits_applied = std::max(l.gaits_applied, c + 1);
  }
  l.command = ramp_command(l.command, l.scheduled, options_.command_ramp, dt);
  l.commanded_heading += l.command.yaw_rate * dt;
  l.command.heading = l.commanded_heading;
  const int base_body = base_;
  for (int k = 0; k < 3; ++k) d_->xfrc_applied[6 * base_body + k] = 0.0;
  for (const auto& p : options_.pushes)
    if (t >= p.time && t < p.time + p.duration)
      for (int k = 0; k < 3; ++k) d_->xfrc_applied[6 * base_body + k] += p.force[k];
}

// An MPC update when one is due at control step i, and a preparation for the next; the plan
// it gives is used at once or, with the compute delay, once its solve would have finished.
void LeggedSimulation::mpc_tick(Loop& l, long long i, double t, double dt) {
  // With compute delay the MPC is busy until its plan is out, as on a robot: it starts its
  // next update at the first scheduled tick after that. A prepared update is measured at
  // the tick it was prepared for, and its feedback starts once the preparation is done.
  const bool tick = i % l.mpc_every == 0;
  const bool awaited = l.prepared_for >= 0.0;
  if (tick && (awaited ? std::fabs(t - l.prepared_for) < 0.5 * dt : t >= l.busy_until)) {
    const double begin = options_.compute_delay ? std::max(t, l.busy_until) : t;
    l.prepared_for = -1.0;
    const Mpc::Summary s = options_.mpc_step ? options_.mpc_step(*mpc_, t, measure(), l.command)
                           : options_.prepare_ahead ? mpc_->feedback(t, measure(), l.command)
                                                    : mpc_->update(t, measure(), l.command);
    const double plan_out = begin + (s.skipped ? 0.0 : s.total_s);
    l.busy_until = plan_out;
    if (options_.prepare_ahead && !options_.mpc_step) {
      // The update of the first tick after this plan and a preparation as long as the last,
      // prepared once this plan is out; the heading it starts from is the command's there.
      const double period = l.mpc_every * dt;
      const double ticks = options_.compute_delay
                               ? std::ceil((plan_out + l.last_prepare_s - t) / period - 1e-9)
                               : 1.0;
      const double t_next = t + std::max(1.0, ticks) * period;
      Mpc::Command next = l.command;
      next.heading += l.command.yaw_rate * (t_next - t);
      const auto p0 = Clock::now();
      const bool prepared = mpc_->prepare(t_next, next);
      l.last_prepare_s = seconds_since(p0);
      l.busy_until += l.last_prepare_s;
      if (prepared && options_.compute_delay) l.prepared_for = t_next;
    }
    if (!s.skipped && !s.used)
      l.last_failure = to_string(s.solver.status) + " (" + s.solver.message + ")";
    if (!s.skipped) {
      ++l.sum.mpc_updates;
      l.last_mpc_ms = 1e3 * s.total_s;
      l.sum.mpc_iterations += s.solver.iterations;
      l.sum.mpc_inner_iterations += s.solver.inner_iterations;
      l.sum.mpc_backend_s += s.solver.wall_time_s + s.solver.prepare_time_s;
      l.sum.mpc_evaluation_s += s.solver.evaluation_time_s;
      l.mpc_ms.push_back(l.last_mpc_ms);
      if (s.prepared) {
        ++l.sum.mpc_prepared;
        l.prepare_ms.push_back(1e3 * s.prepare_s);
      }
    }
    if (!options_.compute_delay) l.busy_until = t;
    if (s.used) {
      if (!l.active.valid || !options_.compute_delay) {
        l.active = mpc_->plan();
      } else {
        l.pending = mpc_->plan();
        l.pending_from = plan_out;
      }
    }
  }
}

// The WBC's torques into d_->ctrl, tracking the plan in use at t.
void LeggedSimulation::track(Loop& l, double t, double dt) {
  if (l.pending.valid && t >= l.pending_from) {
    l.active = l.pending;
    l.pending.valid = false;
  }
  if (!Mpc::sample(l.active, t, &l.x, &l.u, &l.stance))
    throw Error(
        "the MPC's first update failed, so the whole-body controller has no plan to "
        "track: " +
        (l.last_failure.empty() ? std::string("no update was made") : l.last_failure));
  if (centroidal_) Mpc::sample(l.active, t + dt, &l.x_ahead, &l.u_ahead, &l.stance_ahead);
  reference(l.x, l.u, l.x_ahead, l.stance, &l.ref);
  const WholeBodyController::Summary w = wbc_->compute(d_, l.ref, d_->ctrl);
  if (w.status != qp::DenseQp::Status::kSolved)
    ++l.sum.wbc_failures;  // ctrl keeps the last torques
  l.sum.wbc_relaxed += w.torque_limits_relaxed;
  l.last_wbc_us = w.solve_us;
  l.wbc_ms.push_back(1e-3 * w.solve_us);
}

// Falls, heights, tilt and the feet's lift and separation after a step.
void LeggedSimulation::record(Loop& l) {
  const int nf = static_cast<int>(contacts_.size());
  const Eigen::Quaterniond q(d_->qpos[3], d_->qpos[4], d_->qpos[5], d_->qpos[6]);
  const double tilt =
      std::acos(std::clamp((q.normalized() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
  if (d_->qpos[2] < 0.5 * l.start.z() || tilt > 1.0) l.sum.fell = true;
  l.sum.min_base_height = std::min(l.sum.min_base_height, d_->qpos[2]);
  l.sum.max_tilt = std::max(l.sum.max_tilt, tilt);
  for (int f = 0; f < nf; ++f) {
    const double* pf = d_->site_xpos + 3 * contacts_[f].site;
    l.sum.max_foot_lift[f] =
        std::max(l.sum.max_foot_lift[f], pf[2] - (contacts_[f].flat ? 0.0 : options_.foot_radius));
    for (int g = f + 1; g < nf; ++g) {
      const double* pg = d_->site_xpos + 3 * contacts_[g].site;
      l.sum.min_foot_separation =
          std::min(l.sum.min_foot_separation, std::hypot(pf[0] - pg[0], pf[1] - pg[1]));
    }
  }
}

void LeggedSimulation::write_log_row(const Loop& l, std::string* log) const {
  const int nf = static_cast<int>(contacts_.size());
  char buf[64];
  auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.6g", v);
    *log += buf;
  };
  std::snprintf(buf, sizeof buf, "%.4f", d_->time);
  *log += buf;
  for (int k = 0; k < 7; ++k) put(d_->qpos[k]);
  for (int k = 0; k < 6; ++k) put(d_->qvel[k]);
  for (int k = 7; k < m_->nq; ++k) put(d_->qpos[k]);
  for (int k = 6; k < m_->nv; ++k) put(d_->qvel[k]);
  for (int a = 0; a < m_->nu; ++a) put(d_->ctrl[a] * m_->actuator_gear[6 * a]);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) put(l.u[contacts_[f].inputs + k]);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) put(d_->site_xpos[3 * contacts_[f].site + k]);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) put(planned_feet_[f][k]);
  for (int k = 0; k < 3; ++k) put(l.ref.base_position[k]);
  for (int k = 0; k < 3; ++k) put(l.ref.base_velocity[k]);
  std::string mask;
  for (bool s : l.stance) mask += s ? '1' : '0';
  *log += "," + mask;
  mask.clear();
  for (int f = 0; f < nf; ++f) mask += touching(f) ? '1' : '0';
  *log += "," + mask;
  put(l.last_mpc_ms);
  put(mpc_->failures());
  put(l.last_wbc_us);
  put(l.command.forward);
  put(l.command.lateral);
  put(l.command.yaw_rate);
  put(l.command.height);
  put(l.command.heading);
  *log += "\n";
}

}  // namespace galileo::sim
