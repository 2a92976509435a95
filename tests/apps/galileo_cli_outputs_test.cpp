// The `galileo` command line's output folders end to end: a run's files are one run's,
// whatever stops it (a signal, a second run into the same folder, a bad --out).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;

using galileo::testing::contains;

class CliOutputs : public testing::ScratchTest {
 protected:
  CliOutputs() : ScratchTest("galileo_cli_outputs_") {}

  // A solve that runs a few seconds (van der Pol on 1500 segments).
  std::string long_problem() {
    std::string text = testing::ReadFile(testing::SourcePath("examples/van_der_pol.yaml"));
    text.replace(text.find("segments: 10"), 12, "segments: 1500");
    return write("long.yaml", text);
  }

  // Names in `parent` other than `keep`: staging folders or temporary files left behind.
  static std::vector<std::string> leftovers(const fs::path& parent, const std::string& keep) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(parent))
      if (e.path().filename() != keep && e.path().extension() != ".yaml")
        out.push_back(e.path().filename().string());
    return out;
  }

  static nlohmann::json summary(const fs::path& dir) {
    return nlohmann::json::parse(testing::ReadFile(dir / "summary.json"));
  }
};

TEST_F(CliOutputs, TermHupAndPipeEndWithAnInterruptedSummaryInPlaceOfTheEarlierRun) {
  const std::string file = long_problem(), out = (dir_ / "out").string();
  // An earlier complete run in the folder: its success must not survive beside a new run.
  ASSERT_EQ(testing::RunGalileo("solve " + testing::SourcePath("examples/van_der_pol.yaml") +
                                " -q --out " + out)
                .code,
            0);
  ASSERT_EQ(summary(out)["status"], "success");
  for (const int sig : {SIGTERM, SIGHUP, SIGPIPE}) {
    SCOPED_TRACE(strsignal(sig));
    EXPECT_EQ(testing::StoppedExitCode({"solve", file, "--out", out}, "e+", 3, sig), 128 + sig);
    const nlohmann::json j = summary(out);
    EXPECT_EQ(j["status"], "interrupted");
    EXPECT_EQ(j["phases"][0]["segments"], 1500);
    EXPECT_TRUE(fs::exists(fs::path(out) / "trajectory.csv"));
    EXPECT_EQ(leftovers(dir_, "out"), std::vector<std::string>{});
  }
}

TEST_F(CliOutputs, CtrlCWhileALargeProblemIsTranscribedStopsTheTranscription) {
  // 160,000 collocation points take seconds to lay out; SIGINT once the header is out.
  std::string text = testing::ReadFile(testing::SourcePath("examples/brachistochrone.yaml"));
  text.replace(text.find("segments: 4"), 11, "segments: 20000");
  const std::string out = (dir_ / "out").string();
  EXPECT_EQ(testing::StoppedExitCode({"solve", write("big.yaml", text), "--out", out},
                                     "backend ipopt", 1),
            130);
  const nlohmann::json j = summary(out);
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["message"], "interrupted while the problem was transcribed");
  EXPECT_EQ(j["iterations"], 0);
}

TEST_F(CliOutputs, TwoRunsIntoOneFolderLeaveOneRunsFilesNeverAMix) {
  // Two problems whose files tell them apart: a summary's problem name and the trajectory's
  // columns must come from the same run.
  const std::string a = testing::SourcePath("examples/van_der_pol.yaml");
  const std::string b = testing::SourcePath("examples/brachistochrone.yaml");
  const std::string out = (dir_ / "out").string();
  const std::string exe = testing::GalileoExecutable();
  for (int round = 0; round < 6; ++round) {
    std::vector<pid_t> pids;
    for (const std::string& file : {a, b}) {
      const pid_t pid = fork();
      if (pid == 0) {
        execl(exe.c_str(), "galileo", "solve", file.c_str(), "-q", "--out", out.c_str(),
              static_cast<char*>(nullptr));
        _exit(127);
      }
      pids.push_back(pid);
    }
    for (const pid_t pid : pids) {
      int status = 0;
      waitpid(pid, &status, 0);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    }
    const std::string problem = summary(out)["problem"];
    const std::string header = testing::ReadFile(fs::path(out) / "trajectory.csv").substr(0, 200);
    const std::string constraints = testing::ReadFile(fs::path(out) / "constraints.csv");
    if (problem == "brachistochrone") {
      EXPECT_TRUE(contains(header, "theta")) << header;
    } else {
      EXPECT_EQ(problem, "van_der_pol");
      EXPECT_FALSE(contains(header, "theta")) << header;
    }
    EXPECT_FALSE(constraints.empty());
    EXPECT_EQ(leftovers(dir_, "out"), std::vector<std::string>{});
  }
}

