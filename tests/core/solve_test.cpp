// solve_problem's workspace: the multiplier warm start follows an MPC's phases from one
// horizon to the next.
#include "galileo/core/solve.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <regex>

#include "galileo/core/error.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

// Records the multipliers each solve starts from and answers with numbered ones: row j's
// is j + 1, variable i's bound multipliers 1000 + i and 2000 + i.
class RecordingBackend final : public NlpBackend {
 public:
  std::string name() const override { return "recording"; }
  bool validate(const SolverOptions&, std::string*) const override { return true; }
  SolverSummary solve(Nlp& nlp, const SolverOptions&, NlpSolution* solution) override {
    const int n = nlp.num_variables(), m = nlp.num_constraints();
    started.assign(m, -1.0);
    started_lower.assign(n, -1.0);
    had_start = nlp.initial_multipliers(started.data(), started_lower.data(),
                                        std::vector<double>(n).data());
    solution->x.resize(n);
    nlp.initial_point(solution->x.data());
    solution->constraint_multipliers.resize(m);
    solution->lower_bound_multipliers.resize(n);
    solution->upper_bound_multipliers.resize(n);
    for (int j = 0; j < m; ++j) solution->constraint_multipliers[j] = j + 1;
    for (int i = 0; i < n; ++i) {
      solution->lower_bound_multipliers[i] = 1000 + i;
      solution->upper_bound_multipliers[i] = 2000 + i;
    }
    SolverSummary s;
    s.backend = name();
    s.status = SolverStatus::kSuccess;
    return s;
  }
  bool had_start = false;
  std::vector<double> started, started_lower;
};

std::string horizon(const std::vector<std::string>& names) {
  std::string text = "phases:";
  for (const std::string& name : names)
    text += R"(
  - name: )" +
            name + R"(
    dynamics: double_integrator
    segments: 2
    degree: 3
    duration: 0.5
    running_cost: {type: quadratic, state_weights: [1, 1], control_weights: [1]}
    path_constraints: [{type: linear, state: [[1, 0]], lower: [-2], upper: [2]}]
)";
  return text;
}

// A row's name without its time and where its term was declared.
std::string timeless(const std::string& name) {
  return std::regex_replace(name, std::regex(R"( \(t = [^)]*\)| at [^']*)"), "");
}

// Checks that each row of `now` started from the multiplier of the row of the same name
// in `earlier` (RecordingBackend numbers row k's k + 1) when it is a row of `phase` other
// than its linkage, else from zero; returns how many were carried.
int expect_rows_carried(const LgrTranscription& now, const LgrTranscription& earlier,
                        const std::string& phase, const RecordingBackend& backend) {
  int carried = 0;
  for (int j = 0; j < now.num_constraints(); ++j) {
    const std::string name = timeless(now.constraint_name(j));
    double expected = 0.0;
    if (name.rfind("phase '" + phase + "'", 0) == 0 && name.find("linkage") == std::string::npos)
      for (int k = 0; k < earlier.num_constraints(); ++k)
        if (timeless(earlier.constraint_name(k)) == name) expected = k + 1;
    EXPECT_EQ(backend.started[j], expected) << now.constraint_name(j);
    carried += expected > 0;
  }
  return carried;
}

// At a phase switch row j of the next NLP is not row j of the last: each row starts from the
// last multiplier of the row of the same phase, segment, point and term, and the appended
// phase's rows from zero.
TEST(SolveWorkspace, CarriesMultipliersToTheRowsOfTheSamePhasesAfterAShift) {
  PluginHost host;
  const ProblemFile first = testing::LoadProblem(horizon({"p1", "p2"}), host);
  const ProblemFile next = testing::LoadProblem(horizon({"p2", "p3"}), host);
  RecordingBackend backend;
  SolveWorkspace ws;
  ws.warm_multipliers = true;
  solve_problem(first.problem, backend, first.solver, 2, &ws);
  EXPECT_FALSE(backend.had_start);
  const LgrTranscription earlier(first.problem);
  solve_problem(next.problem, backend, next.solver, 2, &ws);
  ASSERT_TRUE(backend.had_start);
  const LgrTranscription& now = *ws.transcription;
  // p2's 6 collocation points: 2 defects, 1 path constraint each.
  EXPECT_EQ(expect_rows_carried(now, earlier, "p2", backend), 6 * 3);
  for (int i = 0; i < now.num_variables(); ++i) {
    const std::string name = now.variable_name(i);
    double expected = 0.0;
    if (name.rfind("phase 'p2'", 0) == 0)
      for (int k = 0; k < earlier.num_variables(); ++k)
        if (earlier.variable_name(k) == name) expected = 1000 + k;
    EXPECT_EQ(backend.started_lower[i], expected) << name;
  }
}

