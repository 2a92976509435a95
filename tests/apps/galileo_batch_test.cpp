// galileo batch: every case solved once and as a single solve would, a failing case a row
// with its status, an interrupted batch resumed, the same under mpirun on three ranks, and
// the sweep file's bad inputs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>

#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/solve.hpp"
#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;

class Batch : public testing::ScratchTest {
 protected:
  Batch() : ScratchTest("galileo_batch_") {}
  // Waypoints from three guesses on two meshes, with two backends; then a stiffness fixed at
  // a value that cannot meet the end condition (infeasible) and a misspelt key (refused).
  std::string sweep() {
    return write("sweep.yaml",
                 "problems: [" +
                     testing::SourcePath("examples/expressions/waypoint_parameter.yaml") +
                     "]\n"
                     "set: {solver.tolerance: 1.0e-10}\n"
                     "grid:\n"
                     "  phases[0].segments: [1, 2]\n"
                     "  parameters.w.guess: [0.0, 2.0]\n"
                     "cases:\n"
                     "  - {backend: ipopt}\n"
                     "  - {backend: nlopt}\n");
  }
  std::string failing() {
    return write("failing.yaml",
                 "problem: " + testing::SourcePath("examples/expressions/spring_stiffness.yaml") +
                     "\ngrid:\n  parameters.k: [2.0, {lower: 1, upper: 9, guess: 4}, "
                     "{lower: 1, uppr: 9}]\n");
  }
  nlohmann::json results(const fs::path& out) {
    return nlohmann::json::parse(testing::ReadFile(out / "results.json"));
  }
};

// The objective of one `galileo solve` of the problem with these overrides, in process.
double single_solve(const std::string& problem, const std::vector<std::string>& overrides) {
  PluginHost host;
  const ProblemFile pf = load_problem_file(problem, host, overrides);
  auto backend = host.make_backend(pf.backend, pf.backend_params);
  const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
  EXPECT_TRUE(r.summary.converged()) << r.summary.message;
  return r.summary.objective;
}

