// The ocp_sqp backend: options checked before a solve, transcribed problems solved to
// Ipopt's optima (exact and Gauss-Newton Hessians), limits, interrupts and failed
// evaluations reported as statuses, multipliers that satisfy the NLP's KKT conditions, QPs
// warm-started from the last one, and the real-time iteration's preparation/feedback split.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>

#include <filesystem>
#include <unistd.h>

#include "galileo/core/gauss_newton.hpp"
#include "galileo/core/transcription.hpp"
#include "galileo/qp/ocp_qp_file.hpp"
#include "testing/cli.hpp"
#include "testing/testing.hpp"
#include "galileo/core/constants.hpp"

namespace galileo {
namespace {

using galileo::testing::contains;

class OcpSqpBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    backend_ = host_.make_backend("ocp_sqp", Config::map());
    ipopt_ = host_.make_backend("ipopt", Config::map());
  }
  std::string validate(const std::string& yaml, HessianStrategy h = HessianStrategy::kExact) {
    SolverOptions o;
    o.hessian = h;
    o.backend_options = Config::from_yaml_string(yaml, "opts.yaml");
    std::string why;
    return backend_->validate(o, &why) ? "" : why;
  }
  ProblemFile example(const std::string& name) {
    return load_problem_file(testing::SourcePath("examples/" + name + ".yaml"), host_);
  }
  // Solved on its stages, not as one dense stage, to Ipopt's optimum.
  void expect_ipopts_optimum_on_stages(const ProblemFile& pf) {
    const SolveResult ours = solve_problem(pf.problem, *backend_, pf.solver);
    ASSERT_EQ(ours.summary.status, SolverStatus::kSuccess) << ours.summary.message;
    EXPECT_TRUE(contains(ours.summary.message, "stages")) << ours.summary.message;
    EXPECT_FALSE(contains(ours.summary.message, "one dense stage")) << ours.summary.message;
    const SolveResult theirs = solve_problem(pf.problem, *ipopt_, pf.solver);
    ASSERT_TRUE(theirs.summary.converged()) << theirs.summary.message;
    // Bryson-Denham's state bound: Ipopt relaxes bounds by 1e-8 of their size.
    EXPECT_NEAR(ours.summary.objective, theirs.summary.objective,
                1e-7 * std::max(1.0, std::fabs(theirs.summary.objective)));
    EXPECT_LT(ours.summary.max_constraint_violation, 1e-8);
  }
  void expect_feedback_solves_from_a_new_start(ProblemFile pf);
  PluginHost host_;
  std::shared_ptr<NlpBackend> backend_, ipopt_;
};

TEST_F(OcpSqpBackendTest, ADenseStageLargerThanTheMemoryBudgetIsRefusedNotAllocated) {
  // The brachistochrone's free duration leaves it one dense stage: at 1000 segments 32,004
  // variables, 24 GB before the process was killed; refused under a 1 GB budget at 200.
  ::setenv("GALILEO_MEMORY_LIMIT_GB", "1", 1);
  ProblemFile pf = example("brachistochrone");
  pf.problem.phases[0].segments = 200;
  const SolveResult r = solve_problem(pf.problem, *backend_, pf.solver);
  ::unsetenv("GALILEO_MEMORY_LIMIT_GB");
  EXPECT_EQ(r.summary.status, SolverStatus::kInvalidProblem) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "one dense stage")) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "more than the 1 GB this process may use"))
      << r.summary.message;
}

