// `galileo plot` end to end: figures of a solve and of an mpc run, and a clear message with
// exit code 2 for each kind of bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;

using testing::CliRun;

// `env` goes before the command: VAR=value settings for this run only.
CliRun run(const std::string& args, const std::string& env = "") {
  return testing::RunGalileo(args, env);
}

std::string read(const fs::path& path) { return testing::ReadFile(path); }

using galileo::testing::contains;

class Plot : public testing::ScratchTest {
 protected:
  Plot() : ScratchTest("galileo_plot_") {}
  // Each figure as SVG and PNG, neither trivial; the SVG names its panels (matplotlib writes
  // each text as a comment beside its glyphs).
  void expect_figure(const fs::path& plots, const std::string& stem,
                     const std::vector<std::string>& panels, bool png = true) {
    const std::string svg = read(plots / (stem + ".svg"));
    EXPECT_GT(svg.size(), 10000u) << stem;
    EXPECT_TRUE(contains(svg, "<svg")) << stem;
    for (const std::string& title : panels)
      EXPECT_TRUE(contains(svg, "<!-- " + title + " -->")) << stem << ": " << title;
    if (!png) return;
    const std::string image = read(plots / (stem + ".png"));
    EXPECT_GT(image.size(), 10000u) << stem;
    EXPECT_EQ(image.substr(0, 4), "\x89PNG") << stem;
  }
  void expect_no_temporaries(const fs::path& plots) {
    for (const auto& e : fs::directory_iterator(plots))
      EXPECT_FALSE(contains(e.path().filename().string(), ".tmp.")) << e.path();
  }
};

TEST_F(Plot, SolveGivesStatesControlsAndConstraintsAgainstTheirBounds) {
  // Bryson-Denham with its state bound as a path constraint, and a control bound.
  std::string text = read(testing::SourcePath("examples/bryson_denham.yaml"));
  const std::string bound = "    state_bounds:\n      upper: [0.1111111111111111, null, null]\n";
  ASSERT_NE(text.find(bound), std::string::npos);
  text.replace(text.find(bound), bound.size(),
               "    control_bounds: {lower: [-10]}\n    path_constraints:\n"
               "      - {type: linear, state: [[1, 0, 0]], upper: [0.1111111111111111]}\n");
  const std::string out = (dir_ / "bd").string();
  CliRun r = run("solve " + write("path.yaml", text) + " --out " + out + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("plot " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path plots = fs::path(out) / "plots";
  EXPECT_TRUE(contains(r.output, "wrote " + (plots / "constraints.png").string())) << r.output;
  const auto term = text.find("      - {type: linear");
  const std::string line = std::to_string(1 + std::count(text.begin(), text.begin() + term, '\n'));
  expect_figure(plots, "states",
                {"x1", "x2", "cost", "bryson_denham: states", "collocation points"});
  expect_figure(plots, "controls", {"u", "bound"});
  expect_figure(plots, "constraints", {"linear (path.yaml:" + line + "): row 0", "value", "bound"});
  expect_figure(plots, "costates", {"lambda_x1", "lambda_x2", "lambda_cost", "H = L + lambda' f"});
  expect_no_temporaries(plots);
}

TEST_F(Plot, FormatAndOutputFolderCanBeChosen) {
  const std::string out = (dir_ / "brach").string(), figures = (dir_ / "figures").string();
  CliRun r = run("solve " + testing::SourcePath("examples/brachistochrone.yaml") + " --out " + out +
                 " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("plot " + out + " --out " + figures + " --format svg");
  ASSERT_EQ(r.code, 0) << r.output;
  expect_figure(figures, "states", {"x", "y", "v"}, false);
  expect_figure(figures, "controls", {"theta"}, false);
  EXPECT_FALSE(fs::exists(fs::path(figures) / "states.png"));
  EXPECT_FALSE(fs::exists(fs::path(figures) / "constraints.svg"))
      << "the brachistochrone has no path constraint";
  EXPECT_FALSE(fs::exists(fs::path(out) / "plots"));
}

#ifdef GALILEO_HAVE_MPC
TEST_F(Plot, MpcRunGivesBaseForcesFeetAndTimes) {
  const std::string out = (dir_ / "stand").string();
  const CliRun r = run("mpc " + testing::SourcePath("examples/scenarios/go1_stand.yaml") +
                       " --duration 0.3 -q --plot --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path plots = fs::path(out) / "plots";
  expect_figure(plots, "base",
                {"base height [m]", "forward velocity [m/s]", "yaw rate [rad/s]", "command"});
  expect_figure(plots, "forces", {"FR_foot [N]", "RL_foot [N]", "planned stance", "fz"});
  expect_figure(plots, "feet", {"FL_foot z [m]", "plan"});
  expect_figure(plots, "timing", {"MPC solve [ms] (the last one)", "WBC tick [ms]"});
  expect_no_temporaries(plots);
}

TEST_F(Plot, MalformedLogNamesItsLine) {
  const std::string out = (dir_ / "run").string();
  fs::create_directories(out);
  write("run/log.csv", "t,base_z\n0.0,0.3\n0.01\n");
  const CliRun r = run("plot " + out);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "log.csv:3: 1 fields, the header has 2")) << r.output;
}
#endif

TEST_F(Plot, ASummaryThatIsNotAnObjectIsAMessageNotATraceback) {
  write("run/trajectory.csv", "phase,t,x\n0,0,1\n0,1,2\n");
  for (const char* summary : {"[1, 2]\n", "\"text\"\n"}) {
    write("run/summary.json", summary);
    const CliRun r = run("plot " + (dir_ / "run").string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "summary.json: not a galileo summary")) << r.output;
    EXPECT_FALSE(contains(r.output, "most recent call last")) << r.output;
  }
}

TEST_F(Plot, MissingFolder) {
  const CliRun r = run("plot " + (dir_ / "nope").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "run folder '" + (dir_ / "nope").string() + "' does not exist"))
      << r.output;
}

