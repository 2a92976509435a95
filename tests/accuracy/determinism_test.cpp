// The same input gives bit-identical results: each offline example without legs solved
// twice with its own backend and with ocp_sqp, and one legged example, compared bit for bit
// (the solution vector, the objective and the multipliers).
#include <gtest/gtest.h>

#include <cstring>

#include "testing/testing.hpp"

namespace galileo {
namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void expect_repeatable(const std::string& example, const std::string& backend_name) {
  SCOPED_TRACE(example + " with " + backend_name);
  PluginHost host;
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/" + example + ".yaml"), host);
  auto backend = host.make_backend(backend_name.empty() ? pf.backend : backend_name, Config::map());
  const SolveResult a = solve_problem(pf.problem, *backend, pf.solver);
  const SolveResult b = solve_problem(pf.problem, *backend, pf.solver);
  ASSERT_TRUE(a.summary.converged()) << a.summary.message;
  EXPECT_EQ(a.summary.iterations, b.summary.iterations);
  EXPECT_TRUE(same_bits({a.summary.objective}, {b.summary.objective}));
  EXPECT_TRUE(same_bits(a.solution.x, b.solution.x)) << "the solutions differ";
  EXPECT_TRUE(same_bits(a.solution.constraint_multipliers, b.solution.constraint_multipliers));
}

TEST(Determinism, TheClassicExamplesRepeatBitForBit) {
  for (const char* e : {"brachistochrone", "bryson_denham", "van_der_pol", "hypersensitive",
                        "lqr_fixed_end", "interior_point", "two_phase_jump", "attitude_slew",
                        "free_flyer_drift", "torque_free_body"}) {
    expect_repeatable(e, "");
    expect_repeatable(e, "ocp_sqp");
  }
}

TEST(Determinism, ALeggedExampleRepeatsBitForBit) {
  PluginHost host;
  if (!host.has(PluginKind::kDynamics, "single_rigid_body"))
    GTEST_SKIP() << "the legged dynamics are not built here (no MuJoCo)";
  expect_repeatable("go1_trot_forward_srb", "ocp_sqp");
}

}  // namespace
}  // namespace galileo
