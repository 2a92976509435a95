// Integral constraints: their rows against closed-form integrals, their derivatives against
// differences, their multipliers and the Hamiltonian against Dido's closed form, every
// backend on it, and the messages that name them.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "galileo/core/transcription.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

// x' = u over T = 2, x guessed linear from 0 to 1 and u = 1/2: the integrals of x, x^2 and
// of the time t are 1, 2/3 and 2 (fixed duration, so a time-varying integrand is allowed).
const char* const kRamp = R"(
phases:
  - name: ramp
    dynamics: {type: expression, states: [x], controls: [u], rates: {x: u}}
    segments: 3
    degree: 3
    duration: 2.0
    guess: {state: [[0.0], [1.0]], control: [[0.5], [0.5]]}
    running_cost: {type: expression, expression: "u^2"}
    integral_constraints:
      - {type: expression, expressions: ["x", "x^2"], lower: [1, 0], upper: [1, 1]}
      - {type: expression, expression: "t", upper: 5}
)";

int row_named(const LgrTranscription& nlp, const std::string& part) {
  for (int j = 0; j < nlp.num_constraints(); ++j)
    if (testing::contains(nlp.constraint_name(j), part)) return j;
  ADD_FAILURE() << "no row named like " << part;
  return 0;
}

TEST(IntegralConstraints, RowsAreTheRadauQuadratureOfTheirIntegrands) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(kRamp, host);
  LgrTranscription nlp(pf.problem);
  const LgrTranscription::Counts c = nlp.counts();
  EXPECT_EQ(c.integral_constraints, 3);
  EXPECT_EQ(nlp.num_constraints(), c.defect_constraints + 3);
  std::vector<double> x(nlp.num_variables()), g(nlp.num_constraints());
  std::vector<double> xl(x.size()), xu(x.size()), gl(g.size()), gu(g.size());
  nlp.initial_point(x.data());
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  ASSERT_TRUE(nlp.constraints(x.data(), g.data())) << nlp.failure_message();
  const int r0 = row_named(nlp, "integral constraint '"), r2 = r0 + 2;
  EXPECT_EQ(nlp.constraint_name(r0).rfind("phase 'ramp': integral constraint '", 0), 0u)
      << nlp.constraint_name(r0);
  EXPECT_TRUE(testing::contains(nlp.constraint_name(r0 + 1), "' row 1"));
  EXPECT_NEAR(g[r0], 1.0, 1e-13);
  EXPECT_NEAR(g[r0 + 1], 2.0 / 3.0, 1e-13);
  EXPECT_NEAR(g[r2], 2.0, 1e-13);
  EXPECT_EQ(gl[r0], 1.0);
  EXPECT_EQ(gu[r0 + 1], 1.0);
  EXPECT_EQ(gl[r2], -kInfinity);
  EXPECT_EQ(gu[r2], 5.0);
  // Summed over the phase, the rows couple every stage: no stage structure.
  StageStructure st;
  std::string why;
  EXPECT_FALSE(nlp.stage_structure(&st, &why));
  EXPECT_TRUE(testing::contains(why, "integral constraints")) << why;
}

TEST(IntegralConstraints, DerivativesMatchDifferencesWithAFreeDuration) {
  PluginHost host;
  std::string text = testing::Replaced(kRamp, "duration: 2.0", "duration: {guess: 2.0, upper: 9}");
  text = testing::Replaced(text, R"("t", upper: 5)", R"("sqrt(1 + u^2) * x", upper: 5)");
  const ProblemFile pf = testing::LoadProblem(text, host);
  testing::ExpectTranscriptionDerivatives(pf.problem, 1e-6);
}

TEST(IntegralConstraints, DidoMultiplierAndHamiltonianMatchTheCircularArc) {
  // The arc of radius R = 1/sqrt(2): u = (1/2 - t) / sqrt(R^2 - (t - 1/2)^2). From H = -y +
  // lambda u + nu sqrt(1 + u^2): lambda' = 1 and H_u = 0 at u(1/2) = 0 give lambda = t - 1/2;
  // at t = 0 (u = 1) nu = R, and H = 1/2 throughout. Without the integral's term nu g in H
  // it would vary with sqrt(1 + u^2) along the arc.
  PluginHost host;
  const ProblemFile pf =
      load_problem_file(testing::SourcePath("examples/expressions/dido.yaml"), host);
  auto backend = host.make_backend("ipopt", Config::map());
  const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  EXPECT_NEAR(r.summary.objective, 0.25 - M_PI / 8, 1e-10);
  LgrTranscription nlp(pf.problem);
  const int row = row_named(nlp, "integral constraint");
  ASSERT_EQ(static_cast<int>(r.solution.constraint_multipliers.size()), nlp.num_constraints());
  EXPECT_NEAR(r.solution.constraint_multipliers[row], 1 / std::sqrt(2.0), 1e-7);
  ASSERT_EQ(r.costates.size(), 1u);
  const PhaseCostates& c = r.costates[0];
  ASSERT_EQ(c.t.size(), 20u);
  for (std::size_t i = 0; i < c.t.size(); ++i) {
    EXPECT_NEAR(c.lambda[i][0], c.t[i] - 0.5, 1e-7) << c.t[i];
    EXPECT_NEAR(c.hamiltonian[i], 0.5, 1e-7) << c.t[i];
  }
}

TEST(IntegralConstraints, EveryBackendReachesDidosArc) {
  PluginHost host;
  int converged = 0;
  for (const std::string& name : host.available(PluginKind::kBackend)) {
    const ProblemFile pf =
        load_problem_file(testing::SourcePath("examples/expressions/dido.yaml"), host);
    auto backend = host.make_backend(name, Config::map());
    const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
    EXPECT_TRUE(r.summary.converged()) << name << ": " << r.summary.message;
    if (!r.summary.converged()) continue;
    ++converged;
    // Ceres' augmented Lagrangian meets the equality to its own, looser, tolerance.
    EXPECT_NEAR(r.summary.objective, 0.25 - M_PI / 8, name == "ceres" ? 1e-5 : 1e-8) << name;
  }
  EXPECT_GE(converged, 3);
}

TEST(IntegralConstraints, ANonFiniteIntegrandNamesItsPoint) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(
      testing::Replaced(kRamp, R"("t", upper: 5)", R"x("log(x)", upper: 5)x"), host);
  LgrTranscription nlp(pf.problem);
  std::vector<double> x(nlp.num_variables()), g(nlp.num_constraints());
  nlp.initial_point(x.data());
  std::fill(x.begin(), x.end(), -1.0);
  EXPECT_FALSE(nlp.constraints(x.data(), g.data()));
  const std::string m = nlp.failure_message();
  EXPECT_TRUE(testing::contains(m, "phase 'ramp', segment 0, collocation point 1")) << m;
  EXPECT_TRUE(testing::contains(m, "integrand of integral constraint")) << m;
}

TEST(IntegralConstraints, BadBoundsAreAFileError) {
  PluginHost host;
  const std::string text = testing::Replaced(kRamp, "upper: 5", "lower: 6, upper: 5");
  try {
    testing::LoadProblem(text, host);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(testing::contains(e.what(), "lower bound above upper bound")) << e.what();
  }
}

}  // namespace
}  // namespace galileo