TEST_F(OcpSqpBackendTest, ChecksItsOptions) {
  EXPECT_EQ(validate("{qp_max_iterations: 20, qp_tolerance: 1e-9, armijo: 1e-3, min_step: 0.01}"),
            "");
  std::string e = validate("{qp_max_iteratons: 20}");
  EXPECT_TRUE(contains(e, "unknown ocp_sqp option 'qp_max_iteratons'")) << e;
  EXPECT_TRUE(contains(e, "did you mean 'qp_max_iterations'")) << e;
  e = validate("{armijo: 0.7}");
  EXPECT_TRUE(contains(e, "armijo must be in (0, 0.5)")) << e;
  e = validate("{qp_max_iterations: 0}");
  EXPECT_TRUE(contains(e, "at least 1")) << e;
  e = validate("{}", HessianStrategy::kLimitedMemory);
  EXPECT_TRUE(contains(e, "limited-memory")) << e;
  EXPECT_EQ(validate("{}", HessianStrategy::kGaussNewton), "");
  EXPECT_EQ(validate("{line_search: false, qp_warm_start: none}"), "");
  EXPECT_EQ(validate("{qp_warm_start: across}"), "");
  e = validate("{qp_warm_start: true}");
  EXPECT_TRUE(contains(e, "qp_warm_start is within, across or none, got 'true'")) << e;
  e = validate("{line_search: maybe}");
  EXPECT_TRUE(contains(e, "line_search")) << e;
  EXPECT_TRUE(contains(e, "expected true or false")) << e;
  EXPECT_EQ(validate("{qp_eliminate_fixed: false}"), "");
  e = validate("{qp_eliminate_fixed: 2}");
  EXPECT_TRUE(contains(e, "qp_eliminate_fixed")) << e;
}

// The real-time iteration's step: one full step on a linear-quadratic problem is the QP's
// solution, which is the problem's (the optimum Ipopt converges to); on a nonlinear one,
// full steps still converge.
TEST_F(OcpSqpBackendTest, FullStepsWithoutALineSearch) {
  ProblemFile pf = example("lqr_fixed_end");
  SolverOptions o = pf.solver;
  o.max_iterations = 1;
  o.backend_options = Config::from_yaml_string("{line_search: false}");
  const SolveResult one = solve_problem(pf.problem, *backend_, o);
  // Converged after the one step it was allowed, so a success.
  EXPECT_EQ(one.summary.status, SolverStatus::kSuccess) << one.summary.message;
  EXPECT_EQ(one.summary.iterations, 1);
  const SolveResult theirs = solve_problem(pf.problem, *ipopt_, pf.solver);
  ASSERT_TRUE(theirs.summary.converged()) << theirs.summary.message;
  EXPECT_NEAR(one.summary.objective, theirs.summary.objective,
              1e-8 * std::max(1.0, theirs.summary.objective));
  EXPECT_LT(one.summary.max_constraint_violation, 1e-9);

  ProblemFile vdp = example("van_der_pol");
  SolverOptions full = vdp.solver;
  full.backend_options = Config::from_yaml_string("{line_search: false}");
  const SolveResult ours = solve_problem(vdp.problem, *backend_, full);
  ASSERT_EQ(ours.summary.status, SolverStatus::kSuccess) << ours.summary.message;
  const SolveResult ref = solve_problem(vdp.problem, *ipopt_, vdp.solver);
  EXPECT_NEAR(ours.summary.objective, ref.summary.objective,
              1e-7 * std::max(1.0, ref.summary.objective));
}

TEST_F(OcpSqpBackendTest, ReachesIpoptsOptimaOnTranscribedProblems) {
  for (const char* name : {"van_der_pol", "hypersensitive", "bryson_denham", "lqr_fixed_end"}) {
    SCOPED_TRACE(name);
    expect_ipopts_optimum_on_stages(example(name));
  }
}

// Controls of a lower degree than the states: a control node two segments share rides in
// the second one's state (StageStructure), so the NLP keeps its stages.
TEST_F(OcpSqpBackendTest, ReachesIpoptsOptimaWithControlsBelowTheStateDegree) {
  for (const auto& [name, degree] : {std::pair<const char*, int>{"van_der_pol", 5},
                                     {"bryson_denham", 4},
                                     {"hypersensitive", 6}}) {
    SCOPED_TRACE(name);
    const std::string d = "    degree: " + std::to_string(degree) + "\n";
    ProblemFile pf = testing::LoadProblem(
        testing::Replaced(
            testing::ReadFile(testing::SourcePath(std::string("examples/") + name + ".yaml")), d,
            d + "    control_degree: " + std::to_string(degree - 2) + "\n"),
        host_);
    ASSERT_EQ(pf.problem.phases.front().effective_control_degree(), degree - 2);
    expect_ipopts_optimum_on_stages(pf);
  }
}

