// One suite, every backend: the same problems with each backend's expected status and
// objective tolerance. A backend whose plugin is not built is skipped with a message.
//
// Tolerances are what each method reaches at its default options, with margin: Ipopt solves
// to 1e-8; NLopt's SLSQP stops on relative changes and is checked for feasibility; Ceres's
// augmented Lagrangian stops at the constraint tolerance (see docs/backends.md). Bryson-
// Denham's tolerance covers Ipopt's bound relaxation (1e-8 of the bound).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "testing/cli.hpp"
#include "testing/test_nlps.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

struct Expectation {
  SolverStatus status;
  double tolerance;  // relative objective tolerance (absolute below |f*| = 1); unused without f*
};

// backend -> problem -> what it must achieve.
const std::map<std::string, std::map<std::string, Expectation>> kExpected = {
    {"ipopt",
     {{"linear_program", {SolverStatus::kSuccess, 1e-7}},
      {"convex_qp", {SolverStatus::kSuccess, 1e-8}},
      {"hs071", {SolverStatus::kSuccess, 1e-8}},
      {"bounded_least_squares", {SolverStatus::kSuccess, 1e-8}},
      {"brachistochrone", {SolverStatus::kSuccess, 1e-8}},
      {"bryson_denham", {SolverStatus::kSuccess, 1e-4}},
      {"infeasible", {SolverStatus::kInfeasible, 0}},
      {"unbounded", {SolverStatus::kUnbounded, 0}}}},
    {"nlopt",  // default algorithm: SLSQP at these sizes
     {{"linear_program", {SolverStatus::kSuccess, 1e-8}},
      {"convex_qp", {SolverStatus::kSuccess, 1e-8}},
      {"hs071", {SolverStatus::kSuccess, 1e-8}},
      {"bounded_least_squares", {SolverStatus::kSuccess, 1e-8}},
      {"brachistochrone", {SolverStatus::kSuccess, 1e-9}},
      {"bryson_denham", {SolverStatus::kSuccess, 1e-8}},
      {"infeasible", {SolverStatus::kInfeasible, 0}},
      {"unbounded", {SolverStatus::kUnbounded, 0}}}},
    {"ceres",
     {{"linear_program", {SolverStatus::kSuccess, 1e-8}},
      {"convex_qp", {SolverStatus::kSuccess, 1e-7}},
      {"hs071", {SolverStatus::kSuccess, 1e-8}},
      {"bounded_least_squares", {SolverStatus::kSuccess, 1e-8}},
      {"brachistochrone", {SolverStatus::kSuccess, 1e-10}},
      {"bryson_denham", {SolverStatus::kSuccess, 1e-6}},
      {"infeasible", {SolverStatus::kInfeasible, 0}},
      {"unbounded", {SolverStatus::kUnbounded, 0}}}},
    {"ocp_sqp",  // the problems without a stage structure are one dense stage
     {{"linear_program", {SolverStatus::kSuccess, 1e-8}},
      {"convex_qp", {SolverStatus::kSuccess, 1e-8}},
      {"hs071", {SolverStatus::kSuccess, 1e-8}},
      {"bounded_least_squares", {SolverStatus::kSuccess, 1e-8}},
      {"brachistochrone", {SolverStatus::kSuccess, 1e-8}},
      {"bryson_denham", {SolverStatus::kSuccess, 1e-8}},
      {"infeasible", {SolverStatus::kInfeasible, 0}},
      {"unbounded", {SolverStatus::kUnbounded, 0}}}},
};

struct Case {
  std::string backend;
  std::string problem;
  friend void PrintTo(const Case& c, std::ostream* os) { *os << c.backend << "/" << c.problem; }
};

std::vector<Case> all_cases() {
  std::vector<Case> out;
  for (const char* b : {"ipopt", "nlopt", "ceres", "ocp_sqp"})
    for (const char* p : {"linear_program", "convex_qp", "hs071", "bounded_least_squares",
                          "brachistochrone", "bryson_denham", "infeasible", "unbounded"})
      out.push_back({b, p});
  return out;
}

class Conformance : public ::testing::TestWithParam<Case> {};

