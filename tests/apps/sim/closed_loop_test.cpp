// MPC and whole-body control closed-loop in MuJoCo on the Go1 (LeggedSimulation): the MPC
// plans on the single rigid body (one test: the full kinematics) at 50 Hz of simulated time
// from the measured state, the WBC tracks the plan at 1 kHz, MuJoCo simulates the full robot
// and its contacts. The Go1 must stand, trot in place lifting every foot, trot forward at the
// commanded velocity (also with the real-time iteration, one QP per cycle, and on the full
// kinematics), pitch less from a ramped command than from a step, turn in place at the
// commanded yaw rate, trot up two steps (also on the full kinematics), and take a push,
// without falling; the humanoid must stand and step in place.
// Plans are applied at once (no compute delay): this measures the controllers, not this
// machine.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <sstream>

#include <cmath>

#include "galileo/sim/legged_simulation.hpp"
#include "testing/testing.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::sim {

using mpc::heading_of;
namespace {

SimulationOptions go1(std::vector<std::vector<std::string>> gait, double duration) {
  SimulationOptions o;
  o.model = testing::SourcePath("models/go1/go1.xml");
  o.feet = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};
  o.foot_radius = 0.023;
  o.gait = std::move(gait);
  o.compute_delay = false;
  o.duration = duration;
  return o;
}

const std::vector<std::vector<std::string>> kTrot = {{"FL_foot", "RR_foot"},
                                                     {"FR_foot", "RL_foot"}};

// One command, held from the start.
void command_from_start(SimulationOptions* o, const Mpc::Command& command) {
  SimulationOptions::CommandAt at;
  at.command = command;
  o->commands.push_back(at);
}

Mpc::Command forward_at(double velocity) {
  Mpc::Command c;
  c.forward = velocity;
  return c;
}

void print(const char* name, const SimulationSummary& s) {
  std::printf(
      "%s: lowest base %.3f m, tilt %.3f rad, lifts %.3f %.3f %.3f %.3f m, MPC median %.0f ms, "
      "%d failures, WBC median %.3f ms\n",
      name, s.min_base_height, s.max_tilt, s.max_foot_lift[0], s.max_foot_lift[1],
      s.max_foot_lift[2], s.max_foot_lift[3], s.mpc_solve_ms.median, s.mpc_failures,
      s.wbc_solve_ms.median);
}

TEST(Go1ClosedLoop, Stands) {
  PluginHost host;
  LeggedSimulation sim(host, go1({{"FR_foot", "FL_foot", "RR_foot", "RL_foot"}}, 1.0));
  const SimulationSummary s = sim.run(nullptr, nullptr);
  print("stand", s);
  EXPECT_FALSE(s.fell);
  EXPECT_GT(s.min_base_height, 0.27);
  EXPECT_LT(s.max_tilt, 0.02);
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_EQ(s.wbc_failures, 0);
}

TEST(Go1ClosedLoop, TrotsInPlace) {
  PluginHost host;
  LeggedSimulation sim(host, go1(kTrot, 2.0));
  const SimulationSummary s = sim.run(nullptr, nullptr);
  print("trot", s);
  EXPECT_FALSE(s.fell);
  EXPECT_GT(s.min_base_height, 0.25);
  EXPECT_LT(s.max_tilt, 0.1);  // measured 0.056 rad
  for (int f = 0; f < 4; ++f)
    EXPECT_GT(s.max_foot_lift[f], 0.05) << "foot " << f << " never lifted";
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_EQ(s.wbc_failures, 0);
}

