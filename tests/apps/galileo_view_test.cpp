// `galileo view` end to end: the page it writes holds everything (three.js and the replay),
// the replay poses the run's model and world, and bad input gets exit code 2 and a message.
// tests/apps/viewer_browser_test.mjs (label browser) checks that the page renders.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using testing::CliRun;

CliRun run(const std::string& args, const std::string& executable = "") {
  return testing::RunGalileo(args, "", executable);
}

std::string read(const fs::path& path) { return testing::ReadFile(path); }

using galileo::testing::contains;

int count(const std::string& s, const std::string& part) {
  int n = 0;
  for (auto at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

// The replay's JSON, from its script element.
json replay_of(const std::string& page) {
  const std::string open = "<script id=\"replay\" type=\"application/json\">";
  const auto from = page.find(open);
  if (from == std::string::npos) return json();
  const auto to = page.find("</script>", from);
  return json::parse(page.substr(from + open.size(), to - from - open.size()));
}

class View : public testing::ScratchTest {
 protected:
  View() : ScratchTest("galileo_view_") {}
  // A short `galileo mpc` run of a bundled scenario.
  std::string mpc(const std::string& scenario, double duration) {
    const std::string out = (dir_ / fs::path(scenario).stem()).string();
    const CliRun r = run("mpc " + testing::SourcePath("examples/scenarios/" + scenario) +
                         " --duration " + std::to_string(duration) + " -q --out " + out);
    EXPECT_EQ(r.code, 0) << r.output;
    return out;
  }
  // A `galileo solve` of a bundled problem file.
  std::string solve(const std::string& example) {
    const std::string out = (dir_ / fs::path(example).stem()).string();
    const CliRun r =
        run("solve " + testing::SourcePath("examples/" + example) + " -q --out " + out);
    EXPECT_EQ(r.code, 0) << r.output;
    return out;
  }
};

TEST_F(View, WritesOneSelfContainedPageThatPosesTheRun) {
  const std::string out = mpc("go1_stand.yaml", 0.3);
  const CliRun r = run("view " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "wrote " + out + "/replay.html: 16 frames")) << r.output;
  const std::string page = read(fs::path(out) / "replay.html");
  // Nothing to fetch: no script or style from elsewhere; three.js is inside.
  EXPECT_FALSE(contains(page, "<script src")) << "an external script";
  EXPECT_FALSE(contains(page, "<link")) << "an external style sheet";
  EXPECT_EQ(count(page, "<script"), 4);
  EXPECT_TRUE(contains(page, "Three.js Authors")) << "three.js is not inlined";
  EXPECT_FALSE(contains(page, "__GALILEO_")) << "a placeholder was left";
  EXPECT_FALSE(fs::exists(fs::path(out) / ("replay.html.tmp." + std::to_string(::getpid()))));

  const json replay = replay_of(page);
  ASSERT_TRUE(replay.is_object());
  EXPECT_EQ(replay["title"], "go1_stand");
  ASSERT_EQ(replay["t"].size(), 16u);  // the 100 Hz log's rows at 50 Hz, and its last one
  EXPECT_NEAR(replay["t"][1].get<double>() - replay["t"][0].get<double>(), 0.02, 1e-9);
  // The Go1's 29 geoms, the floor in the world, the rest on its 13 moving bodies.
  ASSERT_EQ(replay["geoms"].size(), 29u);
  int world = 0, capsules = 0;
  for (const json& g : replay["geoms"]) {
    world += g["body"] == -1;
    capsules += g["type"] == "capsule";
  }
  EXPECT_EQ(world, 1);
  EXPECT_EQ(capsules, 16);
  ASSERT_EQ(replay["poses"][0].size(), 7u * 13u);
  // The trunk's pose is the log's base pose, row 0.
  std::ifstream log(fs::path(out) / "log.csv");
  std::string header, row;
  std::getline(log, header);
  std::getline(log, row);
  std::stringstream fields(row);
  std::vector<double> v;
  for (std::string f; std::getline(fields, f, ',') && v.size() < 8;) v.push_back(std::stod(f));
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(replay["poses"][0][k].get<double>(), v[1 + k], 1e-4) << k;
  EXPECT_EQ(replay["feet"], json({"FR_foot", "FL_foot", "RR_foot", "RL_foot"}));
  // Standing, the planned forces carry the robot's weight.
  double fz = 0;
  for (int f = 0; f < 4; ++f) fz += replay["forces"][10][3 * f + 2].get<double>();
  const double weight = replay["mass"].get<double>() * replay["gravity"].get<double>();
  EXPECT_NEAR(fz, weight, 0.1 * weight);
  EXPECT_EQ(replay["stance"][10], "1111");
  EXPECT_TRUE(replay["regions"].empty());
  ASSERT_TRUE(replay["plan"].is_object());
  EXPECT_EQ(replay["plan"]["feet"][0].size(), 12u);
}

TEST_F(View, DrawsTheScenarioStepsAndTheirSteppableRegions) {
  const std::string out = mpc("go1_trot_steps.yaml", 0.1);
  const std::string html = (dir_ / "steps.html").string();
  const CliRun r = run("view " + out + " --out " + html + " --rate 100");
  ASSERT_EQ(r.code, 0) << r.output;
  const json replay = replay_of(read(html));
  ASSERT_TRUE(replay.is_object());
  EXPECT_EQ(replay["t"].size(), 10u);  // every row at 100 Hz
  int world_boxes = 0;
  for (const json& g : replay["geoms"]) world_boxes += g["body"] == -1 && g["type"] == "box";
  EXPECT_EQ(world_boxes, 2) << "the two steps";
  ASSERT_EQ(replay["regions"].size(), 3u);
  const double heights[] = {0.0, 0.08, 0.16};
  for (int i = 0; i < 3; ++i)
    EXPECT_DOUBLE_EQ(replay["regions"][i]["height"].get<double>(), heights[i]);
  EXPECT_EQ(replay["regions"][1]["vertices"][0], json({0.64, -1.0}))
      << "0.04 m clear of the first riser";
}

TEST_F(View, MissingFolder) {
  const CliRun r = run("view " + (dir_ / "nope").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "run folder '" + (dir_ / "nope").string() + "' does not exist"))
      << r.output;
}

