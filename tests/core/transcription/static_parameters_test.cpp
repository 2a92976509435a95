// Static parameters: their variables and names in the NLP, derivatives through every kind of
// term that reads them against differences, the examples' analytic optima on every backend,
// their outputs and warm starts, and the file errors that name them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "galileo/core/output.hpp"
#include "galileo/core/transcription.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;

// Two phases in which the parameters a and b reach every term kind: the dynamics, a running
// cost, path constraints (also at the start), an integral constraint, a terminal cost, a jump
// map and a boundary constraint; the second phase's duration is free.
const char* const kEverywhere = R"yaml(
parameters:
  a: {lower: 0.1, upper: 5, guess: 1.3}
  b: {guess: -0.4}
phases:
  - name: one
    dynamics: &model
      type: expression
      states: [x, v]
      controls: [u]
      rates: {x: v, v: "a * u - b * sin(x)"}
    segments: 2
    degree: 3
    duration: 1.0
    initial_state: [0.0, 0.0]
    guess: {state: [[0.0, 0.1], [0.5, 0.3]], control: [[0.2], [0.4]]}
    running_cost: {type: expression, expression: "a * u^2 + b^2 * x^2"}
    path_constraints:
      - {type: expression, expression: "u * b + a * v", upper: 10, at_start: true}
    integral_constraints:
      - {type: expression, expression: "a * x^2", upper: 10}
    jump: {type: expression, map: {x: "x + a * b", v: "v * a"}}
  - name: two
    dynamics: *model
    segments: 2
    degree: 3
    duration: {lower: 0.5, upper: 2, guess: 1.2}
    guess: {state: [[0.4, 0.3], [1.0, 0.0]], control: [[0.3], [-0.2]]}
    running_cost: {type: expression, expression: "u^2 * exp(b)"}
    terminal_cost: {type: expression, expression: "a * duration + b * x^2 + a * b * v"}
boundary:
  - type: expression
    points: [{phase: one, at: start}, {phase: two, at: end}]
    expression: "a * p2.x - b - p1.v"
)yaml";

TEST(StaticParameters, AreTheLastVariablesWithTheirBoundsGuessAndName) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(kEverywhere, host);
  ASSERT_EQ(pf.problem.parameters.size(), 2u);
  EXPECT_EQ(pf.problem.parameters[0].name, "a");  // in the file's order
  EXPECT_EQ(pf.problem.parameters[1].name, "b");
  LgrTranscription nlp(pf.problem);
  const int n = nlp.num_variables();
  EXPECT_EQ(nlp.counts().parameter_variables, 2);
  std::vector<double> x(n), xl(n), xu(n), gl(nlp.num_constraints()), gu(gl.size());
  nlp.initial_point(x.data());
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  EXPECT_EQ(x[n - 2], 1.3);
  EXPECT_EQ(x[n - 1], -0.4);
  EXPECT_EQ(xl[n - 2], 0.1);
  EXPECT_EQ(xu[n - 2], 5.0);
  EXPECT_EQ(xl[n - 1], -kInfinity);
  EXPECT_EQ(nlp.variable_name(n - 1), "parameter 'b'");
  EXPECT_EQ(nlp.parameters(x.data()), (std::vector<double>{1.3, -0.4}));
  EXPECT_EQ(nlp.collocation_trajectory(x.data()).parameters, (std::vector<double>{1.3, -0.4}));
  // Each parameter is a scaling group of its own.
  const LgrTranscription::ScalingGroups g = nlp.scaling_groups();
  EXPECT_NE(g.variables[n - 1], g.variables[n - 2]);
  for (int i = 0; i < n - 2; ++i) {
    EXPECT_NE(g.variables[i], g.variables[n - 1]);
    EXPECT_NE(g.variables[i], g.variables[n - 2]);
  }
  // They couple every stage.
  StageStructure st;
  std::string why;
  EXPECT_FALSE(nlp.stage_structure(&st, &why));
  EXPECT_TRUE(testing::contains(why, "static parameters")) << why;
}