// Trots for 3 s under one command from the start, without falling or failing.
struct Commanded {
  SimulationSummary summary;
  double yaw = 0.0, lateral = 0.0;  ///< at the end: rad, m
};
Commanded trot_with(const Mpc::Command& command, const char* name,
                    bool real_time_iteration = false) {
  PluginHost host;
  SimulationOptions o = go1(kTrot, 3.0);
  if (real_time_iteration) o.use_real_time_iteration();
  command_from_start(&o, command);
  LeggedSimulation sim(host, o);
  Commanded r{sim.run(nullptr, nullptr)};
  print(name, r.summary);
  r.yaw = heading_of(sim.data()->qpos + 3);
  r.lateral = sim.data()->qpos[1];
  EXPECT_FALSE(r.summary.fell);
  EXPECT_EQ(r.summary.mpc_failures, 0);
  EXPECT_EQ(r.summary.wbc_failures, 0);
  return r;
}

TEST(Go1ClosedLoop, TrotsForwardAtTheCommandedVelocity) {
  Mpc::Command forward;
  forward.forward = 0.5;
  const Commanded r = trot_with(forward, "forward");
  // From standing, including the start: measured 0.48 m/s.
  EXPECT_GE(r.summary.mean_forward_velocity, 0.8 * forward.forward);
  EXPECT_LT(r.summary.mean_forward_velocity, 1.2 * forward.forward);
  EXPECT_LT(std::fabs(r.lateral), 0.15) << "drifted sideways";
  EXPECT_LT(std::fabs(r.yaw), 0.1) << "the heading was not held";
  // A straight path: its length is the distance, but for the gait's sway.
  EXPECT_GE(r.summary.path_length_m, r.summary.distance_m);
  EXPECT_LT(r.summary.path_length_m, 1.1 * r.summary.distance_m);
  EXPECT_GT(r.summary.min_base_height, 0.25);
}

// The command ramp moves each command at its rate and lands on the target exactly; without
// a rate it jumps, and so does a height to or from the home one (NaN).
TEST(CommandRamp, MovesEachCommandAtItsRateOntoItsTarget) {
  SimulationOptions::CommandRamp ramp;
  ramp.forward = 1.0;
  ramp.yaw_rate = 2.0;
  Mpc::Command c, target;
  target.forward = 0.45;
  target.lateral = -0.3;
  target.yaw_rate = -0.5;
  target.height = 0.3;
  c.heading = 1.5;
  c = ramp_command(c, target, ramp, 0.1);
  EXPECT_DOUBLE_EQ(c.forward, 0.1);
  EXPECT_EQ(c.lateral, -0.3);  // no lateral rate: at once
  EXPECT_DOUBLE_EQ(c.yaw_rate, -0.2);
  EXPECT_EQ(c.height, 0.3);  // from the home height (NaN): at once
  EXPECT_EQ(c.heading, 1.5);
  for (int i = 0; i < 4; ++i) c = ramp_command(c, target, ramp, 0.1);
  EXPECT_EQ(c.forward, 0.45);
  EXPECT_EQ(c.yaw_rate, -0.5);
  target.height = kNaN;
  EXPECT_TRUE(std::isnan(ramp_command(c, target, ramp, 0.1).height));
}

// A velocity step from rest pitches the trotting Go1 more than the same command ramped in:
// measured 0.23 rad against 0.10.
TEST(Go1ClosedLoop, ARampedStartPitchesLessThanAStep) {
  auto start = [](bool ramped) {
    PluginHost host;
    SimulationOptions o = go1(kTrot, 1.5);
    o.use_real_time_iteration();
    command_from_start(&o, forward_at(0.5));
    if (ramped) o.command_ramp.forward = 1.0;
    LeggedSimulation sim(host, o);
    const SimulationSummary s = sim.run(nullptr, nullptr);
    print(ramped ? "ramped start" : "step start", s);
    EXPECT_FALSE(s.fell);
    return s;
  };
  const SimulationSummary step = start(false), ramped = start(true);
  EXPECT_LT(ramped.max_tilt, 0.75 * step.max_tilt);
  EXPECT_GT(ramped.mean_forward_velocity, 0.5 * 0.5) << "the ramp held the robot back";
}

