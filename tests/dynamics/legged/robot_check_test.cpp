// galileo::legged::check_robot on the bundled robots and on broken copies of the Go1 whose
// faults are known exactly: a home keyframe 0.07 m too low, feet named without their
// radius, a calf outside its range, position servos instead of torque motors.
#include "galileo/legged/robot_check.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"
#include "galileo/legged/centroidal_model.hpp"
#include "testing/testing.hpp"

namespace galileo::legged {
namespace {

using Result = RobotCheck::Result;

const std::vector<std::string> kFeet = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};
constexpr double kRadius = 0.023;

std::vector<ContactSpec> go1_feet(double radius) {
  std::vector<ContactSpec> out;
  for (const std::string& f : kFeet) out.push_back(ContactSpec::point(f, radius));
  return out;
}

// A copy of the Go1 with `from` replaced by `to` (every occurrence).
std::string go1_variant(const std::string& name, const std::string& from, const std::string& to) {
  std::ifstream in(testing::SourcePath("models/go1/go1.xml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  for (; at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  const std::string path = ::testing::TempDir() + "/" + name + ".xml";
  std::ofstream(path) << s;
  return path;
}

RobotCheck find(const std::vector<RobotCheck>& checks, const std::string& name) {
  for (const RobotCheck& c : checks)
    if (c.name == name) return c;
  ADD_FAILURE() << "no check " << name;
  return {};
}

using galileo::testing::contains;

const char* const kHome = "<key name=\"home\" qpos=\"0 0 0.2878 ";

TEST(RobotCheck, BundledRobotsPassAsStrictlyAsTheClosedLoop) {
  RobotCheckOptions closed;
  closed.closed_loop = true;
  const RobotModel go1 =
      RobotModel::load(testing::SourcePath("models/go1/go1.xml"), go1_feet(kRadius));
  for (const RobotCheck& c : check_robot(go1, closed))
    EXPECT_EQ(c.result, Result::kPass) << c.name << ": " << c.detail;
  const std::vector<ContactSpec> soles = {ContactSpec::flat("l_sole", 0.13, 0.064),
                                          ContactSpec::flat("r_sole", 0.13, 0.064)};
  const RobotModel humanoid =
      RobotModel::load(testing::SourcePath("models/humanoid/humanoid.xml"), soles);
  for (const RobotCheck& c : check_robot(humanoid, closed))
    EXPECT_EQ(c.result, Result::kPass) << c.name << ": " << c.detail;
}

TEST(RobotCheck, FeetBelowTheFloorFailWithTheHeightThatFixesThem) {
  const std::string path = go1_variant("go1_low", kHome, "<key name=\"home\" qpos=\"0 0 0.2178 ");
  const RobotModel robot = RobotModel::load(path, go1_feet(kRadius));
  const RobotCheck c = find(check_robot(robot), "contacts on the ground at home");
  EXPECT_EQ(c.result, Result::kFail);
  EXPECT_TRUE(contains(c.detail, "FR_foot is 0.0700 m below the ground")) << c.detail;
  EXPECT_TRUE(contains(c.detail, "a home base height of 0.2878 m puts them on it")) << c.detail;
  // The legged dynamics refuse it where the problem file names it.
  Config spec = Config::from_yaml_string(
      "{model: " + path + ", feet: [{site: FR_foot, radius: " + std::to_string(kRadius) + "}]}");
  try {
    CentroidalModel::from_config(spec);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "model: robot model")) << e.what();
    EXPECT_TRUE(contains(e.what(), "fails galileo check-robot")) << e.what();
    EXPECT_TRUE(contains(e.what(), "0.0700 m below the ground")) << e.what();
  }
}

TEST(RobotCheck, FeetAboveTheFloorWarnOfflineAndFailForTheClosedLoop) {
  const RobotModel robot =
      RobotModel::load(testing::SourcePath("models/go1/go1.xml"), go1_feet(0.0));
  const std::string name = "contacts on the ground at home";
  const RobotCheck offline = find(check_robot(robot), name);
  EXPECT_EQ(offline.result, Result::kWarn);
  EXPECT_TRUE(contains(offline.detail, "0.0230 m above the ground")) << offline.detail;
  EXPECT_TRUE(contains(offline.detail, "the feet need their sphere's radius")) << offline.detail;
  RobotCheckOptions closed;
  closed.closed_loop = true;
  EXPECT_EQ(find(check_robot(robot, closed), name).result, Result::kFail);
}

TEST(RobotCheck, AJointOutsideItsRangeAtHomeFails) {
  const std::string path = go1_variant("go1_calf", "0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8",
                                       "0 0.9 -3.0 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8");
  const RobotCheck c = find(check_robot(RobotModel::load(path, {})), "joint limits around home");
  EXPECT_EQ(c.result, Result::kFail);
  EXPECT_TRUE(contains(c.detail, "FR_calf_joint is at -3.0000 rad, outside [-2.8180, -0.8880]"))
      << c.detail;
}

TEST(RobotCheck, PositionServosAreNotTorqueMotors) {
  const std::string path = go1_variant("go1_servo", "<motor name=", "<position kp=\"50\" name=");
  const RobotModel robot = RobotModel::load(path, {});
  EXPECT_EQ(find(check_robot(robot), "torque motors").result, Result::kWarn);
  RobotCheckOptions closed;
  closed.closed_loop = true;
  const RobotCheck c = find(check_robot(robot, closed), "torque motors");
  EXPECT_EQ(c.result, Result::kFail);
  EXPECT_TRUE(contains(c.detail, "a servo, not a torque <motor>")) << c.detail;
  EXPECT_TRUE(contains(c.detail, "FR_hip_joint")) << c.detail;
  EXPECT_FALSE(failures(check_robot(robot, closed)).empty());
}

}  // namespace
}  // namespace galileo::legged