TEST_F(OcpSqpBackendTest, SolvesWithTheGaussNewtonMatrixAsItsHessian) {
  ProblemFile pf = example("hypersensitive");
  SolverOptions o = pf.solver;
  o.hessian = HessianStrategy::kGaussNewton;
  const SolveResult gn = solve_problem(pf.problem, *backend_, o);
  ASSERT_EQ(gn.summary.status, SolverStatus::kSuccess) << gn.summary.message;
  const SolveResult exact = solve_problem(pf.problem, *backend_, pf.solver);
  EXPECT_NEAR(gn.summary.objective, exact.summary.objective, 1e-8 * exact.summary.objective);
}

// van_der_pol with another start and control bounds: an NLP of the same structure.
ProblemFile moved_van_der_pol(PluginHost& host) {
  return testing::LoadProblem(
      testing::Replaced(
          testing::ReadFile(testing::SourcePath("examples/van_der_pol.yaml")),
          "initial_state: [1.0, 0.0]\n    control_bounds: {lower: [-1], upper: [1]}",
          "initial_state: [0.8, 0.3]\n    control_bounds: {lower: [-0.4], upper: [0.4]}"),
      host);
}

// An MPC's cycles: the backend keeps the last NLP's condenser and reuses it for the next of
// the same structure (here another start and control bounds), which must solve exactly as a
// fresh backend does; a problem of another structure between them is analysed anew.
TEST_F(OcpSqpBackendTest, ReusesItsAnalysisForAnNlpOfTheSameStructure) {
  const std::string text = testing::ReadFile(testing::SourcePath("examples/van_der_pol.yaml"));
  const ProblemFile first = example("van_der_pol");
  const ProblemFile moved = moved_van_der_pol(host_);
  const ProblemFile finer =
      testing::LoadProblem(testing::Replaced(text, "segments: 10", "segments: 12"), host_);
  const SolveResult a = solve_problem(first.problem, *backend_, first.solver);
  ASSERT_EQ(a.summary.status, SolverStatus::kSuccess) << a.summary.message;
  const SolveResult b = solve_problem(moved.problem, *backend_, moved.solver);  // reused
  const SolveResult c = solve_problem(finer.problem, *backend_, finer.solver);  // analysed anew
  const SolveResult d = solve_problem(moved.problem, *backend_, moved.solver);  // analysed anew
  auto fresh = host_.make_backend("ocp_sqp", Config::map());
  const SolveResult b_fresh = solve_problem(moved.problem, *fresh, moved.solver);
  const SolveResult c_fresh = solve_problem(finer.problem, *fresh, finer.solver);
  ASSERT_EQ(b_fresh.summary.status, SolverStatus::kSuccess) << b_fresh.summary.message;
  EXPECT_NE(a.solution.x, b.solution.x) << "the start did not change the solution";
  EXPECT_EQ(b.solution.x, b_fresh.solution.x);
  EXPECT_EQ(b.solution.constraint_multipliers, b_fresh.solution.constraint_multipliers);
  EXPECT_EQ(c.solution.x, c_fresh.solution.x);
  EXPECT_EQ(d.solution.x, b_fresh.solution.x);
  // Through a workspace (as the MPC solves) the transcriptions share a structure id and the
  // analysis is reused without comparing the sparsity: still the fresh backend's solve.
  auto kept = host_.make_backend("ocp_sqp", Config::map());
  SolveWorkspace ws;
  ASSERT_EQ(solve_problem(first.problem, *kept, first.solver, 10, &ws).summary.status,
            SolverStatus::kSuccess);
  const std::uint64_t id = ws.transcription->structure_id();
  const SolveResult e = solve_problem(moved.problem, *kept, moved.solver, 10, &ws);
  EXPECT_EQ(ws.transcription->structure_id(), id);
  EXPECT_EQ(e.solution.x, b_fresh.solution.x);
  EXPECT_EQ(e.solution.constraint_multipliers, b_fresh.solution.constraint_multipliers);
}