TEST(Go1ClosedLoop, TrotsForwardWithOneQpPerCycle) {
  Mpc::Command forward;
  forward.forward = 0.5;
  const Commanded r = trot_with(forward, "forward, real-time iteration", true);
  EXPECT_EQ(r.summary.mpc_iterations, r.summary.mpc_updates) << "not one SQP iteration per update";
  // Each prepared after the last (Mpc::prepare) but the first and the ones after a skip.
  EXPECT_GT(r.summary.mpc_prepared, 0.9 * r.summary.mpc_updates);
  // Measured 0.47 m/s.
  EXPECT_GE(r.summary.mean_forward_velocity, 0.8 * forward.forward);
  EXPECT_LT(r.summary.mean_forward_velocity, 1.2 * forward.forward);
  EXPECT_LT(std::fabs(r.lateral), 0.15) << "drifted sideways";
  EXPECT_LT(std::fabs(r.yaw), 0.1) << "the heading was not held";
  EXPECT_GT(r.summary.min_base_height, 0.25);
}

// The MPC on the centroidal model with full kinematics (its plans hold the joints; the WBC
// tracks them and the feet where MuJoCo's kinematics puts them), one QP per cycle.
TEST(Go1ClosedLoop, TrotsForwardOnTheFullKinematics) {
  PluginHost host;
  SimulationOptions o = go1(kTrot, 3.0);
  o.planner = "centroidal";
  o.use_real_time_iteration();
  const Mpc::Command forward = forward_at(0.5);
  command_from_start(&o, forward);
  LeggedSimulation sim(host, o);
  const SimulationSummary s = sim.run(nullptr, nullptr);
  print("forward, full kinematics", s);
  std::vector<double> x, u;
  std::vector<bool> stance;
  ASSERT_TRUE(sim.mpc().sample(1.0, &x, &u, &stance));
  EXPECT_EQ(x.size(), 6u + sim.model()->nq) << "not the centroidal model's state";
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_EQ(s.wbc_failures, 0);
  for (int f = 0; f < 4; ++f)
    EXPECT_GT(s.max_foot_lift[f], 0.05) << "foot " << f << " never lifted";
  // Measured 0.50 m/s from standing (0.42 without the feet's weight towards their footholds).
  EXPECT_GE(s.mean_forward_velocity, 0.8 * forward.forward);
  EXPECT_LT(s.mean_forward_velocity, 1.2 * forward.forward);
  EXPECT_LT(std::fabs(sim.data()->qpos[1]), 0.15) << "drifted sideways";
  EXPECT_LT(std::fabs(heading_of(sim.data()->qpos + 3)), 0.1) << "the heading was not held";
  EXPECT_GT(s.min_base_height, 0.25);
}

// With the compute delay at 200 Hz: each update is prepared for the tick its MPC will be free
// at, so that the preparations are used (at one tick ahead they were wasted whenever a
// feedback and a preparation took longer than the 5 ms period, here nearly always).
TEST(Go1ClosedLoop, PreparesEachUpdateForTheTickItWillBeFreeAt) {
  PluginHost host;
  SimulationOptions o = go1(kTrot, 1.5);
  o.use_real_time_iteration();
  o.compute_delay = true;
  o.mpc_rate = 200;
  command_from_start(&o, forward_at(0.5));
  LeggedSimulation sim(host, o);
  const SimulationSummary s = sim.run(nullptr, nullptr);
  print("prepared at 200 Hz", s);
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_GT(s.mpc_prepared, 0.9 * s.mpc_updates) << s.mpc_prepared << " of " << s.mpc_updates;
}

TEST(Go1ClosedLoop, TurnsInPlaceAtTheCommandedYawRate) {
  Mpc::Command turn;
  turn.yaw_rate = 0.5;
  const Commanded r = trot_with(turn, "turn");
  // The commanded heading after 3 s, 1.5 rad (the 6 s scenario ends 0.02 rad short of it).
  EXPECT_NEAR(r.yaw, turn.yaw_rate * r.summary.sim_time, 0.1);
  EXPECT_LT(r.summary.distance_m, 0.1);
  // The summary's yaw, and its turn summed step by step, against MuJoCo's final base.
  EXPECT_DOUBLE_EQ(r.summary.final_yaw_rad, r.yaw);
  EXPECT_NEAR(r.summary.turned_rad, r.yaw, 1e-9);
  EXPECT_LT(r.summary.path_length_m, 0.3) << "in place";
}