// Dido's length constraint: integrals.csv holds its quadrature at the solution, which meets
// its bounds (the length pi / (2 sqrt 2)); a problem without one writes no such file.
TEST_F(CliOutputs, IntegralConstraintsAreWrittenWithTheirValues) {
  const std::string out = (dir_ / "out").string();
  const testing::CliRun r = testing::RunGalileo(
      "solve " + testing::SourcePath("examples/expressions/dido.yaml") + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, ",integrals.csv}")) << r.output;
  const std::string text = testing::ReadFile(fs::path(out) / "integrals.csv");
  const std::string header = "phase,constraint,row,name,value,lower,upper\n";
  ASSERT_EQ(text.substr(0, header.size()), header) << text;
  std::vector<std::string> fields;
  std::string line = text.substr(header.size());
  ASSERT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << text;
  line.pop_back();
  for (std::size_t at = 0, comma; at <= line.size(); at = comma + 1) {
    comma = line.find(',', at);
    if (comma == std::string::npos) comma = line.size();
    fields.push_back(line.substr(at, comma - at));
  }
  ASSERT_GE(fields.size(), 7u) << line;
  const double length = M_PI / (2 * std::sqrt(2.0));
  const std::size_t v = fields.size() - 3;
  EXPECT_EQ(fields[0], "0");
  EXPECT_TRUE(contains(fields[1], "integral_constraints[0]")) << fields[1];
  EXPECT_NEAR(std::stod(fields[v]), length, 1e-10);
  EXPECT_NEAR(std::stod(fields[v + 1]), length, 1e-11);
  EXPECT_NEAR(std::stod(fields[v + 2]), length, 1e-11);

  const std::string other = (dir_ / "other").string();
  ASSERT_EQ(testing::RunGalileo("solve -q " +
                                testing::SourcePath("examples/expressions/brachistochrone.yaml") +
                                " --out " + other)
                .code,
            0);
  EXPECT_FALSE(fs::exists(fs::path(other) / "integrals.csv"));
}

TEST_F(CliOutputs, StaticParametersArePrintedAndWritten) {
  const std::string out = (dir_ / "out").string();
  const testing::CliRun r = testing::RunGalileo(
      "solve " + testing::SourcePath("examples/expressions/spring_stiffness.yaml") + " --out " +
      out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "Parameter k                2.46740110027")) << r.output;
  EXPECT_TRUE(contains(r.output, ",parameters.csv}")) << r.output;
  const std::string text = testing::ReadFile(fs::path(out) / "parameters.csv");
  ASSERT_EQ(text.rfind("name,value\nk,2.46740110027", 0), 0u) << text;
  // --guess starts from it (the parameter's guess: its value there).
  const testing::CliRun again = testing::RunGalileo(
      "solve -q " + testing::SourcePath("examples/expressions/spring_stiffness.yaml") +
      " --guess " + out);
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_TRUE(contains(again.output, "objective 2.46740110027")) << again.output;
}

TEST_F(CliOutputs, AnEmptyOutNameIsRefused) {
  const std::string file = testing::SourcePath("examples/brachistochrone.yaml");
  const testing::CliRun r = testing::RunGalileo("solve " + file + " -q --out ''");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--out needs a folder name")) << r.output;
}

TEST_F(CliOutputs, AFolderThatIsNotAnEarlierRunIsRefusedBeforeSolvingAndKept) {
  const std::string mine = write("mine/notes.txt", "my notes\n");
  const testing::CliRun r =
      testing::RunGalileo("solve " + testing::SourcePath("examples/brachistochrone.yaml") +
                          " --out " + (dir_ / "mine").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "is not a Galileo output folder")) << r.output;
  EXPECT_FALSE(contains(r.output, "iter")) << r.output;  // nothing was solved
  EXPECT_EQ(testing::ReadFile(mine), "my notes\n");
}

TEST_F(CliOutputs, AJsonTableNamingAFolderIsRefusedWithThatReason) {
  const testing::CliRun r =
      testing::RunGalileo("bench --suite formulations --repeat 1 --json " + dir_.string() +
                          " --examples " + testing::SourcePath("examples"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "it is a folder")) << r.output;
  EXPECT_FALSE(contains(r.output, "torque_free_top")) << r.output;  // refused before it ran
  const testing::CliRun zero = testing::RunGalileo("bench --suite formulations --repeat 0");
  EXPECT_EQ(zero.code, 2) << zero.output;
  EXPECT_TRUE(contains(zero.output, "--repeat must be at least 1")) << zero.output;
}

#ifdef GALILEO_HAVE_MPC
// A Go1 standing scenario, written with `extra` appended and `duration` replaced, its model
// (optionally a copy with another timestep) by absolute path.
class CliMpcRuns : public CliOutputs {
 protected:
  std::string scenario(const std::string& extra, const std::string& duration = "duration: 0.2",
                       const std::string& timestep = "") {
    std::string model = testing::SourcePath("models/go1/go1.xml");
    if (!timestep.empty()) {
      std::string xml = testing::ReadFile(model);
      xml.replace(xml.find("timestep=\"0.001\""), 17, "timestep=\"" + timestep + "\"");
      model = write("go1_" + timestep + ".xml", xml);
    }
    std::string text = testing::ReadFile(testing::SourcePath("examples/scenarios/go1_stand.yaml"));
    text.replace(text.find("../../models/go1/go1.xml"), 24, model);
    text.replace(text.find("duration: 10.0"), 14, duration);
    return write("scenario.yaml", text + extra);
  }
  testing::CliRun mpc(const std::string& file, const std::string& args = "") {
    return testing::RunGalileo("mpc " + file + " -q --out " + (dir_ / "run").string() + " " + args);
  }
};

