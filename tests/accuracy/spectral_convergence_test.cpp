// Spectral convergence of LGR on a smooth problem (the p in hp): the
// LQR with fixed end state, x' = u, x(0) = 1, x(2) = 0.5, J = 1/2 int (x^2 + u^2), whose
// solution is x = A e^t + B e^-t.
#include <gtest/gtest.h>

#include <cmath>

#include "testing/testing.hpp"

namespace galileo {
namespace {

struct Errors {
  double objective;
  double state;
};

Errors solve_with_degree(int d, PluginHost& host) {
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/lqr_fixed_end.yaml"), host);
  Phase& ph = pf.problem.phases[0];
  ph.segments = 1;
  ph.state_degree = d;
  ph.control_degree = d;
  auto backend = host.make_backend(pf.backend, pf.backend_params);
  const SolveResult r = solve_problem(pf.problem, *backend, pf.solver);
  EXPECT_EQ(r.summary.status, SolverStatus::kSuccess) << "d=" << d << ": " << r.summary.message;
  // A + B = 1, A e^2 + B e^-2 = 0.5.
  const double e2 = std::exp(2.0), em2 = std::exp(-2.0);
  const double A = (0.5 - em2) / (e2 - em2), B = 1.0 - A;
  double state_error = 0;
  const PhaseTrajectory& tr = r.dense.phases[0];
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    state_error = std::max(
        state_error, std::fabs(tr.x[i][0] - (A * std::exp(tr.t[i]) + B * std::exp(-tr.t[i]))));
  return {std::fabs(r.summary.objective - 0.510461418068826), state_error};
}

TEST(SpectralConvergence, ErrorFallsGeometricallyWithDegree) {
  PluginHost host;
  std::vector<Errors> errors;
  for (int d = 2; d <= 8; ++d) {
    errors.push_back(solve_with_degree(d, host));
    std::printf("d = %d: |J - J*| = %.3e, max |x - x*| = %.3e\n", d, errors.back().objective,
                errors.back().state);
  }
  // At least three orders of magnitude from d = 2 to d = 8 at one segment.
  EXPECT_LT(errors.back().state, 1e-3 * errors.front().state);
  EXPECT_LT(errors.back().objective, 1e-3 * errors.front().objective + 1e-12);
  // Geometric: every two degrees gain at least a factor 10 until round-off.
  for (std::size_t i = 2; i < errors.size(); ++i)
    if (errors[i - 2].state > 1e-10) EXPECT_LT(errors[i].state, 0.1 * errors[i - 2].state);
}

}  // namespace
}  // namespace galileo