// The plan's stance mask (the log's `stance` column) at each logged time.
std::vector<std::pair<double, std::string>> stance_log(const std::string& log) {
  std::istringstream in(log);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::istringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto col = std::find(header.begin(), header.end(), "stance") - header.begin();
  std::vector<std::pair<double, std::string>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    for (std::istringstream c(line); std::getline(c, line, ',');) cells.push_back(line);
    if (col < static_cast<long>(cells.size())) out.emplace_back(std::stod(cells[0]), cells[col]);
  }
  return out;
}

TEST(Go1ClosedLoop, ChangesItsGaitAtRunTime) {
  // Stand, trot from 0.6 s, stand again from 2.0 s: each change takes over at the next phase
  // boundary (0.6 s and 2.1 s with 0.3 s phases). Feet: FR, FL, RR, RL.
  PluginHost host;
  SimulationOptions o = go1({{"FR_foot", "FL_foot", "RR_foot", "RL_foot"}}, 3.0);
  SimulationOptions::CommandAt trot, stand;
  trot.time = 0.6;
  trot.gait = kTrot;
  stand.time = 2.0;
  stand.gait = {{"FR_foot", "FL_foot", "RR_foot", "RL_foot"}};
  o.commands = {trot, stand};
  LeggedSimulation sim(host, o);
  std::string log;
  const SimulationSummary s = sim.run(nullptr, &log);
  print("gait change", s);
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_EQ(s.wbc_failures, 0);
  int before = 0, trotting = 0, after = 0, wrong = 0;
  for (const auto& [t, mask] : stance_log(log)) {
    if (t < 0.59) {
      ++before;
      wrong += mask != "1111";
    } else if (t > 0.61 && t < 2.09) {
      ++trotting;
      wrong += mask != "0110" && mask != "1001";
    } else if (t > 2.11) {
      ++after;
      wrong += mask != "1111";
    }
  }
  EXPECT_GT(before, 0);
  EXPECT_GT(trotting, 0);
  EXPECT_GT(after, 0);
  EXPECT_EQ(wrong, 0) << "plans out of step with the gait changes";
  for (int f = 0; f < 4; ++f)
    EXPECT_GT(s.max_foot_lift[f], 0.03) << "foot " << f << " never lifted";
  EXPECT_LT(std::fabs(sim.data()->qvel[0]), 0.1) << "still moving after it stood again";
}

// Every `every`-th solve goes wrong, in turn: the backend fails, the solve times out, the
// model gives a non-finite number. The others go to the real backend.
class FaultyBackend final : public NlpBackend {
 public:
  FaultyBackend(std::shared_ptr<NlpBackend> inner, int every)
      : inner_(std::move(inner)), every_(every) {}
  std::string name() const override { return inner_->name(); }
  bool validate(const SolverOptions& o, std::string* why) const override {
    return inner_->validate(o, why);
  }
  SolverSummary solve(Nlp& nlp, const SolverOptions& options, NlpSolution* solution) override {
    if (++calls_ % every_ != 0) return inner_->solve(nlp, options, solution);
    switch ((calls_ / every_) % 3) {
      case 0: {
        ++failed_;
        SolverSummary s;
        s.status = SolverStatus::kNumericalError;
        s.message = "injected failure";
        s.backend = name();
        return s;
      }
      case 1: {
        ++timed_out_;
        SolverOptions o = options;
        o.time_limit_s = 1e-9;
        return inner_->solve(nlp, o, solution);
      }
      default: {
        ++non_finite_;
        NonFiniteNlp bad(nlp);
        return inner_->solve(bad, options, solution);
      }
    }
  }
  int failed_ = 0, timed_out_ = 0, non_finite_ = 0;