// Warm starts: within a solve (the default) each QP starts from the one before it, and with
// qp_warm_start across a solve's first QP starts from the last solve's final one (an NLP of
// the same structure): the same optimum as from cold starts, in fewer interior-point
// iterations each.
TEST_F(OcpSqpBackendTest, StartsEachQpFromTheMultipliersOfTheLastOne) {
  const ProblemFile first = example("van_der_pol");
  const ProblemFile moved = moved_van_der_pol(host_);
  const auto with = [&](const char* mode) {
    SolverOptions o = moved.solver;
    o.backend_options = Config::from_yaml_string(std::string("{qp_warm_start: ") + mode + "}");
    return o;
  };
  ASSERT_EQ(solve_problem(first.problem, *backend_, first.solver).summary.status,
            SolverStatus::kSuccess);
  const SolveResult across = solve_problem(moved.problem, *backend_, with("across"));
  const SolveResult within =
      solve_problem(moved.problem, *host_.make_backend("ocp_sqp", Config::map()), moved.solver);
  const SolveResult cold =
      solve_problem(moved.problem, *host_.make_backend("ocp_sqp", Config::map()), with("none"));
  for (const SolveResult* r : {&cold, &within, &across}) {
    ASSERT_EQ(r->summary.status, SolverStatus::kSuccess) << r->summary.message;
    EXPECT_NEAR(r->summary.objective, cold.summary.objective,
                1e-8 * std::max(1.0, cold.summary.objective));
    EXPECT_LT(r->summary.max_constraint_violation, 1e-8);
  }
  EXPECT_LT(within.summary.inner_iterations, cold.summary.inner_iterations);
  EXPECT_LT(across.summary.inner_iterations, within.summary.inner_iterations)
      << across.summary.message << " against " << within.summary.message;
  std::printf(
      "van der Pol, interior-point iterations: %d cold, %d warm within the solve, %d also from the "
      "last "
      "solve\n",
      cold.summary.inner_iterations, within.summary.inner_iterations,
      across.summary.inner_iterations);
}

// At the solution, grad f + J^T lambda + bound multipliers = 0, with the multipliers returned.
TEST_F(OcpSqpBackendTest, ReturnsMultipliersThatSatisfyTheKktConditions) {
  ProblemFile pf = example("van_der_pol");
  LgrTranscription nlp(pf.problem);
  SolverOptions o = pf.solver;
  o.tolerance = 1e-10;
  NlpSolution sol;
  const SolverSummary s = backend_->solve(nlp, o, &sol);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  ASSERT_EQ(sol.constraint_multipliers.size(), std::size_t(m));
  std::vector<double> grad(n), jac(nlp.jacobian_nonzeros());
  std::vector<int> r(jac.size()), c(jac.size());
  ASSERT_TRUE(nlp.gradient(sol.x.data(), grad.data()));
  ASSERT_TRUE(nlp.jacobian(sol.x.data(), jac.data()));
  nlp.jacobian_structure(r.data(), c.data());
  for (std::size_t t = 0; t < jac.size(); ++t)
    grad[c[t]] += jac[t] * sol.constraint_multipliers[r[t]];
  double worst = 0.0, size = 0.0;
  for (int i = 0; i < n; ++i)
    worst = std::max(worst, std::fabs(grad[i] + sol.upper_bound_multipliers[i] -
                                      sol.lower_bound_multipliers[i]));
  for (double l : sol.constraint_multipliers) size = std::max(size, std::fabs(l));
  EXPECT_GT(size, 1e-3);
  EXPECT_LT(worst, 1e-8);
}

