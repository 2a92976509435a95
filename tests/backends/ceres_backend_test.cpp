// The Ceres backend: an augmented Lagrangian over Ceres's bound-constrained least squares.
// Checked against the known answers of testing/test_nlps.hpp and two classic problems;
// options are validated before a solve, limits and interrupts are statuses.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <regex>
#include <stdexcept>

#include "testing/test_nlps.hpp"
#include "testing/testing.hpp"
#include "galileo/core/constants.hpp"

namespace galileo {
namespace {

using galileo::testing::contains;

// Delegates to another NLP; can hide its residuals and make evaluations fail (or throw) in
// a region, and counts residual evaluations and failures.
class WrappedNlp final : public ForwardingNlp {
 public:
  explicit WrappedNlp(Nlp& inner) : ForwardingNlp(inner) {}
  bool hide_residuals = false;
  std::function<bool(const double*)> fails_at = [](const double*) { return false; };
  std::function<void(const double*)> throws_at = [](const double*) {};
  int residual_calls = 0;
  int failures = 0;

  bool objective(const double* x, double* f) override {
    throws_at(x);
    return ok(x) && ForwardingNlp::objective(x, f);
  }
  bool gradient(const double* x, double* g) override {
    return ok(x) && ForwardingNlp::gradient(x, g);
  }
  int num_residuals() const override { return hide_residuals ? 0 : ForwardingNlp::num_residuals(); }
  bool residuals(const double* x, double* r) override {
    ++residual_calls;
    return ok(x) && ForwardingNlp::residuals(x, r);
  }
  int residual_jacobian_nonzeros() const override {
    return hide_residuals ? 0 : ForwardingNlp::residual_jacobian_nonzeros();
  }
  bool residual_jacobian(const double* x, double* v) override {
    return ok(x) && ForwardingNlp::residual_jacobian(x, v);
  }
  std::string failure_message() const override { return "model undefined in the test region"; }

 private:
  bool ok(const double* x) {
    if (!fails_at(x)) return true;
    ++failures;
    return false;
  }
};

class CeresBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!host_.has(PluginKind::kBackend, "ceres")) GTEST_SKIP() << "ceres backend not built";
    backend_ = host_.make_backend("ceres", Config::map());
  }
  std::string validate(const std::string& yaml) {
    SolverOptions o;
    o.backend_options = Config::from_yaml_string(yaml, "opts.yaml");
    std::string why;
    return backend_->validate(o, &why) ? "" : why;
  }
  SolveResult solve_example(const std::string& name, SolverOptions* options = nullptr) {
    ProblemFile pf = load_problem_file(testing::SourcePath("examples/" + name + ".yaml"), host_);
    return solve_problem(pf.problem, *backend_, options ? *options : pf.solver);
  }
  SolverOptions example_options(const std::string& name) {
    return load_problem_file(testing::SourcePath("examples/" + name + ".yaml"), host_).solver;
  }
  PluginHost host_;
  std::shared_ptr<NlpBackend> backend_;
};

// "... (outer N, inner M)" at the end of every message.
void ExpectCounts(const SolverSummary& s) {
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s.message, m, std::regex(R"(\(outer (\d+), inner (\d+)\))")))
      << s.message;
  EXPECT_GE(std::stoi(m[1]), 1) << s.message;
  EXPECT_EQ(std::stoi(m[2]), s.iterations) << s.message;
}

TEST_F(CeresBackendTest, IsRegisteredWithItsCeresVersion) {
  EXPECT_EQ(backend_->name(), "ceres");
  bool found = false;
  for (const PluginInfo& p : host_.list()) {
    if (p.kind != "backend" || p.name != "ceres") continue;
    found = true;
    EXPECT_TRUE(std::regex_match(p.version, std::regex(R"(\d+\.\d+\.\d+)"))) << p.version;
    EXPECT_TRUE(contains(p.description, "augmented Lagrangian")) << p.description;
  }
  EXPECT_TRUE(found);
}

TEST_F(CeresBackendTest, AcceptsValidOptionsOfEachType) {
  EXPECT_EQ(validate("{max_outer_iterations: 20, initial_penalty: 100, penalty_growth: 5, "
                     "max_penalty: 1e8, violation_reduction: 0.5, acceptable_violation: 1e-5, "
                     "inner_max_iterations: 50, linear_solver: dense_qr, curvature: gauss_newton, "
                     "gradient_tolerance: 1e-9, function_tolerance: 1e-12, "
                     "parameter_tolerance: 1e-10}"),
            "");
  EXPECT_EQ(validate("{linear_solver: sparse_normal_cholesky}"), "");
  EXPECT_EQ(validate("{linear_solver: dense_normal_cholesky, curvature: lagrangian}"), "");
}