TEST(StaticParameters, TermsSeeTheirValues) {
  // A change of a alone changes the value of every row that reads it: a row that did not
  // see the parameter (a buffer it was not copied into) would stay as it was.
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(kEverywhere, host);
  LgrTranscription nlp(pf.problem);
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::vector<double> x(n), g0(m), g1(m);
  nlp.initial_point(x.data());
  double f0 = 0, f1 = 0;
  ASSERT_TRUE(nlp.constraints(x.data(), g0.data()));
  ASSERT_TRUE(nlp.objective(x.data(), &f0));
  x[n - 2] += 0.25;
  ASSERT_TRUE(nlp.constraints(x.data(), g1.data()));
  ASSERT_TRUE(nlp.objective(x.data(), &f1));
  EXPECT_NE(f0, f1);
  for (const char* part : {"dynamics", "path constraint", "integral constraint", "jump/linkage",
                           "boundary constraint"}) {
    bool changed = false;
    for (int j = 0; j < m; ++j)
      if (testing::contains(nlp.constraint_name(j), part)) changed = changed || g0[j] != g1[j];
    EXPECT_TRUE(changed) << part;
  }
}

TEST(StaticParameters, DerivativesMatchDifferencesForBothStrategies) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(kEverywhere, host);
  testing::ExpectTranscriptionDerivatives(pf.problem, 1e-6);
}

struct Example {
  const char* file;
  const char* parameter;
  double value;      // analytic
  double tolerance;  // absolute, on the parameter
};

const Example kExamples[] = {
    {"spring_stiffness", "k", M_PI* M_PI / 4, 1e-9},  // cos(sqrt(k)) = 0
    {"waypoint_parameter", "w", 1.0 / 3.0, 1e-9},     // J(w) = w^2 + (w - 1)^2 / 2
    {"priced_ceiling", "l", 1.0 / 12.0, 1e-5},        // 4 / (9 l) + 64 l, a boundary arc
};