// The QP's fixed variables (the fixed initial state, here) eliminated or kept as equality
// rows: the same optimum and multipliers, and the eliminated solve says what it removed.
TEST_F(OcpSqpBackendTest, EliminatingTheQpsFixedVariablesKeepsTheSolution) {
  for (const char* name : {"van_der_pol", "hypersensitive", "bryson_denham", "lqr_fixed_end"}) {
    SCOPED_TRACE(name);
    ProblemFile pf = example(name);
    LgrTranscription nlp(pf.problem);
    SolverOptions o = pf.solver;
    o.tolerance = 1e-10;
    NlpSolution eliminated, kept;
    const SolverSummary se = backend_->solve(nlp, o, &eliminated);
    o.backend_options = Config::from_yaml_string("{qp_eliminate_fixed: false}");
    const SolverSummary sk = backend_->solve(nlp, o, &kept);
    ASSERT_EQ(se.status, SolverStatus::kSuccess) << se.message;
    ASSERT_EQ(sk.status, SolverStatus::kSuccess) << sk.message;
    EXPECT_TRUE(contains(se.message, "fixed QP variables eliminated")) << se.message;
    EXPECT_FALSE(contains(sk.message, "eliminated")) << sk.message;
    EXPECT_NEAR(se.objective, sk.objective, 1e-8 * std::max(1.0, std::fabs(sk.objective)));
    double dx = 0.0, dl = 0.0, size = 1.0;
    for (std::size_t i = 0; i < kept.x.size(); ++i)
      dx = std::max(dx, std::fabs(eliminated.x[i] - kept.x[i]));
    for (const auto& [a, b] :
         {std::pair{&eliminated.constraint_multipliers, &kept.constraint_multipliers},
          {&eliminated.lower_bound_multipliers, &kept.lower_bound_multipliers},
          {&eliminated.upper_bound_multipliers, &kept.upper_bound_multipliers}})
      for (std::size_t i = 0; i < b->size(); ++i) {
        dl = std::max(dl, std::fabs((*a)[i] - (*b)[i]));
        size = std::max(size, std::fabs((*b)[i]));
      }
    EXPECT_LT(dx, 1e-6);
    EXPECT_LT(dl, 1e-5 * size);
  }
}

