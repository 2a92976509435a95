// `galileo check-robot` end to end: the table, the exit codes and the JSON, on the bundled
// Go1 and on a copy whose home keyframe puts the feet 0.07 m under the floor.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

using testing::CliRun;
using testing::RunGalileo;

using galileo::testing::contains;

class CheckRobot : public testing::ScratchTest {
 protected:
  CheckRobot() : ScratchTest("galileo_check_robot") {}
  std::string go1_low() {
    std::ifstream in(testing::SourcePath("models/go1/go1.xml"));
    std::stringstream text;
    text << in.rdbuf();
    return write("go1_low.xml",
                 testing::Replaced(text.str(), "qpos=\"0 0 0.2878 ", "qpos=\"0 0 0.2178 "));
  }
};

const std::string kFeet = " --feet FR_foot,FL_foot,RR_foot,RL_foot --radius 0.023";

TEST_F(CheckRobot, PassesTheBundledRobots) {
  CliRun r = RunGalileo("check-robot " + testing::SourcePath("models/go1/go1.xml") + kFeet);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "pass  contacts on the ground at home")) << r.output;
  EXPECT_TRUE(contains(r.output, "0 failed, 0 warnings")) << r.output;
  r = RunGalileo("check-robot " + testing::SourcePath("models/humanoid/humanoid.xml") +
                 " --soles l_sole,r_sole --half-length 0.13 --half-width 0.064");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "2 contacts")) << r.output;
}

TEST_F(CheckRobot, RejectsFeetBelowTheFloor) {
  const std::string model = go1_low();
  CliRun r = RunGalileo("check-robot " + model + kFeet);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "fail  contacts on the ground at home")) << r.output;
  EXPECT_TRUE(contains(r.output, "RL_foot is 0.0700 m below the ground")) << r.output;
  r = RunGalileo("check-robot " + model + kFeet + " --json");
  EXPECT_EQ(r.code, 1) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("failed"), 1);
  EXPECT_EQ(j.at("contacts"), 4);
  bool found = false;
  for (const auto& c : j.at("checks"))
    if (c.at("name") == "contacts on the ground at home") {
      found = true;
      EXPECT_EQ(c.at("result"), "fail");
    }
  EXPECT_TRUE(found) << r.output;
}

// The MuJoCo closed loop checks the model it simulates before it runs anything.
TEST_F(CheckRobot, TheClosedLoopRefusesFeetBelowTheFloor) {
  const std::string scenario =
      write("low.yaml", "robot: {model: " + go1_low() +
                            ", feet: [FR_foot, FL_foot, RR_foot, RL_foot], foot_radius: 0.023}\n"
                            "gait: {cycle: [[FR_foot, FL_foot, RR_foot, RL_foot]]}\n");
  const CliRun r =
      RunGalileo("mpc -q " + scenario + " --duration 0.1 --out " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "fails galileo check-robot")) << r.output;
  EXPECT_TRUE(contains(r.output, "0.0700 m below the ground")) << r.output;
}

TEST_F(CheckRobot, BadInputIsAnError) {
  CliRun r = RunGalileo("check-robot " + (dir_ / "missing.xml").string() + kFeet);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "does not load")) << r.output;
  r = RunGalileo("check-robot " + testing::SourcePath("models/go1/go1.xml") + " --feet FR_fot");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "has no site 'FR_fot'")) << r.output;
  r = RunGalileo("check-robot " + testing::SourcePath("models/humanoid/humanoid.xml") +
                 " --soles l_sole");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--half-length")) << r.output;
}

}  // namespace
}  // namespace galileo
