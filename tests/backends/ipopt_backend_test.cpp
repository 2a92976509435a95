// The Ipopt backend: options checked against Ipopt's registry before a solve, limits and
// interrupts reported as statuses, time split between our evaluations and the solver, a
// warm start from a workspace's multipliers, and solves from several threads.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

using galileo::testing::contains;

class IpoptBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    backend_ = host_.make_backend("ipopt", Config::map());
    pf_ = load_problem_file(testing::SourcePath("examples/van_der_pol.yaml"), host_);
  }
  std::string validate(const std::string& yaml) {
    SolverOptions o;
    o.backend_options = Config::from_yaml_string(yaml, "opts.yaml");
    std::string why;
    return backend_->validate(o, &why) ? "" : why;
  }
  PluginHost host_;
  std::shared_ptr<NlpBackend> backend_;
  ProblemFile pf_;
};

// A workspace that keeps multipliers (an MPC's) starts the next solve of a problem of the same
// structure from the last one's, with Ipopt's warm_start_init_point: the same optimum as a
// cold start, in fewer iterations.
TEST_F(IpoptBackendTest, StartsFromTheLastSolvesMultipliersInAWorkspace) {
  const ProblemFile moved = testing::LoadProblem(
      testing::Replaced(testing::ReadFile(testing::SourcePath("examples/van_der_pol.yaml")),
                        "initial_state: [1.0, 0.0]", "initial_state: [0.95, 0.05]"),
      host_);
  SolveWorkspace ws;
  ws.warm_multipliers = true;
  const SolveResult first = solve_problem(pf_.problem, *backend_, pf_.solver, 10, &ws);
  ASSERT_TRUE(first.summary.converged()) << first.summary.message;
  ASSERT_EQ(ws.last.constraint_multipliers, first.solution.constraint_multipliers);
  const SolveResult warm = solve_problem(moved.problem, *backend_, moved.solver, 10, &ws);
  const SolveResult cold = solve_problem(moved.problem, *backend_, moved.solver);
  ASSERT_TRUE(warm.summary.converged()) << warm.summary.message;
  ASSERT_TRUE(cold.summary.converged()) << cold.summary.message;
  EXPECT_NEAR(warm.summary.objective, cold.summary.objective,
              1e-6 * std::max(1.0, std::fabs(cold.summary.objective)));
  EXPECT_LT(warm.summary.iterations, cold.summary.iterations);
  std::printf(
      "van der Pol from a nearby start: %d Ipopt iterations from the last multipliers, %d cold\n",
      warm.summary.iterations, cold.summary.iterations);
}

// Ipopt's MUMPS is not reentrant: four solves started at once from four threads crashed the
// process. The backend takes them one at a time; each gives what it gives alone.
TEST_F(IpoptBackendTest, SolvesFromSeveralThreadsGiveTheirSerialResults) {
  const SolveResult alone = solve_problem(pf_.problem, *backend_, pf_.solver);
  ASSERT_TRUE(alone.summary.converged()) << alone.summary.message;
  std::vector<SolveResult> results(4);
  std::vector<std::shared_ptr<NlpBackend>> backends;
  for (std::size_t i = 0; i < results.size(); ++i)
    backends.push_back(host_.make_backend("ipopt", Config::map()));
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < results.size(); ++i)
    threads.emplace_back(
        [&, i] { results[i] = solve_problem(pf_.problem, *backends[i], pf_.solver); });
  for (std::thread& t : threads) t.join();
  for (const SolveResult& r : results) {
    EXPECT_EQ(r.summary.status, alone.summary.status);
    EXPECT_EQ(r.summary.iterations, alone.summary.iterations);
    EXPECT_EQ(r.summary.objective, alone.summary.objective);
  }
}

TEST_F(IpoptBackendTest, AcceptsValidOptionsOfEachType) {
  EXPECT_EQ(validate("{tol: 1e-6, max_iter: 20, mu_strategy: adaptive, linear_solver: mumps}"), "");
}

TEST_F(IpoptBackendTest, RefusesUnknownOptionsWithASuggestion) {
  const std::string e = validate("{mu_stratgy: adaptive}");
  EXPECT_TRUE(contains(e, "unknown Ipopt option 'mu_stratgy'")) << e;
  EXPECT_TRUE(contains(e, "did you mean 'mu_strategy'")) << e;
  EXPECT_TRUE(contains(e, "opts.yaml:1:")) << e;
}

TEST_F(IpoptBackendTest, RefusesWrongTypesRangesAndValues) {
  EXPECT_TRUE(contains(validate("{max_iter: many}"), "expected an integer"))
      << validate("{max_iter: many}");
  EXPECT_TRUE(contains(validate("{tol: -1}"), "out of range"));
  const std::string e = validate("{mu_strategy: fastest}");
  EXPECT_TRUE(contains(e, "valid: monotone, adaptive")) << e;
}

TEST_F(IpoptBackendTest, RefusesLinearSolversThatWouldExitTheProcess) {
  const std::string e = validate("{linear_solver: ma97}");
  EXPECT_TRUE(contains(e, "HSL")) << e;
  EXPECT_TRUE(contains(validate("{linear_solver: wsmp}"), "not built into this Ipopt"));
}

TEST_F(IpoptBackendTest, IterationLimitIsAStatus) {
  SolverOptions o = pf_.solver;
  o.max_iterations = 2;
  const SolveResult r = solve_problem(pf_.problem, *backend_, o);
  EXPECT_EQ(r.summary.status, SolverStatus::kMaxIterations) << r.summary.message;
  EXPECT_EQ(r.summary.iterations, 2);
}

TEST_F(IpoptBackendTest, CallbackAndInterruptStopTheSolve) {
  SolverOptions o = pf_.solver;
  int calls = 0;
  o.on_iteration = [&](const IterationInfo& it) {
    ++calls;
    EXPECT_EQ(it.iteration, calls - 1);
    return it.iteration < 3;
  };
  const SolveResult r = solve_problem(pf_.problem, *backend_, o);
  EXPECT_EQ(r.summary.status, SolverStatus::kInterrupted);
  EXPECT_EQ(calls, 4);

  std::atomic<bool> stop{true};
  SolverOptions o2 = pf_.solver;
  o2.interrupt = &stop;
  EXPECT_EQ(solve_problem(pf_.problem, *backend_, o2).summary.status, SolverStatus::kInterrupted);
}

TEST_F(IpoptBackendTest, TimeLimitIsAStatus) {
  SolverOptions o = pf_.solver;
  o.time_limit_s = 1e-9;
  EXPECT_EQ(solve_problem(pf_.problem, *backend_, o).summary.status, SolverStatus::kTimeLimit);
}

TEST_F(IpoptBackendTest, SummaryAccountsForTime) {
  const SolveResult r = solve_problem(pf_.problem, *backend_, pf_.solver);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  EXPECT_GT(r.summary.evaluation_time_s, 0.0);
  EXPECT_GT(r.summary.solver_time_s, 0.0);
  EXPECT_NEAR(r.summary.evaluation_time_s + r.summary.solver_time_s, r.summary.wall_time_s, 1e-9);
  EXPECT_LT(r.summary.max_constraint_violation, 1e-8);
  EXPECT_EQ(r.summary.n_variables, static_cast<int>(r.solution.x.size()));
  EXPECT_EQ(r.summary.n_constraints, static_cast<int>(r.solution.constraint_multipliers.size()));
}

}  // namespace
}  // namespace galileo