// qp_dump: the condensed QPs of a solve in the QP file format, as many as asked; a file that
// cannot be written is a failed solve that says why.
TEST_F(OcpSqpBackendTest, DumpsItsQpsIntoAQpFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("galileo_qp_dump_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ProblemFile pf = example("van_der_pol");
  LgrTranscription nlp(pf.problem);
  SolverOptions o = pf.solver;
  for (int count : {2, 100}) {
    // A file per count: the dump goes on across solves into the same file.
    const std::string file = (dir / ("qps" + std::to_string(count) + ".bin")).string();
    o.backend_options = Config::from_yaml_string(
        "{qp_dump: '" + file + "', qp_dump_count: " + std::to_string(count) + "}");
    NlpSolution sol;
    const SolverSummary s = backend_->solve(nlp, o, &sol);
    ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
    const std::vector<qp::OcpQp> qps = qp::read_ocp_qps_file(file);
    // One QP per SQP iteration, the count reached first.
    EXPECT_EQ(static_cast<int>(qps.size()), std::min(count, s.iterations));
    for (const qp::OcpQp& q : qps) {
      EXPECT_TRUE(q.check().empty()) << q.check();
      EXPECT_TRUE(contains(s.message, std::to_string(q.stages.size()) + " stages")) << s.message;
    }
  }
  o.backend_options =
      Config::from_yaml_string("{qp_dump: '" + (dir / "no" / "such" / "q.bin").string() + "'}");
  NlpSolution sol;
  const SolverSummary s = backend_->solve(nlp, o, &sol);
  EXPECT_EQ(s.status, SolverStatus::kFailure);
  EXPECT_TRUE(contains(s.message, "qp_dump")) << s.message;
  std::filesystem::remove_all(dir);
}

TEST_F(OcpSqpBackendTest, LimitsAndInterruptsAreStatuses) {
  ProblemFile pf = example("van_der_pol");
  SolverOptions o = pf.solver;
  o.max_iterations = 1;
  EXPECT_EQ(solve_problem(pf.problem, *backend_, o).summary.status, SolverStatus::kMaxIterations);
  o = pf.solver;
  o.time_limit_s = 1e-9;
  EXPECT_EQ(solve_problem(pf.problem, *backend_, o).summary.status, SolverStatus::kTimeLimit);
  o = pf.solver;
  std::atomic<bool> stop{true};
  o.interrupt = &stop;
  EXPECT_EQ(solve_problem(pf.problem, *backend_, o).summary.status, SolverStatus::kInterrupted);
  o = pf.solver;
  int calls = 0;
  o.on_iteration = [&calls](const IterationInfo& info) {
    return ++calls < 2 && info.iteration >= 0;
  };
  EXPECT_EQ(solve_problem(pf.problem, *backend_, o).summary.status, SolverStatus::kInterrupted);
  EXPECT_EQ(calls, 2);
}

// A model that cannot be evaluated at the start: a status naming the model's message.
class FailingNlp final : public ForwardingNlp {
 public:
  using ForwardingNlp::ForwardingNlp;
  bool objective(const double*, double*) override { return false; }
  std::string failure_message() const override { return "the test's model failed here"; }
};

TEST_F(OcpSqpBackendTest, AFailedEvaluationIsAStatus) {
  ProblemFile pf = example("van_der_pol");
  LgrTranscription nlp(pf.problem);
  FailingNlp failing(nlp);
  NlpSolution sol;
  const SolverSummary s = backend_->solve(failing, pf.solver, &sol);
  EXPECT_EQ(s.status, SolverStatus::kEvaluationError);
  EXPECT_TRUE(contains(s.message, "the test's model failed here")) << s.message;
  EXPECT_EQ(sol.x.size(), std::size_t(nlp.num_variables()));
}

// On a linear-quadratic problem one full step is the QP's solution: prepared at one start and
// fed back another, it is the optimum (Ipopt's) of the problem from the other start. The
// feedback therefore reads the new bounds, and only it depends on them. Also on 3 segments
// with controls of degree 5, whose shared control nodes ride in the knots' states.
TEST_F(OcpSqpBackendTest, AFeedbackFromANewStartSolvesTheProblemFromThere) {
  for (const bool carried : {false, true}) {
    SCOPED_TRACE(carried ? "control_degree 5 on 3 segments" : "one segment");
    expect_feedback_solves_from_a_new_start(
        carried ? testing::LoadProblem(
                      testing::Replaced(
                          testing::ReadFile(testing::SourcePath("examples/lqr_fixed_end.yaml")),
                          "segments: 1\n    degree: 8\n",
                          "segments: 3\n    degree: 8\n    control_degree: 5\n"),
                      host_)
                : example("lqr_fixed_end"));
  }
}

void OcpSqpBackendTest::expect_feedback_solves_from_a_new_start(ProblemFile pf) {
  const Phase& phase = pf.problem.phases.front();
  ASSERT_TRUE(phase.segments == 1 || phase.effective_control_degree() == 5);
  const std::size_t i = testing::StartStateIndex(pf.problem);
  ASSERT_EQ(pf.problem.fixed_states[i].value, std::vector<double>{1.0});
  pf.problem.phases[0].reference = {1.0};  // the chart of both problems
  SolverOptions o = pf.solver;
  SolveWorkspace ws;
  std::string why;
  ASSERT_TRUE(prepare_problem(pf.problem, *backend_, o, &ws, &why)) << why;
  ws.transcription->set_fixed_state(i, {0.3});
  const SolveResult fb = feedback_problem(*backend_, o, &ws);
  EXPECT_EQ(fb.summary.status, SolverStatus::kMaxIterations) << fb.summary.message;
  EXPECT_EQ(fb.summary.iterations, 1);
  EXPECT_TRUE(contains(fb.summary.message, "real-time iteration")) << fb.summary.message;
  EXPECT_TRUE(contains(fb.summary.message, "prepared in")) << fb.summary.message;
  EXPECT_FALSE(contains(fb.summary.message, "one dense stage")) << fb.summary.message;
  EXPECT_GT(fb.summary.prepare_time_s, 0.0);
  EXPECT_GE(fb.summary.inner_iterations, 1) << "the QP's interior-point iterations";
  Problem moved = pf.problem;
  moved.fixed_states[i].value = {0.3};
  const SolveResult theirs = solve_problem(moved, *ipopt_, pf.solver);
  ASSERT_TRUE(theirs.summary.converged()) << theirs.summary.message;
  EXPECT_NEAR(fb.summary.objective, theirs.summary.objective,
              1e-8 * std::max(1.0, theirs.summary.objective));
  EXPECT_LT(fb.summary.max_constraint_violation, 1e-9);
  EXPECT_NEAR(fb.trajectory.phases[0].x.front()[0], 0.3, 1e-12);
  const SolveResult from_one = solve_problem(pf.problem, *ipopt_, pf.solver);
  EXPECT_GT(std::fabs(from_one.summary.objective - theirs.summary.objective), 1e-3)
      << "the start does not matter";
}

// With the bounds unchanged, the split is the real-time iteration's solve (one full step),
// bit for bit, on a nonlinear problem and with either Hessian.
TEST_F(OcpSqpBackendTest, APreparedIterationIsTheRealTimeIterationsStep) {
  for (const HessianStrategy h : {HessianStrategy::kExact, HessianStrategy::kGaussNewton}) {
    SCOPED_TRACE(to_string(h));
    ProblemFile pf = example(h == HessianStrategy::kExact ? "van_der_pol" : "hypersensitive");
    SolverOptions o = pf.solver;
    o.hessian = h;
    o.max_iterations = 1;
    o.backend_options = Config::from_yaml_string("{line_search: false}");
    const SolveResult one = solve_problem(pf.problem, *backend_, o);
    ASSERT_EQ(one.summary.status, SolverStatus::kMaxIterations) << one.summary.message;
    SolveWorkspace ws;
    std::string why;
    ASSERT_TRUE(prepare_problem(pf.problem, *backend_, o, &ws, &why)) << why;
    const SolveResult fb = feedback_problem(*backend_, o, &ws);
    ASSERT_EQ(fb.summary.status, SolverStatus::kMaxIterations) << fb.summary.message;
    EXPECT_EQ(fb.solution.x, one.solution.x);
    EXPECT_EQ(fb.solution.constraint_multipliers, one.solution.constraint_multipliers);
    EXPECT_EQ(fb.summary.objective, one.summary.objective);
  }
}

// Changes the bounds the wrapped NLP reports.
class EditedBounds final : public ForwardingNlp {
 public:
  using ForwardingNlp::ForwardingNlp;
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    inner().bounds(xl, xu, gl, gu);
    for (int i = 0; i < num_variables(); ++i) xl[i] = std::max(xl[i], variable_floor);
    if (widen_row) gu[0] += 1.0;
  }
  double variable_floor = -kInfinity;
  bool widen_row = false;
};

