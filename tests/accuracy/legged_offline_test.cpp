// Offline legged motions are checked, not just solved: the centroidal dynamics re-integrated
// between collocation points with RK4 from the solution's own control polynomials, friction
// and joint limits at dense samples, stance feet fixed on their steppable regions, swing feet
// lifted over the clearance profile.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "galileo/core/lgr.hpp"
#include "galileo/legged/centroidal_model.hpp"
#include "testing/testing.hpp"
#include "galileo/core/constants.hpp"

namespace galileo {
namespace {

struct Solved {
  ProblemFile pf;
  SolveResult result;
};

Solved solve_example(const std::string& name, PluginHost& host) {
  Solved s{load_problem_file(testing::SourcePath("examples/" + name + ".yaml"), host), {}};
  auto backend = host.make_backend(s.pf.backend, s.pf.backend_params);
  s.result = solve_problem(s.pf.problem, *backend, s.pf.solver, 40);
  return s;
}

constexpr int kSamples = 80;  // dense samples per segment

// The first dense sample of a phase that the collocation determines: with d_u = d the
// phase's first control node enters no equation (docs/architecture.md, "The transcribed NLP"), so u
// on [t0, t0 + tau_1 h) is an extrapolation that no constraint sees; checks start at tau_1.
std::size_t first_determined(const Phase& ph) {
  if (ph.effective_control_degree() < ph.state_degree) return 0;
  return static_cast<std::size_t>(std::ceil(flipped_radau_points(ph.state_degree)[0] * kSamples));
}

// Largest state error (tangent) between the collocation solution and RK4 over each segment:
// d(dx)/dt = the tangent rate of f(x_s (+) dx, u(t)) in the chart of the segment's start state x_s,
// started from the solution and integrated to the segment's end, with u(t) from the dense
// samples of the solution's control polynomials (two samples per RK4 step). Per segment,
// because the gaits are open-loop unstable (two diagonal feet in a trot): across a whole
// phase the same local errors grow several-fold, which would measure the robot, not the
// method. The phase's first segment starts at its first determined sample.
double reintegration_error(const Problem& problem, const Trajectory& dense) {
  double worst = 0;
  for (std::size_t p = 0; p < problem.phases.size(); ++p) {
    const Phase& ph = problem.phases[p];
    const Manifold& M = *ph.manifold;
    const Dynamics& f = *ph.dynamics;
    const PhaseTrajectory& tr = dense.phases[p];
    const int n = M.ndx();
    std::vector<double> dx(n), x(M.nx()), xi(n), k(4 * n), tmp(n), xs;
    auto deriv = [&](const std::vector<double>& d, const std::vector<double>& u, double* out) {
      M.plus(xs.data(), d.data(), x.data());
      f.evaluate(0.0, x.data(), u.data(), xi.data(), nullptr);
      M.tangent_rate(xs.data(), d.data(), xi.data(), out);
    };
    for (int seg = 0; seg < ph.segments; ++seg) {
      const std::size_t begin = seg * kSamples + (seg == 0 ? first_determined(ph) : 0);
      const std::size_t end = (seg + 1) * kSamples;  // the next segment's first sample
      if (end >= tr.t.size()) continue;
      xs = tr.x[begin];
      std::fill(dx.begin(), dx.end(), 0.0);
      std::size_t i = begin;
      for (; i + 2 <= end; i += 2) {
        const double h = tr.t[i + 2] - tr.t[i];
        deriv(dx, tr.u[i], &k[0]);
        for (int j = 0; j < n; ++j) tmp[j] = dx[j] + 0.5 * h * k[j];
        deriv(tmp, tr.u[i + 1], &k[n]);
        for (int j = 0; j < n; ++j) tmp[j] = dx[j] + 0.5 * h * k[n + j];
        deriv(tmp, tr.u[i + 1], &k[2 * n]);
        for (int j = 0; j < n; ++j) tmp[j] = dx[j] + h * k[2 * n + j];
        deriv(tmp, tr.u[i + 2], &k[3 * n]);
        for (int j = 0; j < n; ++j)
          dx[j] += h / 6 * (k[j] + 2 * k[n + j] + 2 * k[2 * n + j] + k[3 * n + j]);
      }
      M.plus(xs.data(), dx.data(), x.data());
      std::vector<double> e(n);
      M.minus(x.data(), tr.x[i].data(), e.data());
      for (int j = 0; j < n; ++j) worst = std::max(worst, std::fabs(e[j]));
    }
  }
  return worst;
}

// A steppable region of an example, an axis-aligned rectangle (checked here independently of
// the terrain code).
struct Box {
  double x0, x1, y0, y1, height;
  // How far p is inside (positive) or outside (negative) the box.
  double depth(const Eigen::Vector3d& p) const {
    return std::min({p.x() - x0, x1 - p.x(), p.y() - y0, y1 - p.y()});
  }
};

struct LeggedCase {
  std::string example;
  std::string robot;                      // the dynamics parameters, as the example gives them
  std::vector<std::vector<bool>> stance;  // per phase, per foot
  double clearance;                       // m, the schedule's swing-height profile peak
  double rk4_tolerance;                   // measured error with margin
  double dense_force_tolerance;           // fraction of the weight, measured with margin
  double dense_clearance_tolerance;       // m, measured with margin
  std::vector<Box> regions = {};          // steppable regions; none: flat ground at 0
  double final_height = 0.0;              // m, the ground under the feet at the end
  bool rigid_body = false;                // single_rigid_body: feet are states, no joints
  // The ground's height under p: its region's, or NaN outside every region.
  double ground(const Eigen::Vector3d& p) const {
    if (regions.empty()) return 0.0;
    for (const Box& b : regions)
      if (b.depth(p) >= -1e-9) return b.height;
    return kNaN;
  }
  // How far a foothold at p is from the margin (2 cm) inside its region: 0 if it keeps it.
  double foothold_violation(const Eigen::Vector3d& p) const {
    if (regions.empty()) return 0.0;
    double best = -kInfinity;
    for (const Box& b : regions) best = std::max(best, b.depth(p));
    return std::max(0.0, 0.02 - best);
  }
  friend void PrintTo(const LeggedCase& c, std::ostream* os) { *os << c.example; }
};

const std::string kGo1 = "{model: " + testing::SourcePath("models/go1/go1.xml") +
                         ", feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
                         " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]}";
const std::string kHumanoid =
    "{model: " + testing::SourcePath("models/humanoid/humanoid.xml") +
    ", feet: [{site: l_sole, type: flat, half_length: 0.13, half_width: 0.064},"
    " {site: r_sole, type: flat, half_length: 0.13, half_width: 0.064}]}";

// Stance sets: the settle phase, `cycles` of the pattern, and a finish phase if any.
std::vector<std::vector<bool>> schedule(int feet, const std::vector<std::vector<bool>>& cycle,
                                        int cycles, bool finish) {
  std::vector<std::vector<bool>> out{std::vector<bool>(feet, true)};
  for (int c = 0; c < cycles; ++c) out.insert(out.end(), cycle.begin(), cycle.end());
  if (finish) out.push_back(std::vector<bool>(feet, true));
  return out;
}

// Worst violations of the contact and limit conditions over a set of samples, measured
// independently of the transcription (our kinematics, the robot's limits, mu = 0.7).
struct Violations {
  double force = 0;      // N: unilateral, friction pyramid, centre of pressure, unloaded swing feet
  double slide = 0;      // m: stance foot moved from where the phase's first sample put it
  double height = 0;     // m: stance foot off the ground of its region
  double foothold = 0;   // m: stance foot less than the margin inside its region
  double clearance = 0;  // m: swing foot below clearance 4 s (1 - s) over the floor
  double turn = 0;       // stance sole turned or tilted (rotation-matrix entries)
  double joint = 0;      // rad: outside the joint limits
  double rate = 0;       // rad/s or m/s: joint rates (rigid body: foot velocities) over their limit
  std::vector<std::vector<double>> lift;  // per phase, per foot: highest swing-foot lift, m
  std::string force_where;                // where the worst force violation is
  void force_at(double value, std::size_t phase, double t, int foot) {
    if (value <= force) return;
    force = value;
    force_where = "phase " + std::to_string(phase) + ", t = " + std::to_string(t) + " s, foot " +
                  std::to_string(foot);
  }
};

// Where the feet of a state are: by our kinematics for the centroidal model, read from the
// state for the rigid body (whose soles, not modelled, are taken level).
struct Feet {
  const legged::RobotModel& robot;
  bool rigid_body;
  legged::KinematicsData<double> kd{robot};
  void at(const std::vector<double>& x) {
    if (!rigid_body)
      legged::compute_kinematics(robot, x.data() + 6, x.data() + 9, x.data() + 13, kd);
    x_ = &x;
  }
  Eigen::Vector3d position(int f) const {
    if (rigid_body) return Eigen::Vector3d((*x_)[13 + 3 * f], (*x_)[14 + 3 * f], (*x_)[15 + 3 * f]);
    return legged::contact_position(robot, kd, f);
  }
  Eigen::Matrix3d rotation(int f) const {
    return rigid_body ? Eigen::Matrix3d::Identity() : legged::contact_rotation(robot, kd, f);
  }
  const std::vector<double>* x_ = nullptr;
};

// `dense`: samples of dense_trajectory; otherwise the collocation trajectory.
Violations measure(const legged::CentroidalModel& model, const LeggedCase& c,
                   const Problem& problem, const Trajectory& traj, bool dense) {
  const legged::RobotModel& robot = model.robot();
  Feet feet{robot, c.rigid_body};
  const double mu = 0.7;
  const int nf = model.num_contacts();
  Violations v;
  for (std::size_t p = 0; p < traj.phases.size(); ++p) {
    const PhaseTrajectory& tr = traj.phases[p];
    const double t0 = tr.t.front(), T = tr.t.back() - tr.t.front();
    v.lift.emplace_back(nf, 0.0);
    std::vector<Eigen::Vector3d> first(nf);
    std::vector<Eigen::Matrix3d> first_rot(nf);
    // Ground heights a swing leaves and lands on, from the feet at the phase's ends.
    std::vector<double> lift_off(nf), touch_down(nf);
    feet.at(tr.x.front());
    for (int f = 0; f < nf; ++f) lift_off[f] = c.ground(feet.position(f));
    feet.at(tr.x.back());
    for (int f = 0; f < nf; ++f) touch_down[f] = c.ground(feet.position(f));
    // The dense samples before the first determined one, and the phase's first control node
    // in the collocation trajectory, are extrapolations no constraint sees (first_determined).
    const std::size_t start = dense ? first_determined(problem.phases[p]) : 0;
    const bool skip_u0 =
        !dense && problem.phases[p].effective_control_degree() >= problem.phases[p].state_degree;
    for (std::size_t i = start; i < tr.t.size(); ++i) {
      const auto& x = tr.x[i];
      const auto& u = tr.u[i];
      const bool check_u = !(skip_u0 && i == 0);
      for (int j = 0; j < robot.num_joints() && !c.rigid_body; ++j)
        v.joint = std::max(
            {v.joint, robot.joints[j].lower - x[13 + j], x[13 + j] - robot.joints[j].upper});
      // The schedule's default limits: 20 rad/s per joint, 5 m/s per rigid-body foot.
      const double rate_limit = c.rigid_body ? 5.0 : 20.0;
      for (std::size_t j = model.num_contact_inputs(); j < u.size() && check_u; ++j)
        v.rate = std::max(v.rate, std::fabs(u[j]) - rate_limit);
      feet.at(x);
      for (int f = 0; f < nf; ++f) {
        const legged::ContactSpec& spec = robot.contacts[f].spec;
        const double* F = u.data() + model.contact_offset(f);
        const Eigen::Vector3d pos = feet.position(f);
        const Eigen::Matrix3d rot = feet.rotation(f);
        if (!c.stance[p][f]) {
          if (check_u)
            for (int a = 0; a < model.contact_inputs(f); ++a)
              v.force_at(std::fabs(F[a]), p, tr.t[i], f);
          const double s = (tr.t[i] - t0) / T, h0 = lift_off[f], h1 = touch_down[f];
          v.lift[p][f] = std::max(v.lift[p][f], pos.z() - spec.radius - std::min(h0, h1));
          // Up from the lift-off height to the peak, down to the landing height.
          const double from = s < 0.5 ? h0 : h1, top = std::max(h0, h1) + c.clearance;
          const double profile = from + (top - from) * 4 * s * (1 - s);
          // (A phase's start node ends the previous stance, where no clearance is imposed.)
          if (dense || i > 0) v.clearance = std::max(v.clearance, spec.radius + profile - pos.z());
          continue;
        }
        if (i == start) {
          first[f] = pos;
          first_rot[f] = rot;
        }
        v.slide = std::max(v.slide, (pos - first[f]).norm());
        v.height = std::max(v.height, std::fabs(pos.z() - spec.radius - c.ground(pos)));
        v.foothold = std::max(v.foothold, c.foothold_violation(pos));
        if (check_u) {
          v.force_at(std::max({-F[2], std::fabs(F[0]) - mu * F[2], std::fabs(F[1]) - mu * F[2]}), p,
                     tr.t[i], f);
        }
        if (spec.type != legged::ContactType::kFlat) continue;
        v.turn = std::max({v.turn, (rot - first_rot[f]).norm(), std::hypot(rot(0, 2), rot(1, 2))});
        if (!check_u) continue;
        // Centre of pressure inside the sole: |tau_x| <= hw f_z, |tau_y| <= hl f_z.
        const Eigen::Vector3d tau = rot.transpose() * Eigen::Vector3d(F[3], F[4], F[5]);
        const double fz = (rot.transpose() * Eigen::Vector3d(F[0], F[1], F[2])).z();
        v.force_at(std::max(std::fabs(tau.x()) - spec.half_width * fz,
                            std::fabs(tau.y()) - spec.half_length * fz),
                   p, tr.t[i], f);
      }
    }
  }
  return v;
}

class LeggedOffline : public ::testing::TestWithParam<LeggedCase> {};

TEST_P(LeggedOffline, SolvesAndTheSolutionHolds) {
  const LeggedCase& c = GetParam();
  PluginHost host;
  const Solved s = solve_example(c.example, host);
  const SolveResult& r = s.result;
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  ASSERT_EQ(r.trajectory.phases.size(), c.stance.size());

  // Dense samples (every 1/80 of a segment) drive an RK4 re-integration of each segment.
  LgrTranscription nlp(s.pf.problem);
  const Trajectory fine = nlp.dense_trajectory(r.solution.x.data(), kSamples);
  const double err = reintegration_error(s.pf.problem, fine);

  const legged::CentroidalModel model =
      legged::CentroidalModel::from_config(Config::from_yaml_string(c.robot));
  const double weight = model.robot().total_mass * 9.81;
  const Violations at_nodes =
      measure(model, c, s.pf.problem, nlp.collocation_trajectory(r.solution.x.data()), false);
  const Violations between = measure(model, c, s.pf.problem, fine, true);
  std::printf(
      "%s: %d iterations, %.1f s; RK4 re-integration error %.2e\n"
      "  worst violation      force [N]  slide [m]  height [m]  foothold [m]  clearance [m]  sole "
      "turn  joint [rad]  rate\n"
      "  collocation points   %9.2e  %9.2e  %10.2e  %12.2e  %13.2e  %9.2e  %11.2e  %9.2e\n"
      "  dense samples        %9.2e  %9.2e  %10.2e  %12.2e  %13.2e  %9.2e  %11.2e  %9.2e  %s\n",
      c.example.c_str(), r.summary.iterations, r.summary.wall_time_s, err, at_nodes.force,
      at_nodes.slide, at_nodes.height, at_nodes.foothold, at_nodes.clearance, at_nodes.turn,
      at_nodes.joint, at_nodes.rate, between.force, between.slide, between.height, between.foothold,
      between.clearance, between.turn, between.joint, between.rate,
      between.force > 0 ? ("(worst force: " + between.force_where + ")").c_str() : "");
  EXPECT_LT(err, c.rk4_tolerance);

  // Forces, footholds, clearance and joint limits hold to the solver's tolerance at the
  // collocation points, where they are imposed. Between them the polynomials may leave the
  // constraint set by their interpolation error; the dense tolerances state what was
  // measured, with margin. No slip is imposed on the foot velocity, so stance feet drift by
  // the velocity's interpolation error between collocation points: measured below 0.5 mm.
  EXPECT_LT(at_nodes.force, 1e-6 * weight);
  EXPECT_LT(at_nodes.clearance, 1e-6);
  EXPECT_LT(at_nodes.foothold, 1e-6);
  EXPECT_LT(between.force, c.dense_force_tolerance * weight) << between.force_where;
  EXPECT_LT(between.clearance, c.dense_clearance_tolerance);
  EXPECT_LT(between.foothold, 1e-3);
  for (const Violations* v : {&at_nodes, &between}) {
    EXPECT_LT(v->joint, 1e-6);
    EXPECT_LT(v->rate, 1e-6);
    EXPECT_LT(v->slide, 1e-3);
    EXPECT_LT(v->height, 1e-3);
    EXPECT_LT(v->turn, 1e-3);
  }
  // The feet in stance at the end stand on the ground of the goal (the step's top for the
  // climb).
  {
    Feet feet{model.robot(), c.rigid_body};
    feet.at(r.trajectory.phases.back().x.back());
    for (int f = 0; f < model.num_contacts(); ++f)
      if (c.stance.back()[f])
        EXPECT_NEAR(feet.position(f).z() - model.robot().contacts[f].spec.radius, c.final_height,
                    1e-3)
            << "foot " << f;
  }
  // Swing feet lift off (in flight phases they may be lifted by the whole body).
  for (std::size_t p = 0; p < c.stance.size(); ++p)
    for (int f = 0; f < model.num_contacts(); ++f)
      if (!c.stance[p][f])
        EXPECT_GT(between.lift[p][f], 0.02) << "swing foot " << f << ", phase " << p;
  EXPECT_NEAR(model.robot().total_mass, c.example.rfind("go1", 0) == 0 ? 12.743448 : 130.131, 1e-6);
}

const std::vector<std::vector<bool>> kTrot = {{false, true, true, false},
                                              {true, false, false, true}};

INSTANTIATE_TEST_SUITE_P(
    Examples, LeggedOffline,
    ::testing::Values(
        LeggedCase{"go1_trot_in_place", kGo1, schedule(4, kTrot, 2, false), 0.08, 5e-4, 1e-6, 1e-3},
        LeggedCase{"go1_trot_forward", kGo1, schedule(4, kTrot, 3, false), 0.08, 1e-2, 1e-6, 5e-3},
        LeggedCase{"go1_trot_forward_srb",
                   kGo1,
                   schedule(4, kTrot, 3, false),
                   0.08,
                   5e-3,
                   1e-6,
                   1e-3,
                   {},
                   0.0,
                   true},
        LeggedCase{"go1_pronk", kGo1,
                   schedule(4, {{true, true, true, true}, {false, false, false, false}}, 2, true),
                   0.08, 1e-2, 1e-6, 1e-3},
        LeggedCase{"go1_step_climb",
                   kGo1,
                   schedule(4, kTrot, 4, true),
                   0.05,
                   1e-2,
                   1e-6,
                   5e-3,
                   {{-0.6, 0.30, -0.5, 0.5, 0.0}, {0.36, 1.2, -0.5, 0.5, 0.1}},
                   0.1},
        LeggedCase{"humanoid_walk", kHumanoid,
                   schedule(2, {{true, true}, {true, false}, {true, true}, {false, true}}, 2, true),
                   0.05, 5e-2, 3e-3, 1e-3}),
    [](const auto& info) { return info.param.example; });

}  // namespace
}  // namespace galileo