TEST_F(Plot, FolderWithoutKnownOutputs) {
  write("notes.txt", "not a run");
  const CliRun r = run("plot " + dir_.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "holds no known outputs: expected trajectory.csv (galileo solve --out), "
                       "log.csv (galileo mpc --out) or results.json (galileo batch --out)"))
      << r.output;
}

TEST_F(Plot, MissingPythonOrMatplotlibIsAMessage) {
  const std::string out = (dir_ / "brach").string();
  CliRun r = run("solve " + testing::SourcePath("examples/brachistochrone.yaml") + " --out " + out +
                 " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("plot " + out, "GALILEO_PYTHON=" + (dir_ / "no_python").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "no python3 with matplotlib to plot with (tried " +
                                     (dir_ / "no_python").string() + " (not found))"))
      << r.output;
  // A matplotlib that does not import, ahead of the real one on every interpreter's path.
  fs::create_directories(dir_ / "shadow" / "matplotlib");
  write("shadow/matplotlib/__init__.py", "raise ImportError('hidden by the test')\n");
  r = run("plot " + out, "PYTHONPATH=" + (dir_ / "shadow").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "python3 (no matplotlib)")) << r.output;
  EXPECT_TRUE(contains(r.output, "install Debian's python3-matplotlib")) << r.output;
  EXPECT_FALSE(fs::exists(fs::path(out) / "plots" / "states.svg"));
}

TEST_F(Plot, UnknownFormat) {
  const std::string out = (dir_ / "brach").string();
  CliRun r = run("solve " + testing::SourcePath("examples/brachistochrone.yaml") + " --out " + out +
                 " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  r = run("plot " + out + " --format svg,gif");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--format: unknown format 'gif' (svg, png or pdf)")) << r.output;
}

}  // namespace
}  // namespace galileo