TEST_F(OcpSqpBackendTest, AFeedbackNeedsItsPreparation) {
  ProblemFile pf = example("van_der_pol");
  LgrTranscription nlp(pf.problem), other(pf.problem);
  NlpSolution sol;
  SolverSummary s = backend_->feedback(nlp, pf.solver, &sol);
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_TRUE(contains(s.message, "not prepared")) << s.message;
  std::string why;
  ASSERT_TRUE(backend_->prepare(nlp, pf.solver, &why)) << why;
  s = backend_->feedback(other, pf.solver, &sol);
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem) << "fed back another NLP";
  ASSERT_TRUE(backend_->prepare(nlp, pf.solver, &why)) << why;
  EXPECT_EQ(backend_->feedback(nlp, pf.solver, &sol).status, SolverStatus::kMaxIterations);
  EXPECT_EQ(backend_->feedback(nlp, pf.solver, &sol).status, SolverStatus::kInvalidProblem)
      << "a feedback uses up its preparation";

  // Only the values of variable bounds may change in between.
  EditedBounds edited(nlp);
  ASSERT_TRUE(backend_->prepare(edited, pf.solver, &why)) << why;
  edited.widen_row = true;
  s = backend_->feedback(edited, pf.solver, &sol);
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_TRUE(contains(s.message, "constraint bounds changed")) << s.message;
  edited.widen_row = false;
  ASSERT_TRUE(backend_->prepare(edited, pf.solver, &why)) << why;
  edited.variable_floor = -1e3;  // every interior state gains a bound
  s = backend_->feedback(edited, pf.solver, &sol);
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_TRUE(contains(s.message, "changed kind")) << s.message;

  // A backend without the split says so; the problem-level call then reports it.
  SolveWorkspace ws;
  EXPECT_FALSE(prepare_problem(pf.problem, *ipopt_, pf.solver, &ws, &why));
  EXPECT_TRUE(contains(why, "ipopt has no preparation/feedback split")) << why;
  EXPECT_EQ(feedback_problem(*ipopt_, pf.solver, &ws).summary.status,
            SolverStatus::kInvalidProblem);
  EXPECT_TRUE(ws.transcription != nullptr) << "the transcription is kept for a solve";
}

}  // namespace
}  // namespace galileo
