// Time-varying terms where durations are free: t is a function of the durations, so the
// derivatives of every time-varying term follow them. Checked against differences for both
// strategies, against closed-form optima on every backend, and the refusal of a plugin term
// that does not read t as the transcription's scalar.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "galileo/core/transcription.hpp"
#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

// Two free durations; the second phase's time depends on both. Time enters the dynamics, a
// running cost, its least-squares residuals, a path constraint (also at the phase start) and
// an integral constraint.
const char* const kTimed = R"yaml(
parameters:
  a: {guess: 0.7}
phases:
  - name: one
    dynamics: &model
      type: expression
      states: [x, v]
      controls: [u]
      rates: {x: v, v: "u + sin(t) * x - a * t^2"}
    segments: 2
    degree: 3
    duration: {lower: 0.2, upper: 3, guess: 0.9}
    initial_state: [0.0, 0.0]
    guess: {state: [[0.0, 0.1], [0.5, 0.3]], control: [[0.2], [0.4]]}
    running_cost: {type: expression, residuals: ["t * u", "exp(0.3 * t) * x"]}
    path_constraints:
      - {type: expression, expression: "u * t + v", upper: 10, at_start: true}
    integral_constraints:
      - {type: expression, expression: "x^2 * t", upper: 10}
  - name: two
    dynamics: *model
    segments: 2
    degree: 3
    duration: {lower: 0.5, upper: 2, guess: 1.2}
    guess: {state: [[0.4, 0.3], [1.0, 0.0]], control: [[0.3], [-0.2]]}
    running_cost: {type: expression, expression: "u^2 * cos(t) + t^3 * x"}
    path_constraints:
      - {type: expression, expression: "x - t", upper: 10, at_start: true}
    terminal_cost: {type: expression, expression: "duration^2"}
)yaml";

TEST(FreeTime, DerivativesFollowTheDurationsForBothStrategies) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(kTimed, host);
  testing::ExpectTranscriptionDerivatives(pf.problem, 1e-6);
}

TEST(FreeTime, ResidualJacobianFollowsTheDurations) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(kTimed, host);
  LgrTranscription nlp(pf.problem);
  const int n = nlp.num_variables(), k = nlp.num_residuals();
  ASSERT_GT(k, 0);
  std::vector<double> x(n), r(k), rp(k), rm(k), J(nlp.residual_jacobian_nonzeros());
  std::vector<int> rows(J.size()), cols(J.size());
  nlp.initial_point(x.data());
  nlp.residual_jacobian_structure(rows.data(), cols.data());
  ASSERT_TRUE(nlp.residual_jacobian(x.data(), J.data()));
  // Both durations' columns, by central differences.
  const std::vector<double> T = nlp.durations(x.data());
  for (int v = 0; v < n; ++v) {
    const std::string name = nlp.variable_name(v);
    if (!testing::contains(name, "duration")) continue;
    const double h = 1e-6;
    std::vector<double> y = x;
    y[v] += h;
    ASSERT_TRUE(nlp.residuals(y.data(), rp.data()));
    y[v] -= 2 * h;
    ASSERT_TRUE(nlp.residuals(y.data(), rm.data()));
    std::vector<double> column(k, 0.0);
    for (std::size_t e = 0; e < J.size(); ++e)
      if (cols[e] == v) column[rows[e]] += J[e];
    double largest = 0;
    for (int i = 0; i < k; ++i) {
      const double fd = (rp[i] - rm[i]) / (2 * h);
      EXPECT_NEAR(column[i], fd, 1e-7) << name << ", residual " << i;
      largest = std::max(largest, std::fabs(fd));
    }
    if (testing::contains(name, "'one'"))  // the residuals' phase
      EXPECT_GT(largest, 1e-3) << name << ": the residuals should depend on it";
  }
}

struct Optimum {
  const char* name;
  std::string yaml;
  double objective;  // analytic
  double first_duration;
};

// x' = u from 0 to 1 in a free T at the cost int (u^2 / 2 + t): J(T) = 1 / (2 T) + T^2 / 2,
// T* = 2^(-1/3), J* = 3/2 T*^2 (examples/expressions/late_fee.yaml). Then a fixed phase
// after the free one, whose cost int t over [T1, T1 + 1] = T1 + 1/2 depends on the earlier
// duration only: J(T1) = 1 / (2 T1) + T1 + 1/2, T1* = 1 / sqrt 2, J* = sqrt 2 + 1/2.
std::vector<Optimum> optima() {
  const double T = std::cbrt(0.5);
  const std::string two_phases = R"yaml(
solver: {tolerance: 1.0e-12, constraint_tolerance: 1.0e-12}
phases:
  - name: move
    dynamics: &line {type: expression, states: [x], controls: [u], rates: {x: u}}
    segments: 1
    degree: 3
    duration: {lower: 0.1, upper: 5, guess: 2}
    initial_state: [0.0]
    final_state: [1.0]
    running_cost: {type: expression, expression: "u^2 / 2"}
  - name: wait
    dynamics: *line
    segments: 2
    degree: 3
    duration: 1.0
    final_state: [1.0]
    running_cost: {type: expression, expression: "u^2 / 2 + t"}
)yaml";
  return {{"late_fee", testing::ReadFile(testing::SourcePath("examples/expressions/late_fee.yaml")),
           1.5 * T * T, T},
          {"a_fee_after_a_free_phase", two_phases, std::sqrt(2.0) + 0.5, 1 / std::sqrt(2.0)}};
}