TEST_F(CeresBackendTest, RefusesUnknownOptionsWithASuggestion) {
  const std::string e = validate("{max_outer_iteration: 5}");
  EXPECT_TRUE(contains(e, "unknown ceres option 'max_outer_iteration'")) << e;
  EXPECT_TRUE(contains(e, "did you mean 'max_outer_iterations'")) << e;
  EXPECT_TRUE(contains(e, "opts.yaml:1:")) << e;
}

TEST_F(CeresBackendTest, RefusesWrongTypesRangesAndValues) {
  EXPECT_TRUE(contains(validate("{inner_max_iterations: many}"), "expected an integer"));
  EXPECT_TRUE(contains(validate("{inner_max_iterations: 0}"), "at least 1"));
  EXPECT_TRUE(contains(validate("{initial_penalty: -1}"), "must be positive"));
  EXPECT_TRUE(contains(validate("{penalty_growth: 1}"), "greater than 1"));
  EXPECT_TRUE(contains(validate("{violation_reduction: 1.5}"), "(0, 1)"));
  EXPECT_TRUE(contains(validate("{initial_penalty: 1e6, max_penalty: 10}"), "at least initial"));
  const std::string e = validate("{linear_solver: dense_qrr}");
  EXPECT_TRUE(contains(e, "valid: sparse_normal_cholesky, dense_qr, dense_normal_cholesky")) << e;
  EXPECT_TRUE(contains(e, "did you mean 'dense_qr'")) << e;
  EXPECT_TRUE(contains(validate("{curvature: newton}"), "valid: lagrangian, gauss_newton"));
}

TEST_F(CeresBackendTest, SolveRefusesBadOptionsWithoutSolving) {
  testing::KnownProblem kp = testing::Hs071();
  SolverOptions o;
  o.backend_options = Config::from_yaml_string("{curvature: newton}", "opts.yaml");
  const SolverSummary s = backend_->solve(*kp.nlp, o, nullptr);
  EXPECT_EQ(s.status, SolverStatus::kInvalidProblem);
  EXPECT_TRUE(contains(s.message, "curvature")) << s.message;
  EXPECT_EQ(s.iterations, 0);
  SolverOptions generic;
  generic.tolerance = -1;
  EXPECT_EQ(backend_->solve(*kp.nlp, generic, nullptr).status, SolverStatus::kInvalidProblem);
}

TEST_F(CeresBackendTest, SolvesBoundedLeastSquaresThroughItsResiduals) {
  testing::KnownProblem kp = testing::BoundedLeastSquares();
  WrappedNlp nlp(*kp.nlp);
  NlpSolution sol;
  const SolverSummary s = backend_->solve(nlp, SolverOptions{}, &sol);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(s.objective, kp.objective, 1e-10);
  ASSERT_EQ(sol.x.size(), 2u);
  EXPECT_NEAR(sol.x[0], 0.5, 1e-10);  // on its bound
  EXPECT_NEAR(sol.x[1], 0.25, 1e-8);
  EXPECT_GT(nlp.residual_calls, 0);
  EXPECT_EQ(s.n_variables, 2);
  EXPECT_EQ(s.n_constraints, 0);
  EXPECT_TRUE(sol.constraint_multipliers.empty());

  // The same objective without its residuals goes through sqrt(2 (f - shift)): slower.
  WrappedNlp hidden(*kp.nlp);
  hidden.hide_residuals = true;
  const SolverSummary h = backend_->solve(hidden, SolverOptions{}, nullptr);
  ASSERT_EQ(h.status, SolverStatus::kSuccess) << h.message;
  EXPECT_NEAR(h.objective, kp.objective, 1e-8);
  EXPECT_EQ(hidden.residual_calls, 0);
  EXPECT_LT(s.iterations, h.iterations);
}

