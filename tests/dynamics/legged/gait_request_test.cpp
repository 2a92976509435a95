// The gait schedule's typed request: a minimal one has the documented defaults, one read
// from YAML writes the problem one built in code writes, and bad parameters are errors
// that say what is wrong and where.
#include <gtest/gtest.h>

#include <cmath>

#include "galileo/core/error.hpp"
#include "galileo/legged/gait.hpp"
#include "testing/testing.hpp"

namespace galileo::legged {
namespace {

std::string dynamics_yaml(const std::string& type) {
  return "  dynamics:\n    type: " + type +
         "\n    model: " + testing::SourcePath("models/go1/go1.xml") +
         "\n    feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
         " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]\n";
}

// The schedule's parameters, as the problem loader hands them over.
Config schedule(const std::string& extra, const std::string& type = "centroidal") {
  return Config::from_yaml_string("schedule:\n  type: gait\n" + dynamics_yaml(type) + extra,
                                  "test.yaml")
      .at("schedule");
}

CentroidalModel model_of(const Config& params) {
  return CentroidalModel::from_config(params.at("dynamics"));
}

// Every documented default but the gait's and the control degree's.
void expect_documented_defaults(const GaitRequest& r) {
  EXPECT_EQ(r.cycles, 1);
  EXPECT_EQ(r.phase_duration, std::vector<double>{0.3});
  EXPECT_EQ(r.settle, 0.05);
  EXPECT_EQ(r.finish, 0.0);
  EXPECT_EQ(r.first_phase_elapsed, 0.0);
  EXPECT_EQ(r.first_phase_number, 0);
  EXPECT_EQ(r.segments, 3);
  EXPECT_EQ(r.degree, 3);
  EXPECT_TRUE(r.start.position.hasNaN());
  EXPECT_TRUE(std::isnan(r.start.yaw));
  EXPECT_TRUE(r.start.joints.empty());
  EXPECT_TRUE(r.start.state.empty());
  EXPECT_FALSE(r.start.feet_on_ground);
  EXPECT_TRUE(r.start.swing_targets.empty());
  EXPECT_TRUE(r.goal.displacement.isZero(0));
  EXPECT_TRUE(r.goal.velocity.isZero(0));
  EXPECT_EQ(r.goal.yaw, 0.0);
  EXPECT_EQ(r.goal.yaw_rate, 0.0);
  EXPECT_TRUE(r.goal.at_rest);
  EXPECT_TRUE(std::isnan(r.height));
  EXPECT_FALSE(r.home_height);
  EXPECT_EQ(r.friction, 0.7);
  EXPECT_EQ(r.cone, "pyramid");
  EXPECT_EQ(r.clearance, 0.08);
  EXPECT_TRUE(r.terrain.flat());
  EXPECT_EQ(r.terrain.height, 0.0);
  EXPECT_EQ(r.terrain.margin, 0.02);
  EXPECT_TRUE(std::isnan(r.max_force));
  EXPECT_EQ(r.joint_velocity_limit, 20.0);
  EXPECT_EQ(r.foot_velocity_limit, 5.0);
  EXPECT_TRUE(r.reach.empty());
  EXPECT_EQ(r.weights.momentum, 1.0);
  EXPECT_EQ(r.weights.position, 100.0);
  EXPECT_EQ(r.weights.orientation, 100.0);
  EXPECT_EQ(r.weights.force, 1e-2);
  EXPECT_EQ(r.weights.joints, 1.0);
  EXPECT_EQ(r.weights.joint_rate, 1e-2);
  EXPECT_EQ(r.weights.foot_velocity, 1e-2);
  EXPECT_TRUE(std::isnan(r.weights.feet));
}

TEST(GaitRequest, AMinimalRequestHasTheDocumentedDefaults) {
  const Config params = schedule("  gait: trot\n");
  const CentroidalModel model = model_of(params);
  const GaitRequest read = read_gait_request(params, model);
  expect_documented_defaults(read);
  EXPECT_FALSE(read.rigid_body);
  EXPECT_EQ(read.gait, (std::vector<std::vector<int>>{{1, 2}, {0, 3}}));
  EXPECT_EQ(read.control_degree.value_or(-1), 3);  // the degree's

  GaitRequest built;
  expect_documented_defaults(built);
  EXPECT_FALSE(built.control_degree.has_value());
  // In code the defaults write what the reader's defaults write.
  built.dynamics = params.at("dynamics");
  built.gait = named_gait("trot", 4);
  EXPECT_TRUE(write_gait(built, model, params.location())
                  .same_content(write_gait(read, model, params.location())));
}

TEST(GaitRequest, NamedGaitsAndFeet) {
  EXPECT_EQ(named_gait("stand", 4), (std::vector<std::vector<int>>{{0, 1, 2, 3}}));
  EXPECT_EQ(named_gait("pronk", 4), (std::vector<std::vector<int>>{{0, 1, 2, 3}, {}}));
  EXPECT_EQ(named_gait("walk", 2), (std::vector<std::vector<int>>{{0, 1}, {0}, {0, 1}, {1}}));
  EXPECT_TRUE(named_gait("walk", 4).empty());
  EXPECT_TRUE(named_gait("gallop", 4).empty());
  const CentroidalModel model = model_of(schedule("  gait: trot\n"));
  EXPECT_EQ(foot_index(model, "RR_foot"), 2);
  EXPECT_EQ(foot_index(model, "RR_fot"), -1);
}

// A full kinematics' request with every parameter the schedule reads.
TEST(GaitRequest, ReadFromYamlItWritesWhatTheOneBuiltInCodeWrites) {
  const Config params = schedule(
      "  gait: [[FL_foot, RR_foot], [FR_foot, RL_foot]]\n  phase_duration: [0.25, 0.2]\n"
      "  settle: 0.1\n  finish: 0.15\n  first_phase_elapsed: 0.05\n  first_phase_number: 4\n"
      "  segments: 2\n  degree: 4\n  control_degree: 3\n"
      "  start: {position: [0.1, 0.2, 0.3], yaw: 0.2, joints: home}\n"
      "  goal: {displacement: [0.3, 0.1, 0.05], velocity: [0.2, 0], yaw: 0.1, yaw_rate: 0.2, "
      "at_rest: false}\n"
      "  height: home\n  friction: 0.5\n  cone: smooth\n  clearance: 0.06\n  max_force: 300\n"
      "  joint_velocity_limit: 15\n"
      "  terrain: {margin: 0.03, regions: [{height: 0, vertices: [[-1, -1], [0.4, -1], [0.4, 1], "
      "[-1, 1]]},"
      " {height: 0.05, vertices: [[0.45, -1], [2, -1], [2, 1], [0.45, 1]]}]}\n"
      "  weights: {momentum: 2, position: 1.0e4, orientation: 1.0e3, force: 1.0e-3, joints: 3,"
      " joint_rate: 0.5, feet: 4}\n");
  const CentroidalModel model = model_of(params);
  const GaitRequest read = read_gait_request(params, model);

  GaitRequest r;
  r.dynamics = Config::from_yaml_string("schedule:\n" + dynamics_yaml("centroidal"), "test.yaml")
                   .at("schedule")
                   .at("dynamics");
  r.gait = {{1, 2}, {0, 3}};
  r.phase_duration = {0.25, 0.2};
  r.settle = 0.1;
  r.finish = 0.15;
  r.first_phase_elapsed = 0.05;
  r.first_phase_number = 4;
  r.segments = 2;
  r.degree = 4;
  r.control_degree = 3;
  r.start.position = Eigen::Vector3d(0.1, 0.2, 0.3);
  r.start.yaw = 0.2;
  const std::vector<double>& home = model.robot().home;
  r.start.joints.assign(home.begin() + 7, home.end());
  r.goal.displacement = Eigen::Vector3d(0.3, 0.1, 0.05);
  r.goal.velocity = Eigen::Vector2d(0.2, 0);
  r.goal.yaw = 0.1;
  r.goal.yaw_rate = 0.2;
  r.goal.at_rest = false;
  r.home_height = true;
  r.friction = 0.5;
  r.cone = "smooth";
  r.clearance = 0.06;
  r.max_force = 300;
  r.joint_velocity_limit = 15;
  r.terrain.margin = 0.03;
  r.terrain.regions = {SteppableRegion::make({{-1, -1}, {0.4, -1}, {0.4, 1}, {-1, 1}}, 0.0),
                       SteppableRegion::make({{0.45, -1}, {2, -1}, {2, 1}, {0.45, 1}}, 0.05)};
  r.weights.momentum = 2;
  r.weights.position = 1e4;
  r.weights.orientation = 1e3;
  r.weights.force = 1e-3;
  r.weights.joints = 3;
  r.weights.joint_rate = 0.5;
  r.weights.feet = 4;

  const Config written = write_gait(read, model, params.location());
  EXPECT_TRUE(written.same_content(write_gait(r, model, params.location())));
  // The parameters make a difference.
  r.weights.feet = 0.0;
  EXPECT_FALSE(written.same_content(write_gait(r, model, params.location())));
}

// The rigid body's: a measured state put down, a swing aimed, its own limits and weights.
TEST(GaitRequest, ARigidBodysRequestFromAStateAsAnMpcWritesIt) {
  const std::string state =
      "[0.5, 0.1, -0.2, 0.01, 0.02, 0.03, 0.05, 0.02, 0.2588, 0.998, 0.01, -0.02, 0.06,"
      " 0.24, -0.12, 0.04, 0.23, 0.13, 0.023, -0.14, -0.12, 0.023, -0.13, 0.13, 0.05]";
  const Config params = schedule(
      "  gait: trot\n  settle: 0\n  start: {state: " + state +
          ", feet_on_ground: true, swing_targets: {FR_foot: [0.5, -0.13]}}\n"
          "  goal: {velocity: [0.3, 0], at_rest: false}\n  foot_velocity_limit: 3\n  reach: [0.2, "
          "0.1, 0.12]\n"
          "  weights: {feet: 3, foot_velocity: 0.2}\n"
          "  terrain: {regions: [{height: 0, vertices: [[-1, -1], [0.4, -1], [0.4, 1], [-1, 1]]},"
          " {height: 0.05, vertices: [[0.45, -1], [2, -1], [2, 1], [0.45, 1]]}]}\n",
      "single_rigid_body");
  const CentroidalModel model = model_of(params);
  const GaitRequest read = read_gait_request(params, model);
  EXPECT_TRUE(read.rigid_body);
  ASSERT_EQ(read.start.swing_targets.count(0), 1u);

  GaitRequest r;
  r.dynamics = params.at("dynamics");
  r.rigid_body = true;
  r.gait = named_gait("trot", 4);
  r.settle = 0.0;
  r.start.state = {0.5,   0.1,   -0.2,  0.01,  0.02,  0.03,  0.05, 0.02, 0.2588,
                   0.998, 0.01,  -0.02, 0.06,  0.24,  -0.12, 0.04, 0.23, 0.13,
                   0.023, -0.14, -0.12, 0.023, -0.13, 0.13,  0.05};
  r.start.feet_on_ground = true;
  r.start.swing_targets[0] = Eigen::Vector2d(0.5, -0.13);
  r.goal.velocity = Eigen::Vector2d(0.3, 0);
  r.goal.at_rest = false;
  r.foot_velocity_limit = 3;
  r.reach = {0.2, 0.1, 0.12};
  r.weights.feet = 3;
  r.weights.foot_velocity = 0.2;
  r.terrain.regions = {SteppableRegion::make({{-1, -1}, {0.4, -1}, {0.4, 1}, {-1, 1}}, 0.0),
                       SteppableRegion::make({{0.45, -1}, {2, -1}, {2, 1}, {0.45, 1}}, 0.05)};
  EXPECT_TRUE(write_gait(read, model, params.location())
                  .same_content(write_gait(r, model, params.location())));
}

// The message of reading `extra`, which must fail.
std::string error_of(const std::string& extra, const std::string& type = "centroidal") {
  const Config params = schedule(extra, type);
  const CentroidalModel model = model_of(params);
  try {
    read_gait_request(params, model);
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << extra;
  return "";
}

// Each error names the file, the line (the parameters after the spec start on line 7) and the key
// path.
TEST(GaitRequest, BadParametersAreLocatedErrors) {
  EXPECT_EQ(error_of("  gait: gallop\n"),
            "test.yaml:7:9: schedule.gait: gait 'gallop' is not known for 4 feet (four feet: "
            "stand, trot, pace, "
            "bound, pronk; two feet: stand, walk; or a list of stance sets)");
  EXPECT_EQ(error_of("  gait: [[FR_foot], [FL_fot]]\n"),
            "test.yaml:7:21: schedule.gait[1]: 'FL_fot' is not one of the feet");
  EXPECT_EQ(error_of("  gait: trot\n  phase_duration: [0.3, -0.1]\n"),
            "test.yaml:8:19: schedule.phase_duration: phase durations must be positive");
  EXPECT_EQ(error_of("  gait: trot\n  settle: -0.1\n"),
            "test.yaml:2:3: schedule: settle and finish must not be negative");
  EXPECT_EQ(error_of("  gait: trot\n  start: {position: [0, 0]}\n"),
            "test.yaml:8:21: schedule.start.position: expected 3 numbers, got 2");
  EXPECT_EQ(error_of("  gait: trot\n  start: {state: [0, 0, 0]}\n"),
            "test.yaml:8:18: schedule.start.state: expected 25 numbers, got 3");
  EXPECT_EQ(error_of("  gait: trot\n  goal: {velocity: [1, 0, 0]}\n"),
            "test.yaml:8:20: schedule.goal.velocity: expected 2 numbers, got 3");
  EXPECT_EQ(error_of("  gait: trot\n  settle: 0\n  start: {swing_targets: {FL_foot: [0, 0]}}\n"),
            "test.yaml:9:36: schedule.start.swing_targets.FL_foot: 'FL_foot' is in stance at the "
            "start: only a "
            "swinging foot has a target");
  EXPECT_EQ(error_of("  gait: trot\n  reach: [0.1, 0]\n", "single_rigid_body"),
            "test.yaml:8:10: schedule.reach: expected 3 numbers, got 2");
  EXPECT_EQ(error_of("  gait: trot\n  reach: [0.1, 0, 0.1]\n", "single_rigid_body"),
            "test.yaml:8:10: schedule.reach: reach: three positive half sizes (m)");
  // The limits, the mesh and the weights at the user's own keys, not at the problem's that
  // the schedule writes.
  EXPECT_EQ(error_of("  gait: trot\n  friction: -1\n"),
            "test.yaml:8:13: schedule.friction: friction must be positive");
  EXPECT_EQ(error_of("  gait: trot\n  clearance: -0.1\n"),
            "test.yaml:8:14: schedule.clearance: clearance must not be negative (m)");
  EXPECT_EQ(error_of("  gait: trot\n  max_force: 0\n"),
            "test.yaml:8:14: schedule.max_force: max_force must be positive (N)");
  EXPECT_EQ(error_of("  gait: trot\n  cone: octagon\n"),
            "test.yaml:8:9: schedule.cone: cone must be pyramid or smooth");
  EXPECT_EQ(error_of("  gait: trot\n  foot_velocity_limit: -1\n", "single_rigid_body"),
            "test.yaml:8:24: schedule.foot_velocity_limit: foot_velocity_limit must be positive "
            "(m/s)");
  EXPECT_EQ(error_of("  gait: trot\n  joint_velocity_limit: 0\n"),
            "test.yaml:8:25: schedule.joint_velocity_limit: joint_velocity_limit must be "
            "positive (rad/s)");
  EXPECT_EQ(error_of("  gait: trot\n  segments: 0\n"),
            "test.yaml:8:13: schedule.segments: segments must be at least 1");
  EXPECT_EQ(error_of("  gait: trot\n  degree: 99\n"),
            "test.yaml:8:11: schedule.degree: degree must be in [1, 40]");
  EXPECT_EQ(error_of("  gait: trot\n  degree: 3\n  control_degree: 7\n"),
            "test.yaml:9:19: schedule.control_degree: control_degree must be in [1, degree]");
  EXPECT_EQ(error_of("  gait: trot\n  weights: {momentum: -5}\n"),
            "test.yaml:8:23: schedule.weights.momentum: momentum must not be negative (a "
            "weight)");
  EXPECT_EQ(error_of("  gait: []\n  settle: 0\n"),
            "test.yaml:7:9: schedule.gait: no phases: the gait is empty and there is no settle or "
            "finish phase");
}

// A request built in code is checked when written.
TEST(GaitRequest, ABadRequestBuiltInCodeIsRefusedWhenWritten) {
  const Config params = schedule("  gait: trot\n");
  const CentroidalModel model = model_of(params);
  const auto message = [&](GaitRequest r) {
    r.dynamics = params.at("dynamics");
    try {
      write_gait(r, model);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  GaitRequest r;
  r.gait = {{0, 4}};
  EXPECT_NE(message(r).find("contact indices in [0, 4)"), std::string::npos) << message(r);
  r.gait = named_gait("trot", 4);
  r.phase_duration = {};
  EXPECT_NE(message(r).find("phase_duration"), std::string::npos) << message(r);
  r.phase_duration = {0.3, 0.0};
  EXPECT_NE(message(r).find("phase durations must be positive"), std::string::npos) << message(r);
  r.phase_duration = {0.3};
  r.start.state = {0, 0, 0};
  EXPECT_NE(message(r).find("start.state: 25 numbers"), std::string::npos) << message(r);
  r.start.state.clear();
  r.start.swing_targets[1] = Eigen::Vector2d(0, 0);  // settling: every foot in stance
  EXPECT_NE(message(r).find("swing_targets"), std::string::npos) << message(r);
}

}  // namespace
}  // namespace galileo::legged