TEST(FreeTime, EveryBackendReachesTheClosedFormOptima) {
  PluginHost host;
  for (const Optimum& o : optima()) {
    for (const std::string& name : host.available(PluginKind::kBackend)) {
      const ProblemFile pf = testing::LoadProblem(o.yaml, host);
      auto backend = host.make_backend(name, Config::map());
      const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
      ASSERT_TRUE(r.summary.converged()) << o.name << ", " << name << ": " << r.summary.message;
      EXPECT_NEAR(r.summary.objective, o.objective, 1e-9) << o.name << ", " << name;
      // At a smooth optimum J - J* ~ (T - T*)^2: the duration is only as accurate as the
      // square root of the objective's tolerance.
      EXPECT_NEAR(r.durations[0], o.first_duration, 1e-6) << o.name << ", " << name;
    }
  }
}

// Three phases x' = u (0 -> 1 -> 2, then resting), the first two of free duration, tied by a
// boundary constraint on the points' phase durations, T1 = 4 T3 T2 with T3 = 1/2 fixed: with
// the fee T1 + T2, J = 1 / (2 T1) + 1 / (2 T2) + T1 + T2 = 3 / (4 T2) + 3 T2, least at
// T2* = 1/2 (T1* = 1) with J* = 3.
const char* const kTiedDurations = R"yaml(
solver: {tolerance: 1.0e-12, constraint_tolerance: 1.0e-12}
phases:
  - name: one
    dynamics: &line {type: expression, states: [x], controls: [u], rates: {x: u}}
    segments: 1
    degree: 2
    duration: {lower: 0.1, upper: 5, guess: 2}
    initial_state: [0.0]
    final_state: [1.0]
    running_cost: &effort {type: expression, expression: "u^2 / 2"}
    terminal_cost: &fee {type: expression, expression: duration}
  - name: two
    dynamics: *line
    segments: 1
    degree: 2
    duration: {lower: 0.1, upper: 5, guess: 1.5}
    final_state: [2.0]
    running_cost: *effort
    terminal_cost: *fee
  - name: three
    dynamics: *line
    segments: 1
    degree: 2
    duration: 0.5
    running_cost: *effort
boundary:
  - type: expression
    points: [{phase: one, at: end}, {phase: two, at: start}, {phase: three, at: end}]
    expression: "p1.duration - 4 * p3.duration * p2.duration"
)yaml";

TEST(FreeTime, BoundaryConstraintsSeeTheirPointsDurations) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(kTiedDurations, host);
  testing::ExpectTranscriptionDerivatives(pf.problem, 1e-6,
                                          [](LgrTranscription& nlp, const std::vector<double>& x) {
                                            std::vector<double> g(nlp.num_constraints());
                                            ASSERT_TRUE(nlp.constraints(x.data(), g.data()));
                                            const std::vector<double> T = nlp.durations(x.data());
                                            EXPECT_NEAR(g.back(), T[0] - 2 * T[1], 1e-14);
                                          });
  for (const std::string& name : host.available(PluginKind::kBackend)) {
    auto backend = host.make_backend(name, Config::map());
    const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
    ASSERT_TRUE(r.summary.converged()) << name << ": " << r.summary.message;
    EXPECT_NEAR(r.summary.objective, 3.0, 1e-9) << name;
    EXPECT_NEAR(r.durations[0], 1.0, 1e-6) << name;
    EXPECT_NEAR(r.durations[1], 0.5, 1e-6) << name;
  }
}

// A plugin term that reads t only from its double argument cannot be differentiated in the
// durations: refused, naming it.
struct ClockCost : RunningCostT<ClockCost> {
  bool time_varying() const override { return true; }
  template <class T>
  T eval(double t, const T*, const T* u) const {
    return t * u[0] * u[0];
  }
};

TEST(FreeTime, APluginTermThatDoesNotReadTheActiveTimeIsRefused) {
  PluginHost host;
  ProblemFile pf = testing::LoadProblem(optima()[0].yaml, host);
  pf.problem.phases[0].running_costs.push_back({"clock", std::make_shared<ClockCost>()});
  try {
    LgrTranscription nlp(pf.problem);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(testing::contains(e.what(),
                                  "phase 'move': running cost 'clock' is time-varying but not "
                                  "differentiable in t"))
        << e.what();
  }
}

}  // namespace
}  // namespace galileo