TEST_F(CeresBackendTest, SolvesHs071WhoseObjectiveIsNotASumOfSquares) {
  testing::KnownProblem kp = testing::Hs071();
  NlpSolution sol;
  const SolverSummary s = backend_->solve(*kp.nlp, SolverOptions{}, &sol);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(s.objective, kp.objective, 1e-8 * kp.objective);
  EXPECT_LT(s.max_constraint_violation, 1e-8);
  ASSERT_EQ(sol.x.size(), 4u);
  const double x_star[] = {1.0, 4.74299963, 3.82114998, 1.37940829};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(sol.x[i], x_star[i], 1e-5) << i;
  // f + lambda^T g: the active lower bound g1 >= 25 has a negative multiplier (Ipopt's values).
  ASSERT_EQ(sol.constraint_multipliers.size(), 2u);
  EXPECT_NEAR(sol.constraint_multipliers[0], -0.55229366, 1e-5);
  EXPECT_NEAR(sol.constraint_multipliers[1], 0.16146856, 1e-5);
  ExpectCounts(s);
}

TEST_F(CeresBackendTest, SolvesTheLinearProgramThroughSlacks) {
  testing::KnownProblem kp = testing::LinearProgram();
  NlpSolution sol;
  const SolverSummary s = backend_->solve(*kp.nlp, SolverOptions{}, &sol);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(s.objective, -5.0, 1e-7);
  EXPECT_NEAR(sol.x[0], 3.0, 1e-6);
  EXPECT_NEAR(sol.x[1], 1.0, 1e-6);
  // Both upper bounds active: (-1, -2) + l1 (1, 1) + l2 (1, 3) = 0.
  ASSERT_EQ(sol.constraint_multipliers.size(), 2u);
  EXPECT_NEAR(sol.constraint_multipliers[0], 0.5, 1e-5);
  EXPECT_NEAR(sol.constraint_multipliers[1], 0.5, 1e-5);
}

TEST_F(CeresBackendTest, SolvesTheConvexQpWithAnActiveBound) {
  testing::KnownProblem kp = testing::ConvexQp();
  NlpSolution sol;
  const SolverSummary s = backend_->solve(*kp.nlp, SolverOptions{}, &sol);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(s.objective, -2.0 / 3.0, 1e-7);
  EXPECT_NEAR(sol.x[2], 0.0, 1e-12);  // held on its bound, not near it
  ASSERT_EQ(sol.constraint_multipliers.size(), 1u);
  EXPECT_NEAR(sol.constraint_multipliers[0], 1.0 / 3.0, 1e-5);
}

TEST_F(CeresBackendTest, ReportsInfeasibleAndUnboundedProblems) {
  testing::KnownProblem inf = testing::InfeasibleProblem();
  const SolverSummary a = backend_->solve(*inf.nlp, SolverOptions{}, nullptr);
  EXPECT_EQ(a.status, SolverStatus::kInfeasible) << a.message;
  // With s = x1 + x2, x1^2 + x2^2 >= s^2 / 2: no point is closer than 1 to both rows.
  EXPECT_GE(a.max_constraint_violation, 1.0 - 1e-9);
  EXPECT_TRUE(contains(a.message, "infeasible")) << a.message;
  testing::KnownProblem unb = testing::UnboundedProblem();
  const SolverSummary b = backend_->solve(*unb.nlp, SolverOptions{}, nullptr);
  EXPECT_EQ(b.status, SolverStatus::kUnbounded) << b.message;
  EXPECT_LT(b.objective, -1e12);
}

TEST_F(CeresBackendTest, SolvesTheClassicProblemsToTheirAnalyticOptima) {
  const SolveResult b = solve_example("brachistochrone");
  ASSERT_EQ(b.summary.status, SolverStatus::kSuccess) << b.summary.message;
  EXPECT_NEAR(b.summary.objective, 0.824759143157, 1e-10);
  EXPECT_LT(b.summary.max_constraint_violation, 1e-11);
  const SolveResult d = solve_example("bryson_denham");
  ASSERT_EQ(d.summary.status, SolverStatus::kSuccess) << d.summary.message;
  EXPECT_NEAR(d.summary.objective, 4.0, 1e-7);
}

TEST_F(CeresBackendTest, TranscriptionMultipliersMatchIpopts) {
  if (!host_.has(PluginKind::kBackend, "ipopt")) GTEST_SKIP() << "ipopt backend not built";
  auto ipopt = host_.make_backend("ipopt", Config::map());
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/brachistochrone.yaml"), host_);
  const SolveResult c = solve_problem(pf.problem, *backend_, pf.solver);
  const SolveResult i = solve_problem(pf.problem, *ipopt, pf.solver);
  ASSERT_EQ(c.summary.status, SolverStatus::kSuccess) << c.summary.message;
  ASSERT_EQ(i.summary.status, SolverStatus::kSuccess) << i.summary.message;
  const std::vector<double>& lc = c.solution.constraint_multipliers;
  const std::vector<double>& li = i.solution.constraint_multipliers;
  ASSERT_EQ(lc.size(), li.size());
  double scale = 0;
  for (double v : li) scale = std::max(scale, std::fabs(v));
  ASSERT_GT(scale, 0.0);
  for (std::size_t k = 0; k < lc.size(); ++k) EXPECT_NEAR(lc[k], li[k], 1e-4 * scale) << k;
}

