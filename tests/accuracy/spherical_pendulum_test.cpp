// The s2 manifold, which is not a Lie group: the spherical pendulum swing of
// examples/spherical_pendulum.yaml has one optimum whatever the phase's reference (the chart
// of its tangent deviations), the `normalized` formulation agrees, and its controls, fed to
// an RK4 integration of the pendulum's ambient ODE (written here, without s2), reproduce its
// trajectory.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "testing/testing.hpp"

namespace galileo {
namespace {

constexpr double kLength = 0.5, kG = 9.81;
constexpr int kSamples = 80;  // dense samples per segment

struct Solved {
  ProblemFile pf;
  SolveResult result;
};

Solved solve_with(const std::vector<double>& reference, TangentOde form) {
  PluginHost host;
  Solved s{load_problem_file(testing::SourcePath("examples/spherical_pendulum.yaml"), host), {}};
  Phase& ph = s.pf.problem.phases.at(0);
  if (!reference.empty()) ph.reference = reference;
  ph.tangent_ode = form;
  auto backend = host.make_backend(s.pf.backend, s.pf.backend_params);
  s.result = solve_problem(s.pf.problem, *backend, s.pf.solver, kSamples);
  return s;
}

double unit_norm_error(const Trajectory& t) {
  double worst = 0;
  for (const auto& x : t.phases.at(0).x)
    worst = std::max(worst, std::fabs(std::hypot(x[0], x[1], x[2]) - 1));
  return worst;
}

using State = std::array<double, 6>;

// n' = v, v' = P(n) (g_vec + u) / l - |v|^2 n, P(n) = I - n n^T.
State rate(const State& x, const std::vector<double>& u) {
  const double a[3] = {u[0] / kLength, u[1] / kLength, (u[2] - kG) / kLength};
  const double an = a[0] * x[0] + a[1] * x[1] + a[2] * x[2];
  const double vv = x[3] * x[3] + x[4] * x[4] + x[5] * x[5];
  State d;
  for (int i = 0; i < 3; ++i) {
    d[i] = x[3 + i];
    d[3 + i] = a[i] - (an + vv) * x[i];
  }
  return d;
}

// Largest |x_RK4 - x_solution| at the samples, integrating from the solution's start with
// its dense controls (RK4 steps over two samples, the middle one at the half step).
double resimulation_error(const PhaseTrajectory& tr) {
  State x;
  std::copy(tr.x[0].begin(), tr.x[0].end(), x.begin());
  double worst = 0;
  auto add = [](const State& a, const State& k, double h) {
    State o;
    for (int i = 0; i < 6; ++i) o[i] = a[i] + h * k[i];
    return o;
  };
  for (std::size_t i = 0; i + 2 < tr.t.size(); i += 2) {
    // A segment starts every kSamples samples; controls may jump there, so steps stay inside.
    const double h = tr.t[i + 2] - tr.t[i];
    const State k1 = rate(x, tr.u[i]);
    const State k2 = rate(add(x, k1, h / 2), tr.u[i + 1]);
    const State k3 = rate(add(x, k2, h / 2), tr.u[i + 1]);
    const State k4 = rate(add(x, k3, h), tr.u[i + 2]);
    for (int j = 0; j < 6; ++j) x[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    for (int j = 0; j < 6; ++j) worst = std::max(worst, std::fabs(x[j] - tr.x[i + 2][j]));
  }
  return worst;
}

TEST(SphericalPendulum, OneOptimumAtEveryReference) {
  const Solved base = solve_with({}, TangentOde::kExact);  // reference: the start state
  ASSERT_EQ(base.result.summary.status, SolverStatus::kSuccess) << base.result.summary.message;
  const double J = base.result.summary.objective;
  EXPECT_EQ(base.result.counts.manifold_constraints, 0) << "no normalization constraint";
  EXPECT_LT(unit_norm_error(base.result.dense), 1e-12);
  EXPECT_LT(resimulation_error(base.result.dense.phases.at(0)), 1e-5);
  // Off the start and off the identity (0, 0, 1), with a velocity offset, and on the equator
  // (where s2's basis takes its upper-hemisphere form): references that a rate taken at the
  // identity gets wrong.
  const std::vector<std::vector<double>> references = {
      {1, 0, 0, 0, 0, 0},
      {0, 0.6, -0.8, 0, 0, 0},
      {0.48, 0.6, -0.64, 0.3, -0.2, 0.1},
      {0.28, 0.96, 0, 0, 0, 0},
  };
  for (const auto& ref : references) {
    SCOPED_TRACE("reference " + std::to_string(ref[0]) + ", " + std::to_string(ref[1]) + ", " +
                 std::to_string(ref[2]));
    const Solved s = solve_with(ref, TangentOde::kExact);
    ASSERT_EQ(s.result.summary.status, SolverStatus::kSuccess) << s.result.summary.message;
    EXPECT_NEAR(s.result.summary.objective, J, 1e-8 * J);
    EXPECT_LT(unit_norm_error(s.result.dense), 1e-12);
    EXPECT_LT(resimulation_error(s.result.dense.phases.at(0)), 1e-5);
  }
}

TEST(SphericalPendulum, NormalizedFormulationAgrees) {
  const Solved tangent = solve_with({}, TangentOde::kExact);
  const Solved normalized = solve_with({}, TangentOde::kNormalized);
  ASSERT_EQ(tangent.result.summary.status, SolverStatus::kSuccess);
  ASSERT_EQ(normalized.result.summary.status, SolverStatus::kSuccess)
      << normalized.result.summary.message;
  EXPECT_GT(normalized.result.counts.manifold_constraints, 0);
  const double J = tangent.result.summary.objective;
  EXPECT_NEAR(normalized.result.summary.objective, J, 1e-7 * J);
}

// The start is the antipode of the reference (0, 0, 1): no deviation reaches it.
TEST(SphericalPendulum, AntipodalReferenceIsRefused) {
  try {
    solve_with({0, 0, 1, 0, 0, 0}, TangentOde::kExact);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fixed state 'swing.initial_state' is out of the reach of "
                                         "the phase's reference on s2"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace galileo