TEST(StaticParameters, EveryBackendFindsTheExamplesParameters) {
  PluginHost host;
  for (const Example& e : kExamples) {
    for (const std::string& name : host.available(PluginKind::kBackend)) {
      const ProblemFile pf = load_problem_file(
          testing::SourcePath(std::string("examples/expressions/") + e.file + ".yaml"), host);
      auto backend = host.make_backend(name, Config::map());
      const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
      ASSERT_TRUE(r.summary.converged()) << e.file << ", " << name << ": " << r.summary.message;
      ASSERT_EQ(r.trajectory.parameters.size(), 1u);
      EXPECT_EQ(pf.problem.parameters[0].name, e.parameter);
      EXPECT_NEAR(r.trajectory.parameters[0], e.value, e.tolerance) << e.file << ", " << name;
      EXPECT_EQ(r.dense.parameters, r.trajectory.parameters);
    }
  }
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("galileo_params_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(StaticParameters, AreWrittenAndStartTheNextRun) {
  PluginHost host;
  ProblemFile pf =
      load_problem_file(testing::SourcePath("examples/expressions/waypoint_parameter.yaml"), host);
  auto backend = host.make_backend("ipopt", Config::map());
  const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  const fs::path dir = fresh_dir("run");
  {
    OutputFolder out(dir.string());
    write_solve_outputs(out, r, pf.problem);
    out.commit();
  }
  std::ifstream csv(dir / "parameters.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_EQ(header, "name,value");
  EXPECT_EQ(row.rfind("w,0.33333333", 0), 0u) << row;
  std::ifstream summary(dir / "summary.json");
  const std::string json((std::istreambuf_iterator<char>(summary)), {});
  EXPECT_TRUE(testing::contains(json, "\"parameters\": {\n    \"w\": 0.33333333")) << json;

  // The next run starts from the solution's parameter, and from a clamped one when its
  // bounds exclude it.
  ProblemFile next =
      load_problem_file(testing::SourcePath("examples/expressions/waypoint_parameter.yaml"), host);
  guess_from_run(next.problem, dir.string());
  EXPECT_NEAR(next.problem.parameters[0].guess, 1.0 / 3.0, 1e-9);
  next.problem.parameters[0].upper = 0.2;
  guess_from_run(next.problem, dir.string());
  EXPECT_EQ(next.problem.parameters[0].guess, 0.2);

  // A damaged table is refused at its line.
  std::ofstream(dir / "parameters.csv") << "name,value\nw,abc\n";
  try {
    guess_from_run(next.problem, dir.string());
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_TRUE(testing::contains(e.what(), "parameters.csv' line 2")) << e.what();
  }
  fs::remove_all(dir);
}

TEST(StaticParameters, AGuessFromATrajectoryCarriesThem) {
  // What mesh refinement passes on from one pass to the next.
  PluginHost host;
  ProblemFile pf = testing::LoadProblem(kEverywhere, host);
  LgrTranscription nlp(pf.problem);
  std::vector<double> x(nlp.num_variables());
  nlp.initial_point(x.data());
  x[x.size() - 2] = 2.5;
  x[x.size() - 1] = 0.75;
  guess_from_trajectory(pf.problem, nlp.dense_trajectory(x.data(), 4));
  EXPECT_EQ(pf.problem.parameters[0].guess, 2.5);
  EXPECT_EQ(pf.problem.parameters[1].guess, 0.75);
}

TEST(StaticParameters, ARebindKeepsTheLayoutOnlyForTheSameParameters) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(kEverywhere, host);
  LgrTranscription nlp(pf.problem);
  Problem moved = pf.problem;
  moved.parameters[0].guess = 2.0;
  ASSERT_TRUE(nlp.rebind(moved));
  std::vector<double> x(nlp.num_variables());
  nlp.initial_point(x.data());
  EXPECT_EQ(x[x.size() - 2], 2.0);
  Problem fewer = pf.problem;
  fewer.parameters.pop_back();
  EXPECT_FALSE(nlp.rebind(fewer));
}

std::string load_error(const std::string& yaml) {
  PluginHost host;
  try {
    testing::LoadProblem(yaml, host);
  } catch (const Error& e) {
    return e.what();
  }
  return "accepted";
}

TEST(StaticParameters, BadDeclarationsAreFileErrorsAtTheirKeys) {
  const std::string base = kEverywhere;
  const struct {
    const char* from;
    const char* to;
    const char* message;
  } cases[] = {
      {"a: {lower: 0.1, upper: 5, guess: 1.3}", "a: {lower: 0.1, upper: 5, guess: 7}",
       "the parameter's guess must be finite and within [lower, upper]"},
      {"a: {lower: 0.1, upper: 5, guess: 1.3}", "a: {lower: 6, upper: 5}",
       "parameter bounds must satisfy lower <= upper"},
      {"a: {lower: 0.1, upper: 5, guess: 1.3}", "a: {lowr: 0.1}", "unknown key 'lowr'"},
      {"a: {lower: 0.1, upper: 5, guess: 1.3}", "t: 1.0", "'t' cannot name a parameter"},
      {"a: {lower: 0.1, upper: 5, guess: 1.3}", "a: [1, 2]", "a parameter is a map"},
      {"parameters:\n", "parameters: [a, b]\nunused:\n", "parameters must be a map"},
      // Expressions name states, controls and parameters alike.
      {"b: {guess: -0.4}", "b: {guess: -0.4}\n  x: 1.0",
       "phases[0].dynamics.states: 'x' names a static parameter too"},
      {"points: [{phase: one, at: start}, {phase: two, at: end}]\n    expression: \"a * p2.x - b - "
       "p1.v\"",
       "points: []\n    expression: a - b", "has no event points"},
  };
  for (const auto& c : cases) {
    const std::string m = load_error(testing::Replaced(base, c.from, c.to));
    EXPECT_TRUE(testing::contains(m, c.message)) << c.to << ": " << m;
  }
  // A plugin model's names count too.
  const std::string plugin = load_error(R"(
parameters: {v: 1.0}
phases:
  - dynamics: {type: brachistochrone}
    terminal_cost: {type: duration}
)");
  EXPECT_TRUE(testing::contains(plugin,
                                "test.yaml:2:17: parameters.v: parameter 'v' has the name "
                                "of a state or control of phase 'phase0'"))
      << plugin;
  // The place is the parameter's own key.
  const std::string m = load_error(testing::Replaced(base, "b: {guess: -0.4}", "b: {guess: .nan}"));
  EXPECT_TRUE(testing::contains(m, "test.yaml:4:14: parameters.b.guess: expected a finite number"))
      << m;
}

}  // namespace
}  // namespace galileo