TEST_F(CeresBackendTest, GaussNewtonCurvatureAloneIsTheSlowerWay) {
  SolverOptions o = example_options("brachistochrone");
  const SolveResult lagrangian = solve_example("brachistochrone", &o);
  o.backend_options = Config::from_yaml_string("{curvature: gauss_newton}");
  o.max_iterations = 3 * lagrangian.summary.iterations;
  const SolveResult gn = solve_example("brachistochrone", &o);
  ASSERT_EQ(lagrangian.summary.status, SolverStatus::kSuccess);
  EXPECT_EQ(gn.summary.status, SolverStatus::kMaxIterations) << gn.summary.message;
}

TEST_F(CeresBackendTest, DenseLinearSolversGiveTheSameAnswer) {
  testing::KnownProblem kp = testing::Hs071();
  SolverOptions o;
  o.backend_options = Config::from_yaml_string("{linear_solver: dense_qr}");
  const SolverSummary s = backend_->solve(*kp.nlp, o, nullptr);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(s.objective, kp.objective, 1e-8 * kp.objective);
}

TEST_F(CeresBackendTest, IterationLimitsAreStatuses) {
  testing::KnownProblem kp = testing::Hs071();
  SolverOptions o;
  o.max_iterations = 5;
  const SolverSummary s = backend_->solve(*kp.nlp, o, nullptr);
  EXPECT_EQ(s.status, SolverStatus::kMaxIterations) << s.message;
  EXPECT_EQ(s.iterations, 5);
  ExpectCounts(s);

  SolverOptions outer;
  outer.backend_options = Config::from_yaml_string("{max_outer_iterations: 1}");
  const SolverSummary t = backend_->solve(*kp.nlp, outer, nullptr);
  EXPECT_EQ(t.status, SolverStatus::kMaxIterations) << t.message;
  EXPECT_TRUE(contains(t.message, "max_outer_iterations = 1")) << t.message;
  EXPECT_TRUE(contains(t.message, "(outer 1, inner")) << t.message;
}

TEST_F(CeresBackendTest, TimeLimitIsAStatus) {
  SolverOptions o = example_options("brachistochrone");
  o.time_limit_s = 1e-9;
  const SolveResult r = solve_example("brachistochrone", &o);
  EXPECT_EQ(r.summary.status, SolverStatus::kTimeLimit) << r.summary.message;
}

TEST_F(CeresBackendTest, CallbackAndInterruptStopTheSolve) {
  SolverOptions o = example_options("brachistochrone");
  int calls = 0;
  o.on_iteration = [&](const IterationInfo& it) {
    ++calls;
    EXPECT_EQ(it.iteration, calls - 1);
    EXPECT_TRUE(std::isfinite(it.objective));
    EXPECT_GE(it.primal_infeasibility, 0.0);
    EXPECT_TRUE(std::isnan(it.barrier_parameter));
    EXPECT_GE(it.elapsed_s, 0.0);
    return it.iteration < 3;
  };
  const SolveResult r = solve_example("brachistochrone", &o);
  EXPECT_EQ(r.summary.status, SolverStatus::kInterrupted) << r.summary.message;
  EXPECT_EQ(calls, 4);
  EXPECT_EQ(r.summary.iterations, 3);

  std::atomic<bool> stop{true};
  SolverOptions o2 = example_options("brachistochrone");
  o2.interrupt = &stop;
  EXPECT_EQ(solve_example("brachistochrone", &o2).summary.status, SolverStatus::kInterrupted);

  SolverOptions o3 = example_options("brachistochrone");
  o3.on_iteration = [](const IterationInfo&) -> bool { throw std::runtime_error("boom"); };
  const SolveResult t = solve_example("brachistochrone", &o3);
  EXPECT_EQ(t.summary.status, SolverStatus::kFailure);
  EXPECT_TRUE(contains(t.summary.message, "boom")) << t.summary.message;
}