TEST_F(View, FolderWithoutALog) {
  write("solve/summary.json", "{}");
  const CliRun r = run("view " + (dir_ / "solve").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "has neither log.csv nor trajectory_dense.csv: galileo view replays what "
                       "galileo mpc --out DIR or galileo solve --out DIR writes"))
      << r.output;
}

// An offline plan of the Go1 trotting in place, replayed: its poses, its forces, and its
// contact schedule (from bounds.csv) with the stance feet where the plan put them, on the
// ground one radius up, as MuJoCo's kinematics of the plan's joint angles finds them.
TEST_F(View, ReplaysAnOfflineLeggedSolve) {
  const std::string out = solve("go1_trot_in_place.yaml");
  const CliRun r = run("view " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const json replay = replay_of(read(fs::path(out) / "replay.html"));
  ASSERT_TRUE(replay.is_object());
  EXPECT_EQ(replay["kind"], "solve");
  EXPECT_EQ(replay["title"], "go1_trot_in_place");
  EXPECT_EQ(replay["feet"], json({"FR_foot", "FL_foot", "RR_foot", "RL_foot"}));
  ASSERT_GT(replay["t"].size(), 40u);
  std::set<std::string> masks;
  double worst = 0;
  for (std::size_t i = 0; i < replay["t"].size(); ++i) {
    const std::string mask = replay["stance"][i];
    ASSERT_EQ(mask.size(), 4u) << i;
    masks.insert(mask);
    for (int f = 0; f < 4; ++f) {
      const double z = replay["plan"]["feet"][i][3 * f + 2], fz = replay["forces"][i][3 * f + 2];
      if (mask[f] == '1') worst = std::max(worst, std::fabs(z - 0.023));
      if (mask[f] == '0') EXPECT_EQ(fz, 0.0) << "a swing foot carries force at frame " << i;
    }
  }
  EXPECT_LT(worst, 2e-3) << "stance feet off the ground";
  EXPECT_TRUE(masks.count("1111") && masks.count("0110") && masks.count("1001"))
      << "the trot's stances: " << json(masks).dump();
  EXPECT_EQ(masks.size(), 3u) << json(masks).dump();
}

TEST_F(View, AnOfflineSolveWithoutARobotIsRefused) {
  CliRun r = run("view " + solve("bryson_denham.yaml"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "has no robot model (a dynamics with 'model')")) << r.output;
  write("old/trajectory_dense.csv", "phase,t\n0,0\n");
  write("old/summary.json", "{\"problem\": \"x\"}\n");
  r = run("view " + (dir_ / "old").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "names no problem file")) << r.output;
}

TEST_F(View, SummaryThatNamesNoModel) {
  write("old/log.csv", "t,base_x\n0.001,0\n");
  write("old/summary.json", "{\"scenario\": \"go1_stand\", \"fell\": false}\n");
  const CliRun r = run("view " + (dir_ / "old").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "names no robot model")) << r.output;
  EXPECT_TRUE(contains(r.output, "Rerun galileo mpc")) << r.output;
}

TEST_F(View, MalformedLogNamesItsLine) {
  const std::string out = mpc("go1_stand.yaml", 0.05);
  std::string log = read(fs::path(out) / "log.csv");
  log += "0.051,0.0\n";
  write("go1_stand/log.csv", log);
  const CliRun r = run("view " + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "log.csv:7: 2 fields, the header has")) << r.output;
}

TEST_F(View, MissingThreeJsSaysHowToGetIt) {
  // A copy of galileo whose share/galileo/viewer has the page but not three.js.
  const fs::path prefix = dir_ / "prefix";
  fs::create_directories(prefix / "bin");
  fs::copy_file(testing::GalileoExecutable(), prefix / "bin" / "galileo");
  write("prefix/share/galileo/viewer/viewer.html",
        read(fs::path(GALILEO_BINARY_DIR) / "share" / "galileo" / "viewer" / "viewer.html"));
  write("run/log.csv", "t\n0\n");
  const CliRun r = run("view " + (dir_ / "run").string(), (prefix / "bin" / "galileo").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(
      r.output, "three.js is missing: '" +
                    (prefix / "share/galileo/viewer/three.module.min.js").string() + "' not found"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "scripts/setup installs it")) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "run" / "replay.html"));
}

}  // namespace
}  // namespace galileo
