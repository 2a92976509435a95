// `galileo check-plugin` end to end: it passes every bundled manifold, dynamics model and
// term that it checks, fails each deliberately broken test plugin with the check that names
// the fault (exit 1), checks a library whole, and answers bad input with exit 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

using testing::CliRun;
using testing::RunGalileo;

using galileo::testing::contains;

const std::string kBroken = std::string(GALILEO_TEST_PLUGIN_DIR) + "/test_broken.so";

TEST(CheckPlugin, PassesEveryBundledPlugin) {
  const std::string go1 = testing::SourcePath("models/go1/go1.xml");
  const std::string feet = "feet: [{site: FR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]";
  const std::string centroidal = "'{type: centroidal, model: " + go1 + ", " + feet + "}'";
  const std::string srb = "'{type: single_rigid_body, model: " + go1 + ", " + feet + "}'";
  const std::string di = "'{type: double_integrator, dim: 2}'";
  const std::vector<std::string> cases = {
      "euclidean --params '{dim: 3}'",
      "so3",
      "se3",
      "r3xso3",
      "s2",
      "brachistochrone",
      "integrator --params '{order: 3, dim: 2}'",
      "double_integrator",
      "bryson_denham",
      "van_der_pol --params '{mu: 1.5}'",
      "hypersensitive",
      "spherical_pendulum --params '{length: 0.5}'",
      "rigid_body_attitude --params '{inertia: [1, 2, 3]}'",
      "free_flyer --params '{mass: 2, inertia: [1, 2, 3]}'",
      "free_flyer --manifold '[r3xso3, {type: euclidean, dim: 6}]'",
      "centroidal --samples 3 --params '{model: " + go1 + ", " + feet + "}'",
      "single_rigid_body --samples 3 --params '{model: " + go1 + ", " + feet + "}'",
      "quadratic --kind running_cost --dynamics " + di +
          " --params '{state_weights: [1, 2, 3, 4], control_weights: [1, 1]}'",
      "linear --kind running_cost --dynamics " + di +
          " --params '{state_coefficients: [1, 0, 2, 0], control_coefficients: [0, 1]}'",
      "quadratic --kind terminal_cost --dynamics " + di + " --params '{weights: [1, 2, 3, 4]}'",
      "duration --dynamics " + di,
      "linear --kind path_constraint --dynamics " + di +
          " --params '{state: [[1, 0, 1, 0]], lower: [-1], upper: [1]}'",
      "legged_contact --samples 3 --dynamics " + centroidal +
          " --params '{stance: [FR_foot], duration: 0.3}'",
      "legged_contact --samples 3 --dynamics " + srb +
          " --params '{stance: [RL_foot], duration: 0.3}'",
      "legged_feet --samples 3 --dynamics " + centroidal +
          " --params '{feet: [FR_foot], targets: [[0.1, 0.2]]}'",
  };
  for (const std::string& c : cases) {
    const CliRun r = RunGalileo("check-plugin " + c);
    EXPECT_EQ(r.code, 0) << c << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, "1 plugin(s), 0 failed")) << c << "\n" << r.output;
    EXPECT_FALSE(contains(r.output, "FAIL")) << c << "\n" << r.output;
  }
}

TEST(CheckPlugin, FailsEachBrokenPluginWhereItIsBroken) {
  const std::string env = "GALILEO_PLUGIN_PATH=" + std::string(GALILEO_TEST_PLUGIN_DIR);
  CliRun r = RunGalileo("check-plugin warped_line", env);
  EXPECT_EQ(r.code, 0) << r.output;
  r = RunGalileo("check-plugin blind_warped_line", env);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "FAIL  tangent rate at the reference x")) << r.output;
  r = RunGalileo("check-plugin bad_jacobian_line", env);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "FAIL  Jacobians of plus")) << r.output;
  r = RunGalileo("check-plugin half_derivative", env);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "FAIL  Jacobian against differences")) << r.output;
}

TEST(CheckPlugin, ChecksALibraryWhole) {
  CliRun r = RunGalileo("check-plugin " + kBroken);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "4 plugin(s), 3 failed")) << r.output;
  r = RunGalileo("check-plugin " + kBroken + " --json");
  EXPECT_EQ(r.code, 1) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("failed"), 3);
  ASSERT_EQ(j.at("plugins").size(), 4u);
  for (const auto& p : j.at("plugins"))
    EXPECT_EQ(p.at("passed").get<bool>(), p.at("name") == "warped_line") << p.dump();
}

TEST(CheckPlugin, BadInputIsAnError) {
  CliRun r = RunGalileo("check-plugin no_such_plugin");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "no plugin named 'no_such_plugin'")) << r.output;
  r = RunGalileo("check-plugin /nonexistent/lib.so");
  EXPECT_EQ(r.code, 2) << r.output;
  r = RunGalileo("check-plugin s2 --samples 0");
  EXPECT_EQ(r.code, 2) << r.output;
  r = RunGalileo("check-plugin spherical_pendulum --params '{length: [0.5'");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "YAML")) << r.output;
  // A term needs a phase; a factory refusing its parameters is a failed check that says why.
  r = RunGalileo("check-plugin duration");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "give its dynamics with --dynamics")) << r.output;
  r = RunGalileo("check-plugin euclidean");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "euclidean needs 'dim'")) << r.output;
  EXPECT_TRUE(contains(r.output, "give them with --params")) << r.output;
}

}  // namespace
}  // namespace galileo