TEST_F(CeresBackendTest, SummaryAccountsForTimeAndSizes) {
  const SolveResult r = solve_example("brachistochrone");
  const SolverSummary& s = r.summary;
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_EQ(s.backend, "ceres");
  EXPECT_GT(s.evaluation_time_s, 0.0);
  EXPECT_GT(s.solver_time_s, 0.0);
  EXPECT_NEAR(s.evaluation_time_s + s.solver_time_s, s.wall_time_s, 1e-12);
  EXPECT_EQ(s.n_variables, static_cast<int>(r.solution.x.size()));
  EXPECT_EQ(s.n_constraints, static_cast<int>(r.solution.constraint_multipliers.size()));
  EXPECT_GT(s.iterations, 0);
  ExpectCounts(s);
}

TEST_F(CeresBackendTest, EvaluationFailureAtTheStartIsReported) {
  testing::KnownProblem kp = testing::Hs071();
  WrappedNlp nlp(*kp.nlp);
  nlp.fails_at = [](const double*) { return true; };
  const SolverSummary s = backend_->solve(nlp, SolverOptions{}, nullptr);
  EXPECT_EQ(s.status, SolverStatus::kEvaluationError);
  EXPECT_TRUE(contains(s.message, "initial point")) << s.message;
  EXPECT_TRUE(contains(s.message, "model undefined in the test region")) << s.message;

  WrappedNlp throwing(*kp.nlp);
  throwing.throws_at = [](const double*) { throw std::runtime_error("model threw"); };
  const SolverSummary t = backend_->solve(throwing, SolverOptions{}, nullptr);
  EXPECT_EQ(t.status, SolverStatus::kEvaluationError);
  EXPECT_TRUE(contains(t.message, "model threw")) << t.message;
}

TEST_F(CeresBackendTest, EvaluationFailuresAwayFromTheStartRejectSteps) {
  // The first Levenberg-Marquardt steps from (-1.2, 1) swing x2 below -1.
  testing::KnownProblem kp = testing::BoundedLeastSquares();
  WrappedNlp nlp(*kp.nlp);
  nlp.fails_at = [](const double* x) { return x[1] < -1.0; };
  const SolverSummary s = backend_->solve(nlp, SolverOptions{}, nullptr);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_NEAR(s.objective, kp.objective, 1e-10);
  EXPECT_GT(nlp.failures, 0);
}

// f = (x0 - 1)^2 + (x1 - 3)^2 with x0 fixed by its bounds at `x0` (and x1 too when both are).
std::unique_ptr<Nlp> FixedVariableNlp(double x0, bool fix_both) {
  testing::SmallNlp::Functions fns;
  fns.f = [](const double* x) { return (x[0] - 1) * (x[0] - 1) + (x[1] - 3) * (x[1] - 3); };
  fns.grad = [](const double* x, double* g) {
    g[0] = 2 * (x[0] - 1);
    g[1] = 2 * (x[1] - 3);
  };
  fns.hess = [](const double*, double sigma, const double*, double* H) {
    H[0] = H[3] = 2 * sigma;
    H[1] = H[2] = 0;
  };
  const double inf = kInfinity;
  std::vector<double> xl{x0, fix_both ? 0.0 : -inf}, xu{x0, fix_both ? 0.0 : inf};
  return std::make_unique<testing::SmallNlp>(2, 0, xl, xu, std::vector<double>{},
                                             std::vector<double>{}, std::vector<double>{x0, 0.0},
                                             fns);
}

TEST_F(CeresBackendTest, FixedVariablesStayAtTheirBounds) {
  NlpSolution sol;
  auto one_free = FixedVariableNlp(2.0, false);
  const SolverSummary s = backend_->solve(*one_free, SolverOptions{}, &sol);
  ASSERT_EQ(s.status, SolverStatus::kSuccess) << s.message;
  EXPECT_EQ(sol.x[0], 2.0);
  EXPECT_NEAR(sol.x[1], 3.0, 1e-8);
  EXPECT_NEAR(s.objective, 1.0, 1e-12);

  auto none_free = FixedVariableNlp(2.0, true);
  const SolverSummary t = backend_->solve(*none_free, SolverOptions{}, &sol);
  ASSERT_EQ(t.status, SolverStatus::kSuccess) << t.message;
  EXPECT_EQ(t.objective, 1.0 + 9.0);
  EXPECT_EQ(t.iterations, 0);
}

}  // namespace
}  // namespace galileo