TEST_P(Conformance, MeetsItsExpectation) {
  const Case& c = GetParam();
  PluginHost host;
  if (!host.has(PluginKind::kBackend, c.backend))
    GTEST_SKIP() << "backend '" << c.backend << "' is not built here";
  const auto backend_it = kExpected.find(c.backend);
  ASSERT_NE(backend_it, kExpected.end()) << "no expectations recorded for " << c.backend;
  const Expectation& want = backend_it->second.at(c.problem);
  auto backend = host.make_backend(c.backend, Config::map());

  SolverSummary summary;
  double f_star = NAN;
  if (c.problem == "brachistochrone" || c.problem == "bryson_denham") {
    ProblemFile pf =
        load_problem_file(testing::SourcePath("examples/" + c.problem + ".yaml"), host);
    f_star = c.problem == "brachistochrone" ? 0.824759143157 : 4.0;
    summary = solve_problem(pf.problem, *backend, pf.solver).summary;
  } else {
    testing::KnownProblem kp;
    if (c.problem == "linear_program")
      kp = testing::LinearProgram();
    else if (c.problem == "convex_qp")
      kp = testing::ConvexQp();
    else if (c.problem == "hs071")
      kp = testing::Hs071();
    else if (c.problem == "bounded_least_squares")
      kp = testing::BoundedLeastSquares();
    else if (c.problem == "infeasible")
      kp = testing::InfeasibleProblem();
    else
      kp = testing::UnboundedProblem();
    f_star = kp.objective;
    NlpSolution sol;
    summary = backend->solve(*kp.nlp, SolverOptions{}, &sol);
  }
  EXPECT_EQ(summary.status, want.status)
      << to_string(summary.status) << " (" << summary.message << ")";
  if (want.status == SolverStatus::kSuccess && std::isfinite(f_star)) {
    EXPECT_NEAR(summary.objective, f_star, want.tolerance * std::max(1.0, std::fabs(f_star)));
    EXPECT_LT(summary.max_constraint_violation, 1e-6);
  }
  EXPECT_EQ(summary.backend, c.backend);
  EXPECT_GE(summary.wall_time_s, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, Conformance, ::testing::ValuesIn(all_cases()),
                         [](const auto& info) {
                           return info.param.backend + "_" + info.param.problem;
                         });

class ConformanceOverflow : public ::testing::TestWithParam<std::string> {};

// A duration of 1e308 makes every model output finite but the collocation defects (the
// duration times the state rates) infinite: each backend must end with a status (Ipopt 3.11
// aborted the process in MUMPS's clean-up), naming the entry.
TEST_P(ConformanceOverflow, AProblemThatOverflowsAtItsStartIsAnEvaluationError) {
  PluginHost host;
  if (!host.has(PluginKind::kBackend, GetParam()))
    GTEST_SKIP() << "backend '" << GetParam() << "' is not built here";
  const std::string base = testing::ReadFile(testing::SourcePath("examples/brachistochrone.yaml"));
  const std::string free_duration = "duration: {lower: 0.1, upper: 5.0, guess: 1.0}";
  ASSERT_NE(base.find(free_duration), std::string::npos);
  for (const char* duration : {"duration: 1e308", "duration: {lower: 0.1, guess: 1e308}"}) {
    SCOPED_TRACE(duration);
    std::string text = base;
    text.replace(text.find(free_duration), free_duration.size(), duration);
    ProblemFile pf = load_problem(Config::from_yaml_string(text, "overflow.yaml"), host,
                                  testing::SourcePath("examples"));
    auto backend = host.make_backend(GetParam(), Config::map());
    const SolverSummary s = solve_problem(pf.problem, *backend, pf.solver).summary;
    EXPECT_EQ(s.status, SolverStatus::kEvaluationError) << to_string(s.status) << ": " << s.message;
    EXPECT_NE(s.message.find("non-finite constraint value"), std::string::npos) << s.message;
    EXPECT_NE(s.message.find("phase durations are 1e+308"), std::string::npos) << s.message;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, ConformanceOverflow,
                         ::testing::Values("ipopt", "nlopt", "ceres", "ocp_sqp"),
                         [](const auto& info) { return info.param; });

TEST(KnownProblems, DerivativesAreExact) {
  for (auto make :
       {testing::LinearProgram, testing::ConvexQp, testing::Hs071, testing::BoundedLeastSquares,
        testing::InfeasibleProblem, testing::UnboundedProblem}) {
    testing::KnownProblem kp = make();
    SCOPED_TRACE(kp.name);
    std::vector<double> x(kp.nlp->num_variables());
    kp.nlp->initial_point(x.data());
    for (double& v : x) v += 0.1;
    testing::ExpectNlpDerivatives(*kp.nlp, x, 1e-6);
  }
}

}  // namespace
}  // namespace galileo