TEST_F(Batch, EveryCaseSolvedOnceAsASingleSolveWould) {
  const fs::path out = dir_ / "out";
  const testing::CliRun run = testing::RunGalileo("batch " + sweep() + " --out " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(testing::contains(run.output, "8 cases, 8 to solve")) << run.output;
  const nlohmann::json r = results(out);
  ASSERT_EQ(r.size(), 8u);
  std::set<std::string> ids;
  for (const auto& c : r) {
    ids.insert(c["id"].get<std::string>());
    ASSERT_EQ(c["status"], "success") << c.dump();
    EXPECT_EQ(c["rank"], 0);
    const std::vector<std::string> overrides = c["overrides"];
    EXPECT_EQ(overrides.size(), 4u);
    // The case's own outputs, and the single solve's objective.
    const fs::path dir = out / "cases" / c["id"].get<std::string>();
    EXPECT_TRUE(fs::exists(dir / "summary.json"));
    EXPECT_TRUE(fs::exists(dir / "parameters.csv"));
    EXPECT_DOUBLE_EQ(c["objective"].get<double>(),
                     single_solve(c["problem"].get<std::string>(), overrides));
    EXPECT_NEAR(c["objective"].get<double>(), 1.0 / 3.0, 1e-9);
  }
  EXPECT_EQ(ids.size(), 8u);
  EXPECT_EQ(r[7]["overrides"][3], "backend=nlopt");  // the last key fastest
  EXPECT_EQ(r[7]["overrides"][2], "parameters.w.guess=2.0");
  const std::string csv = testing::ReadFile(out / "results.csv");
  EXPECT_EQ(csv.rfind("id,problem,overrides,status,objective,iterations,", 0), 0u) << csv;
  // The objective, iterations and time against the swept value.
  const testing::CliRun plot = testing::RunGalileo("plot " + out.string() + " --format svg");
  EXPECT_EQ(plot.code, 0) << plot.output;
  EXPECT_GT(fs::file_size(out / "plots" / "batch.svg"), 1000u);
}

TEST_F(Batch, NearestWarmStartStartsFromAFinishedNeighbour) {
  const fs::path out = dir_ / "out";
  const std::string file = write(
      "warm.yaml", "problem: " + testing::SourcePath("examples/expressions/spring_stiffness.yaml") +
                       "\nwarm_start: nearest\ngrid:\n  phases[0].segments: [2, 3, 4]\n"
                       "  parameters.k.guess: [4.0, 8.0]\n");
  const testing::CliRun run = testing::RunGalileo("batch " + file + " --out " + out.string());
  ASSERT_EQ(run.code, 0) << run.output;
  const nlohmann::json r = results(out);
  ASSERT_EQ(r.size(), 6u);
  EXPECT_TRUE(r[0]["warm_start_from"].is_null());  // the first has nothing to start from
  // Each later one from the finished case nearest on the grid (L1 in the axes' indices, the
  // first of equals); cases 0-5 are (segments, guess) = (0, 0), (0, 1), (1, 0), ... (2, 1).
  EXPECT_EQ(r[1]["warm_start_from"], "0000");
  EXPECT_EQ(r[2]["warm_start_from"], "0000");
  EXPECT_EQ(r[3]["warm_start_from"], "0001");
  EXPECT_EQ(r[5]["warm_start_from"], "0003");
  for (const auto& c : r) {
    EXPECT_EQ(c["status"], "success") << c.dump();
    EXPECT_NEAR(c["objective"].get<double>(), M_PI * M_PI / 4, 1e-9);
  }
  // The solve was told where it started from.
  const std::string log = testing::ReadFile(out / "cases" / "0003" / "summary.json");
  EXPECT_TRUE(testing::contains(log, "\"guess_from\": \"" + (out / "cases" / "0001").string()))
      << log;
}

TEST_F(Batch, AFailingCaseIsARowWithItsStatus) {
  const fs::path out = dir_ / "out";
  const testing::CliRun run = testing::RunGalileo("batch " + failing() + " --out " + out.string());
  EXPECT_EQ(run.code, 1) << run.output;  // not every case converged
  const nlohmann::json r = results(out);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0]["status"], "infeasible");
  EXPECT_EQ(r[1]["status"], "success");
  EXPECT_NEAR(r[1]["objective"].get<double>(), M_PI * M_PI / 4, 1e-9);
  EXPECT_EQ(r[2]["status"], "error");
  EXPECT_TRUE(testing::contains(r[2]["message"], "parameters.k: unknown key 'uppr'")) << r[2];
  const testing::CliRun status = testing::RunGalileo("batch --status --out " + out.string());
  EXPECT_EQ(status.code, 0) << status.output;
  EXPECT_TRUE(testing::contains(status.output, "3 of 3 cases done, 2 not converged"))
      << status.output;
}

TEST_F(Batch, AnInterruptedBatchResumesWithWhatIsLeft) {
  const fs::path out = dir_ / "out";
  const std::string file = sweep();
  // Stopped after its first case: the case running then ends interrupted, none starts.
  const int code = testing::StoppedExitCode({"batch", file, "--out", out.string()}, "[1/8]", 1);
  EXPECT_EQ(code, 130);
  nlohmann::json r = results(out);
  int done = 0;
  for (const auto& c : r) done += c["status"] == "success";
  EXPECT_GE(done, 1);
  EXPECT_LT(done, 8);
  const std::string first = testing::ReadFile(out / "records" / "0000.json");
  const testing::CliRun rerun = testing::RunGalileo("batch " + file + " --out " + out.string());
  ASSERT_EQ(rerun.code, 0) << rerun.output;
  EXPECT_TRUE(testing::contains(rerun.output, std::to_string(8 - done) + " to solve (" +
                                                  std::to_string(done) + " done before)"))
      << rerun.output;
  EXPECT_EQ(testing::ReadFile(out / "records" / "0000.json"), first);  // not solved again
  for (const auto& c : results(out)) EXPECT_EQ(c["status"], "success") << c.dump();
  // Another sweep into the same folder is refused.
  const testing::CliRun other =
      testing::RunGalileo("batch " + failing() + " --out " + out.string());
  EXPECT_EQ(other.code, 2);
  EXPECT_TRUE(testing::contains(other.output, "holds another sweep's cases")) << other.output;
}