 private:
  class NonFiniteNlp final : public ForwardingNlp {
   public:
    using ForwardingNlp::ForwardingNlp;
    bool jacobian(const double*, double*) override { return false; }
    std::string failure_message() const override { return "injected: the model returned NaN"; }
  };
  std::shared_ptr<NlpBackend> inner_;
  int every_, calls_ = 0;
};

TEST(Go1ClosedLoop, KeepsTrottingThroughFailedLateAndNonFiniteSolves) {
  PluginHost host;
  SimulationOptions o = go1(kTrot, 3.0);
  auto faulty = std::make_shared<FaultyBackend>(host.make_backend("ocp_sqp", Config::map()), 4);
  o.backend_instance = faulty;
  command_from_start(&o, forward_at(0.5));
  LeggedSimulation sim(host, o);
  const SimulationSummary s = sim.run(nullptr, nullptr);
  print("faults", s);
  std::printf("faults: %d failed, %d timed out, %d non-finite of %d updates; %d counted\n",
              faulty->failed_, faulty->timed_out_, faulty->non_finite_, s.mpc_updates,
              s.mpc_failures);
  EXPECT_FALSE(s.fell);
  EXPECT_GE(s.mpc_updates, 40);
  EXPECT_GE(faulty->failed_ + faulty->timed_out_ + faulty->non_finite_, s.mpc_updates / 4 - 1);
  // A failure and a non-finite model leave no plan: the last good one holds and is counted.
  // A time-out returns the warm start, which is used where its violation is small enough.
  EXPECT_GE(s.mpc_failures, faulty->failed_ + faulty->non_finite_);
  EXPECT_LE(s.mpc_failures, faulty->failed_ + faulty->timed_out_ + faulty->non_finite_);
  EXPECT_GE(s.mean_forward_velocity, 0.8 * o.commands[0].command.forward);
}

// Up two 0.08 m steps at 0.4 m/s. On the full kinematics with one QP per cycle: its
// measured stance feet, maybe just before a riser, get no foothold region (imposed, its QPs
// were infeasible at each riser).
void trots_up_two_steps(bool full_kinematics) {
  PluginHost host;
  SimulationOptions o = go1(kTrot, 4.0);
  o.steps.at = {{0.45, 0.08}, {0.85, 0.16}};
  if (full_kinematics) {
    o.planner = "centroidal";
    o.use_real_time_iteration();
  }
  command_from_start(&o, forward_at(0.4));
  LeggedSimulation sim(host, o);
  const SimulationSummary s = sim.run(nullptr, nullptr);
  print(full_kinematics ? "steps, full kinematics" : "steps", s);
  EXPECT_FALSE(s.fell);
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_EQ(s.wbc_failures, 0);
  // Every foot past the upper riser, on or over the step's top (two of them swing), and the
  // base at its home height above the step.
  for (int f = 0; f < 4; ++f) {
    const int site = mj_name2id(sim.model(), mjOBJ_SITE, o.feet[f].c_str());
    EXPECT_GT(sim.data()->site_xpos[3 * site], 0.85 + o.steps.clearance) << o.feet[f];
    EXPECT_GT(sim.data()->site_xpos[3 * site + 2], 0.16 + o.foot_radius - 0.005) << o.feet[f];
  }
  EXPECT_NEAR(sim.data()->qpos[2], 0.16 + 0.288, 0.03);
}

TEST(Go1ClosedLoop, TrotsUpTwoSteps) { trots_up_two_steps(false); }
TEST(Go1ClosedLoop, TrotsUpTwoStepsOnTheFullKinematics) { trots_up_two_steps(true); }

