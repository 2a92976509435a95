// The bundled examples against analytic optima (each value and its source
// stated in the example file).
#include <gtest/gtest.h>

#include <cmath>

#include "testing/testing.hpp"

namespace galileo {
namespace {

SolveResult solve_example(const std::string& name, PluginHost& host,
                          void (*tweak)(ProblemFile&) = nullptr) {
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/" + name + ".yaml"), host);
  if (tweak) tweak(pf);
  auto backend = host.make_backend(pf.backend, pf.backend_params);
  return solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
}

TEST(Accuracy, BrachistochroneMatchesTheCycloid) {
  PluginHost host;
  const SolveResult r = solve_example("brachistochrone", host);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  const double tf_star = 0.824759143157;  // analytic, g = 9.8
  EXPECT_NEAR(r.durations[0], tf_star, 1e-8 * tf_star);
  EXPECT_NEAR(r.summary.objective, tf_star, 1e-8 * tf_star);
  // The end point is reached.
  const auto& last = r.trajectory.phases[0].x.back();
  EXPECT_NEAR(last[0], 2.0, 1e-9);
  EXPECT_NEAR(last[1], 2.0, 1e-9);
  // On the cycloid x = r (phi - sin phi), y = r (1 - cos phi) the path angle from the
  // vertical is theta = phi / 2, and phi grows linearly in time to phi_f = 2.412011143914.
  const double phi_f = 2.412011143914;
  const PhaseTrajectory& ph = r.trajectory.phases[0];
  for (std::size_t i = 0; i < ph.t.size(); ++i)
    EXPECT_NEAR(ph.u[i][0], 0.5 * phi_f * ph.t[i] / tf_star, 1e-6) << "t = " << ph.t[i];
}

}  // namespace
}  // namespace galileo

namespace galileo {
namespace {

TEST(Accuracy, BrysonDenhamReachesFourOverNineL) {
  PluginHost host;
  // Knots at the boundary-arc corners t = 1/3, 2/3 (9 segments): the arcs are polynomials.
  const SolveResult aligned = solve_example("bryson_denham", host);
  ASSERT_EQ(aligned.summary.status, SolverStatus::kSuccess) << aligned.summary.message;
  EXPECT_NEAR(aligned.summary.objective, 4.0, 1e-6 * 4.0);
  // A mesh blind to the corners still gets there with segments, not degree alone.
  const SolveResult blind = solve_example("bryson_denham", host, [](ProblemFile& pf) {
    pf.problem.phases[0].segments = 20;
    pf.problem.phases[0].state_degree = 3;
    pf.problem.phases[0].control_degree = 3;
  });
  ASSERT_EQ(blind.summary.status, SolverStatus::kSuccess) << blind.summary.message;
  EXPECT_NEAR(blind.summary.objective, 4.0, 1e-4 * 4.0);
  // The state constraint holds at every collocation point.
  for (const auto& x : aligned.trajectory.phases[0].x) EXPECT_LE(x[0], 1.0 / 9 + 1e-7);
}

TEST(Accuracy, TwoPhaseJumpWithFreeDuration) {
  PluginHost host;
  const SolveResult r = solve_example("two_phase_jump", host);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  EXPECT_NEAR(r.summary.objective, 1.75, 1e-9);
  EXPECT_NEAR(r.durations[0], 0.75, 1e-8);
  EXPECT_NEAR(r.durations[1], 1.0, 1e-15);
  // x(T1-) = 3/4 and, through the jump x+ = 2 x-, x(T1+) = 3/2.
  EXPECT_NEAR(r.trajectory.phases[0].x.back()[0], 0.75, 1e-8);
  EXPECT_NEAR(r.trajectory.phases[1].x.front()[0], 1.5, 1e-8);
  EXPECT_NEAR(r.trajectory.phases[1].t.front(), 0.75, 1e-8);
  EXPECT_NEAR(r.trajectory.phases[1].x.back()[0], 2.0, 1e-10);
}

TEST(Accuracy, TwoPhaseInteriorPointProblem) {
  PluginHost host;
  const SolveResult r = solve_example("interior_point", host);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  EXPECT_NEAR(r.summary.objective, 0.9205314415, 1e-9);
  EXPECT_NEAR(r.trajectory.phases[1].x.front()[0], 0.9, 1e-12);
}

TEST(Accuracy, HypersensitiveWithShortSegmentsAtTheEnds) {
  PluginHost host;
  const SolveResult r = solve_example("hypersensitive", host);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  EXPECT_NEAR(r.summary.objective, 1.3308069049, 1e-6 * 1.3308069049);
}

TEST(Accuracy, VanDerPolAgreesAcrossMeshes) {
  // No closed form: two independent discretizations must agree.
  PluginHost host;
  const SolveResult coarse = solve_example("van_der_pol", host);
  const SolveResult fine = solve_example("van_der_pol", host, [](ProblemFile& pf) {
    pf.problem.phases[0].segments = 20;
    pf.problem.phases[0].state_degree = 7;
    pf.problem.phases[0].control_degree = 7;
  });
  ASSERT_EQ(coarse.summary.status, SolverStatus::kSuccess) << coarse.summary.message;
  ASSERT_EQ(fine.summary.status, SolverStatus::kSuccess) << fine.summary.message;
  EXPECT_NEAR(coarse.summary.objective, fine.summary.objective, 1e-5 * fine.summary.objective);
  for (const auto& u : fine.trajectory.phases[0].u) {
    EXPECT_LE(u[0], 1.0 + 1e-8);
    EXPECT_GE(u[0], -1.0 - 1e-8);
  }
}

}  // namespace
}  // namespace galileo
