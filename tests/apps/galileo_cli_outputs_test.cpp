// The `galileo` command line's output folders end to end: a run's files are one run's,
// whatever stops it (a signal, a second run into the same folder, a bad --out).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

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

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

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

}  // namespace
}  // namespace galileo
