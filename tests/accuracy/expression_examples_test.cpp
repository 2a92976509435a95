// The problems of examples/expressions/, written with expressions only (no plugin), against
// their published optima (each value and its source stated in the example file).
#include <gtest/gtest.h>

#include <cmath>

#include "testing/testing.hpp"

namespace galileo {
namespace {

struct Published {
  const char* example;
  double objective;
  double tolerance;  // relative, or absolute where the optimum is 0
};

const Published kPublished[] = {
    {"brachistochrone", 0.824759143157, 1e-8},      // analytic cycloid
    {"bryson_denham", 4.0, 1e-4},                   // Bryson and Ho 1975, 4 / (9 l)
    {"lqr_fixed_end", 0.510461418068826, 1e-10},    // analytic
    {"interior_point", 0.9205314415, 1e-9},         // analytic (MISER3, PSOPT)
    {"schwartz", 0.0, 1e-8},                        // PSOPT, two-phase Schwartz
    {"hypersensitive", 1.3308069049, 1e-6},         // closed form (Rao and Mease)
    {"linear_tangent_steering", 0.55457088, 1e-7},  // Betts
    {"goddard_rocket", -1.01283, 1e-4},             // COPS 3.0: max h(tf) = 1.01283
    {"free_flying_robot", 7.910154646, 1e-5},       // Betts (SOS)
    {"free_flying_robot_switching", 7.910154646, 1e-5},
    {"dido", 0.25 - M_PI / 8, 1e-10},                // analytic: a quarter circle
    {"energy_budget", 2.0, 1e-10},                   // analytic: (12 / E)^(1/3)
    {"orbit_raising", -1.525, 1e-3},                 // Bryson and Ho 1975: max r(tf) = 1.525
    {"orbit_raising_si", -1.525 * 6678137.0, 1e-3},  // the same in m, scaled
    {"spring_stiffness", M_PI* M_PI / 4, 1e-10},     // analytic: cos(sqrt(k)) = 0
    {"waypoint_parameter", 1.0 / 3.0, 1e-10},        // analytic: w* = 1/3
    {"priced_ceiling", 32.0 / 3.0, 1e-6},
    {"late_fee", 1.5 * std::cbrt(0.25), 1e-10},  // analytic: 3/2 T*^2, T* = 2^(-1/3)            //
                                                 // Bryson and Ho 1975: 4 / (9 l) + 64 l
};

class ExpressionExamples : public ::testing::TestWithParam<Published> {};

TEST_P(ExpressionExamples, ReachTheirPublishedOptima) {
  const Published& p = GetParam();
  PluginHost host;
  const ProblemFile pf = load_problem_file(
      testing::SourcePath(std::string("examples/expressions/") + p.example + ".yaml"), host);
  // Only expressions: every dynamics is the `expression` model.
  for (const Phase& ph : pf.problem.phases) EXPECT_EQ(ph.dynamics_name, "expression");
  auto backend = host.make_backend(pf.backend, pf.backend_params);
  const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  const double scale = p.objective == 0.0 ? 1.0 : std::fabs(p.objective);
  EXPECT_NEAR(r.summary.objective, p.objective, p.tolerance * scale);
}

INSTANTIATE_TEST_SUITE_P(Examples, ExpressionExamples, ::testing::ValuesIn(kPublished),
                         [](const auto& info) { return std::string(info.param.example); });

}  // namespace
}  // namespace galileo