TEST_F(CliMpcRuns, ACompletedRunSaysWhatItWasAskedAndWhatItSimulated) {
  const testing::CliRun r = mpc(scenario(""), "--duration 0.1");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = summary(dir_ / "run");
  EXPECT_EQ(j["status"], "completed");
  EXPECT_DOUBLE_EQ(j["requested_duration_s"].get<double>(), 0.1);
  EXPECT_NEAR(j["simulated_s"].get<double>(), 0.1, 1e-9);
  EXPECT_TRUE(j["unstable"].is_null());
}

TEST_F(CliMpcRuns, DurationsOutOfRangeAreRefusedNotReplaced) {
  const std::string file = scenario("");
  for (const char* d : {"4294967.996", "inf", "-5", "0", "nan", "1e308"}) {
    const testing::CliRun r = mpc(file, std::string("--duration ") + d);
    EXPECT_EQ(r.code, 2) << d << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "--duration must be a positive number of seconds")) << r.output;
  }
  const testing::CliRun r = mpc(scenario("", "duration: 1e308"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "scenario.yaml:17:11: duration: duration must be positive and "
                       "at most 3600 s"))
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

TEST_F(CliMpcRuns, AModelTimestepOfZeroOrLongerThanTheMpcPeriodIsRefused) {
  for (const char* dt : {"0", "10"}) {
    const testing::CliRun r = mpc(scenario("", "duration: 0.2", dt));
    EXPECT_EQ(r.code, 2) << dt << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "its timestep (<option timestep>) is")) << r.output;
  }
}

TEST_F(CliMpcRuns, AnUnstableSimulationEndsTheRunWithThatStatus) {
  // MuJoCo resets its state on a non-finite acceleration and goes on: the run must stop there
  // and say so, not report a completed stand.
  const testing::CliRun r = mpc(scenario(
      "pushes:\n  - {time: 0.05, duration: 0.1, force: [0, 1e308, 0]}\n", "duration: 0.3"));
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "the run stopped: MuJoCo:")) << r.output;
  const nlohmann::json j = summary(dir_ / "run");
  EXPECT_EQ(j["status"], "simulation_unstable");
  EXPECT_TRUE(contains(j["unstable"].get<std::string>(), "simulation unstable")) << j["unstable"];
  EXPECT_DOUBLE_EQ(j["requested_duration_s"].get<double>(), 0.3);
  EXPECT_GE(j["simulated_s"].get<double>(), 0.05);
  EXPECT_LT(j["simulated_s"].get<double>(), 0.1);
}

TEST_F(CliMpcRuns, CommandsOutOfTimeOrderOrNotAListAreRefusedAtTheirPlace) {
  testing::CliRun r =
      mpc(scenario("commands:\n  - {time: 0.6, forward: 0.3}\n  - {time: 0.0, forward: 0.0}\n"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "scenario.yaml:20:")) << r.output;
  EXPECT_TRUE(contains(r.output, "commands go by increasing time: 0 after 0.6")) << r.output;
  r = mpc(scenario("commands: hello\n"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "commands: a list of")) << r.output;
  r = mpc(scenario("pushes: 3\n"));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "pushes: a list of")) << r.output;
}

TEST_F(CliMpcRuns, AFirstUpdateThatFailsSaysWhyAndInWhichScenario) {
  std::string text = testing::ReadFile(scenario(""));
  const std::string rti = "  real_time_iteration: true  # one full-step QP per cycle (docs/mpc.md)";
  text.replace(text.find(rti), rti.size(), "  backend: ipopt\n  time_limit: 0.000001");
  const testing::CliRun r = mpc(write("scenario.yaml", text));
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "scenario.yaml: the MPC's first update failed, so the "
                       "whole-body controller has no plan to track: time_limit"))
      << r.output;
}

TEST_F(CliMpcRuns, APhaseShorterThanTheMpcPeriodIsRefused) {
  std::string file = scenario("");
  std::string text = testing::ReadFile(file);
  text.replace(text.find("phase_duration: 0.3"), 19, "phase_duration: 1e-6");
  file = write("scenario.yaml", text);
  const testing::CliRun r = mpc(file);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "scenario.yaml:9:19: gait.phase_duration: phase_duration 1e-06 "
                       "s is shorter than the MPC's period (1 / rate = 0.02 s)"))
      << r.output;
}
#endif

}  // namespace
}  // namespace galileo