// The humanoid on its soles: the MPC plans a wrench on each, the WBC holds them at their
// corners.
TEST(HumanoidClosedLoop, Stands) {
  PluginHost host;
  SimulationOptions o;
  o.model = testing::SourcePath("models/humanoid/humanoid.xml");
  o.soles = {"l_sole", "r_sole"};
  o.gait = {o.soles};
  o.compute_delay = false;
  o.duration = 2.0;
  o.schedule = Config::from_yaml_string("{weights: {momentum: 100}}");
  LeggedSimulation sim(host, o);
  const SimulationSummary s = sim.run(nullptr, nullptr);
  std::printf(
      "humanoid stand: lowest base %.3f m, tilt %.4f rad, drift %.4f m, MPC median %.0f ms\n",
      s.min_base_height, s.max_tilt, s.distance_m, s.mpc_solve_ms.median);
  EXPECT_FALSE(s.fell);
  EXPECT_LT(s.max_tilt, 0.02);
  EXPECT_LT(s.distance_m, 0.01);
  EXPECT_GT(s.min_base_height, 0.85);
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_EQ(s.wbc_failures, 0);
}

// The humanoid stepping in place: double support, left sole only, double, right sole only,
// 0.4 s each, on the real-time iteration. A horizon of four phases (1.6 s) sees the next
// single support coming; with two or three it fell in the second. With the footholds'
// weight at 100 the soles stepped inwards until they overlapped (0.043 m apart). With the
// compute delay, as the scenario: with the earlier weights it fell at 4.5-4.7 s.
TEST(HumanoidClosedLoop, StepsInPlace) {
  PluginHost host;
  SimulationOptions o;
  o.model = testing::SourcePath("models/humanoid/humanoid.xml");
  o.soles = {"l_sole", "r_sole"};
  o.gait = {o.soles, {"l_sole"}, o.soles, {"r_sole"}};
  o.phase_duration = 0.4;
  o.horizon_phases = 4;
  o.duration = 5.0;  // three steps of each sole
  o.schedule =
      Config::from_yaml_string("{weights: {momentum: 1, feet: 1.0e4, orientation: 1.0e4}}");
  o.use_real_time_iteration();
  LeggedSimulation sim(host, o);
  const SimulationSummary s = sim.run(nullptr, nullptr);
  std::printf(
      "humanoid steps: lowest base %.3f m, tilt %.4f rad, drift %.4f m, lifts %.3f %.3f m, soles "
      "%.3f m apart, MPC median %.0f ms\n",
      s.min_base_height, s.max_tilt, s.distance_m, s.max_foot_lift[0], s.max_foot_lift[1],
      s.min_foot_separation, s.mpc_solve_ms.median);
  EXPECT_FALSE(s.fell);
  EXPECT_GT(s.max_foot_lift[0], 0.04) << "the left sole never lifted";
  EXPECT_GT(s.max_foot_lift[1], 0.04) << "the right sole never lifted";
  EXPECT_GT(s.min_foot_separation, 0.13) << "the soles (0.1286 m wide) overlapped";
  EXPECT_LT(s.max_tilt, 0.1);
  EXPECT_LT(s.distance_m, 0.05);
  EXPECT_EQ(s.mpc_failures, 0);
  EXPECT_EQ(s.wbc_failures, 0);
}

TEST(Go1ClosedLoop, TakesALateralPushWhileTrotting) {
  PluginHost host;
  SimulationOptions o = go1(kTrot, 2.0);
  o.pushes.push_back({0.8, 0.1, Eigen::Vector3d(0, 60, 0)});  // 6 N s
  LeggedSimulation sim(host, o);
  const SimulationSummary s = sim.run(nullptr, nullptr);
  print("push", s);
  EXPECT_FALSE(s.fell);
  EXPECT_GT(s.min_base_height, 0.22);
  EXPECT_LT(s.max_tilt, 0.3);
  EXPECT_GT(s.distance_m, 0.02) << "the push did not move the robot";
}

}  // namespace
}  // namespace galileo::sim