// An MPC's third cycle of one shape is bound into the first one's transcription
// (LgrTranscription::rebind): no new one is made, the result is a solve without a
// workspace's, and the multipliers still come from the second cycle's rows of each phase.
TEST(SolveWorkspace, BindsTheThirdProblemOfAShapeIntoTheFirstOnesTranscription) {
  PluginHost host;
  const ProblemFile first = testing::LoadProblem(horizon({"p1", "p2"}), host);
  const ProblemFile second = testing::LoadProblem(horizon({"p2", "p3"}), host);
  const ProblemFile third =
      testing::LoadProblem(testing::Replaced(horizon({"p3", "p4"}), "duration: 0.5",
                                             "duration: 0.4\n    initial_state: [0.3, -0.1]"),
                           host);
  RecordingBackend backend;
  SolveWorkspace ws;
  ws.warm_multipliers = true;
  solve_problem(first.problem, backend, first.solver, 2, &ws);
  const LgrTranscription* made_first = ws.transcription.get();
  solve_problem(second.problem, backend, second.solver, 2, &ws);
  const LgrTranscription* made_second = ws.transcription.get();
  EXPECT_NE(made_second, made_first);
  ASSERT_EQ(ws.spares.size(), 1u);
  EXPECT_EQ(ws.spares.front().transcription.get(), made_first);
  const SolveResult r = solve_problem(third.problem, backend, third.solver, 2, &ws);
  ASSERT_EQ(ws.transcription.get(), made_first) << "the third problem was transcribed anew";
  ASSERT_EQ(ws.spares.size(), 1u) << "one spare per structure";
  EXPECT_EQ(ws.spares.front().transcription.get(), made_second);

  RecordingBackend alone_backend;
  const SolveResult alone = solve_problem(third.problem, alone_backend, third.solver, 2);
  ASSERT_EQ(r.dense.phases.size(), alone.dense.phases.size());
  for (std::size_t p = 0; p < r.dense.phases.size(); ++p) {
    EXPECT_EQ(r.dense.phases[p].t, alone.dense.phases[p].t);
    EXPECT_EQ(r.dense.phases[p].x, alone.dense.phases[p].x);
    EXPECT_EQ(r.dense.phases[p].u, alone.dense.phases[p].u);
  }
  EXPECT_EQ(r.dense.phases[0].x.front()[0], 0.3);

  const LgrTranscription earlier(second.problem);
  EXPECT_EQ(expect_rows_carried(*ws.transcription, earlier, "p3", backend), 6 * 3);
}

// Without warm_multipliers nothing is carried; after a preparation the multipliers belong
// to the replaced transcription and are dropped.
TEST(SolveWorkspace, StartsColdWithoutWarmMultipliersAndAfterAPreparation) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(horizon({"p1", "p2"}), host);
  RecordingBackend backend;
  SolveWorkspace cold;
  solve_problem(pf.problem, backend, pf.solver, 2, &cold);
  solve_problem(pf.problem, backend, pf.solver, 2, &cold);
  EXPECT_FALSE(backend.had_start);

  SolveWorkspace ws;
  ws.warm_multipliers = true;
  solve_problem(pf.problem, backend, pf.solver, 2, &ws);
  std::string why;
  EXPECT_FALSE(prepare_problem(pf.problem, backend, pf.solver, &ws, &why));  // no split
  EXPECT_TRUE(ws.last.constraint_multipliers.empty());
  solve_problem(pf.problem, backend, pf.solver, 2, &ws);
  EXPECT_FALSE(backend.had_start);
  solve_problem(pf.problem, backend, pf.solver, 2, &ws);
  EXPECT_TRUE(backend.had_start);
}

TEST(SolveProblem, AnInterruptDuringTheTranscriptionStopsItBeforeTheBackendRuns) {
  PluginHost host;
  const ProblemFile pf =
      load_problem_file(testing::SourcePath("examples/brachistochrone.yaml"), host);
  auto backend = host.make_backend("ipopt", Config::map());
  std::atomic<bool> stop{true};
  SolverOptions o = pf.solver;
  o.interrupt = &stop;
  const SolveResult r = solve_problem(pf.problem, *backend, o);
  EXPECT_EQ(r.summary.status, SolverStatus::kInterrupted);
  EXPECT_EQ(r.summary.message, "interrupted while the problem was transcribed");
  EXPECT_EQ(r.summary.iterations, 0);
  EXPECT_TRUE(r.trajectory.phases.empty());
  ASSERT_EQ(r.durations.size(), 1u);  // what summary.json lists per phase
  stop = false;
  EXPECT_TRUE(solve_problem(pf.problem, *backend, o).summary.converged());
}

}  // namespace
}  // namespace galileo