// The pid of the running `galileo solve` of case `id` in `out`, waited for up to 20 s; 0 if
// none appeared. The pattern's [c] keeps pgrep's own shell, whose command line holds the
// pattern's text, from matching it.
pid_t solve_of(const fs::path& out, const std::string& id) {
  const std::string cmd = "pgrep -f -- '" + out.string() + "/[c]ases/" + id + " --quiet'";
  for (int i = 0; i < 2000; ++i) {
    if (FILE* p = popen(cmd.c_str(), "r")) {
      long pid = 0;
      const int read = std::fscanf(p, "%ld", &pid);
      pclose(p);
      const std::string argv = testing::ReadFile("/proc/" + std::to_string(pid) + "/cmdline");
      if (read == 1 && pid > 0 && testing::contains(argv, std::string("solve\0", 6)))
        return static_cast<pid_t>(pid);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return 0;
}

pid_t parent_of(pid_t pid) {
  const std::string stat = testing::ReadFile("/proc/" + std::to_string(pid) + "/stat");
  long ppid = 0;
  std::sscanf(stat.c_str() + stat.rfind(')') + 2, "%*c %ld", &ppid);
  return static_cast<pid_t>(ppid);
}

// Three Goddard rockets, the middle one on a mesh that takes a second or two to solve.
std::string slow_middle(const fs::path& dir) {
  const std::string text =
      "problem: " + testing::SourcePath("examples/expressions/goddard_rocket.yaml") +
      "\ngrid:\n  phases[0].segments: [10, 1500, 12]\n";
  const fs::path p = dir / "slow.yaml";
  std::ofstream(p) << text;
  return p.string();
}

TEST_F(Batch, ACrashedCaseIsARowAndTheBatchGoesOn) {
  const fs::path out = dir_ / "out";
  const std::string file = slow_middle(dir_);
  testing::CliRun run{};
  std::thread batch([&] { run = testing::RunGalileo("batch " + file + " --out " + out.string()); });
  const pid_t solve = solve_of(out, "0001");
  ASSERT_GT(solve, 0) << "case 0001 never ran";
  kill(solve, SIGSEGV);
  batch.join();
  EXPECT_EQ(run.code, 1) << run.output;
  const nlohmann::json r = results(out);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0]["status"], "success");
  EXPECT_EQ(r[1]["status"], "crashed");
  EXPECT_TRUE(testing::contains(r[1]["message"], "signal 11")) << r[1];
  EXPECT_EQ(r[2]["status"], "success");
}

#ifdef GALILEO_HAVE_MPI
// What mpirun gets from root in CI's containers, and only loopback and shared memory.
const char* const kMpiEnv =
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader";

TEST_F(Batch, AKilledRankLosesItsCaseAndTheBatchResumes) {
  const fs::path out = dir_ / "out";
  const std::string file = slow_middle(dir_);
  testing::CliRun run{};
  std::thread batch([&] {
    run = testing::RunGalileo("--oversubscribe -n 3 " + testing::GalileoExecutable() + " batch " +
                                  file + " --out " + out.string(),
                              kMpiEnv, GALILEO_MPIEXEC);
  });
  const pid_t solve = solve_of(out, "0001");
  ASSERT_GT(solve, 0) << "case 0001 never ran";
  const pid_t rank = parent_of(solve);
  ASSERT_TRUE(testing::contains(testing::ReadFile("/proc/" + std::to_string(rank) + "/cmdline"),
                                std::string("batch\0", 6)));
  kill(rank, SIGKILL);  // the rank solving it
  batch.join();
  EXPECT_NE(run.code, 0) << run.output;  // mpirun ends the job
  // The killed rank's solve died with it (gone, or a zombie left to whoever adopted it):
  // nothing writes into the batch any more.
  auto alive = [&] {
    const std::string stat = testing::ReadFile("/proc/" + std::to_string(solve) + "/stat");
    return !stat.empty() && stat[stat.rfind(')') + 2] != 'Z';
  };
  for (int i = 0; i < 200 && alive(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_FALSE(alive());
  EXPECT_FALSE(fs::exists(out / "records" / "0001.json"));
  const testing::CliRun rerun = testing::RunGalileo("batch " + file + " --out " + out.string());
  ASSERT_EQ(rerun.code, 0) << rerun.output;
  EXPECT_TRUE(testing::contains(rerun.output, "3 cases, ")) << rerun.output;
  for (const auto& c : results(out)) EXPECT_EQ(c["status"], "success") << c.dump();
}

TEST_F(Batch, UnderMpirunTheRanksShareTheCases) {
  const fs::path out = dir_ / "out";
  const testing::CliRun run =
      testing::RunGalileo("--oversubscribe -n 3 " + testing::GalileoExecutable() + " batch " +
                              sweep() + " --out " + out.string(),
                          kMpiEnv, GALILEO_MPIEXEC);
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(testing::contains(run.output, "3 rank(s)")) << run.output;
  const nlohmann::json r = results(out);
  ASSERT_EQ(r.size(), 8u);
  for (const auto& c : r) {
    EXPECT_EQ(c["status"], "success") << c.dump();
    EXPECT_NE(c["rank"], 0) << "rank 0 hands out the cases";
    EXPECT_DOUBLE_EQ(c["objective"].get<double>(),
                     single_solve(c["problem"].get<std::string>(), c["overrides"]));
  }
  // Each case was solved once: one progress line per case.
  std::size_t lines = 0;
  for (std::size_t at = 0; (at = run.output.find("] case ", at)) != std::string::npos; ++at)
    ++lines;
  EXPECT_EQ(lines, 8u) << run.output;
}
#endif

TEST_F(Batch, BadSweepFilesAreFileErrors) {
  const std::string problem = testing::SourcePath("examples/expressions/waypoint_parameter.yaml");
  const struct {
    const char* text;
    const char* message;
  } cases[] = {
      {"grid:\n  phases[0].segments: [1]\n",
       "give either 'problem' (a problem file) or 'problems' (a list of them)"},
      {"problem: nowhere.yaml\n", "no problem file '"},
      {"problem: P\ngrid:\n  phases[0].segments: 4\n",
       "grid.phases[0].segments: a grid key takes a non-empty list of values"},
      {"problem: P\ncases: []\n", "'cases' is a non-empty list of maps"},
      {"problem: P\ngird: {}\n", "unknown key 'gird'"},
      {"problem: P\nwarm_start: always\n", "warm_start is none or nearest, got 'always'"},
      // 1001^3 points: refused before the product is made.
      {"problem: P\ngrid:\n  a: [V]\n  b: [V]\n  c: [V]\n",
       "grid.b: the grid has more than 1000000 points"},
  };
  for (const auto& c : cases) {
    std::string text = c.text;
    if (const std::size_t at = text.find("problem: P"); at != std::string::npos)
      text.replace(at + 9, 1, problem);
    std::string values = "[0";
    for (int i = 1; i <= 1000; ++i) values += ", " + std::to_string(i);
    for (std::size_t at; (at = text.find("[V]")) != std::string::npos;)
      text.replace(at, 3, values + "]");
    const testing::CliRun run =
        testing::RunGalileo("batch " + write("bad.yaml", text) + " --out " + (dir_ / "o").string());
    EXPECT_EQ(run.code, 2) << c.text;
    EXPECT_TRUE(testing::contains(run.output, c.message)) << c.text << ": " << run.output;
    EXPECT_TRUE(testing::contains(run.output, "bad.yaml:")) << run.output;
  }
  // A folder that holds something else is not written into.
  write("busy/notes.txt", "mine");
  const testing::CliRun busy =
      testing::RunGalileo("batch " + sweep() + " --out " + (dir_ / "busy").string());
  EXPECT_EQ(busy.code, 2);
  EXPECT_TRUE(testing::contains(busy.output, "is neither empty nor a galileo batch folder"))
      << busy.output;
  EXPECT_FALSE(fs::exists(dir_ / "busy" / "cases"));
}

}  // namespace
}  // namespace galileo
