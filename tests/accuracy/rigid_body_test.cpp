// The tangent-space method on SO(3): attitude slews that keep |q| = 1 without a normalization
// constraint, and the exact tangent ODE against the closed-form torque-free symmetric top.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "testing/testing.hpp"

namespace galileo {
namespace {

using Quat = std::array<double, 4>;
using Vec3 = std::array<double, 3>;

// Independent quaternion arithmetic (w, x, y, z), Hamilton, for the reference solutions.
Quat mul(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}
Quat exp_q(const Vec3& v) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (n == 0) return {1, 0, 0, 0};
  const double s = std::sin(n / 2) / n;
  return {std::cos(n / 2), s * v[0], s * v[1], s * v[2]};
}
// Angle between two attitudes, 2 atan2(|v|, |w|) of a* b (accurate for tiny angles, the
// double cover folded).
double angle_between(const Quat& a, const Quat& b) {
  const Quat r = mul({a[0], -a[1], -a[2], -a[3]}, b);
  return 2 * std::atan2(std::sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3]), std::fabs(r[0]));
}

ProblemFile load(const std::string& example, PluginHost& host) {
  return load_problem_file(testing::SourcePath("examples/" + example + ".yaml"), host);
}

SolveResult solve(ProblemFile& pf, PluginHost& host) {
  auto backend = host.make_backend(pf.backend, pf.backend_params);
  return solve_problem(pf.problem, *backend, pf.solver, 25);
}

double unit_norm_error(const Trajectory& t) {
  double worst = 0;
  for (const auto& ph : t.phases)
    for (const auto& x : ph.x)
      worst = std::max(
          worst, std::fabs(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]) - 1));
  return worst;
}

// Rest-to-rest about the principal axis z in T: theta(t) = theta_f (3 s^2 - 2 s^3) and
// min int |tau|^2 = 12 J_z^2 theta_f^2 / T^3 (the eigenaxis slew; a cubic, so LGR with d >= 3
// represents it exactly).
void expect_slew(double degrees, bool as_tangent) {
  PluginHost host;
  ProblemFile pf = load("attitude_slew", host);
  const double theta = degrees * M_PI / 180, T = 2.0, Jz = 3.0;
  pf.problem.fixed_states.pop_back();  // replace the example's 300 degree target
  FixedState f;
  f.name = "target";
  f.point = {0, EventSide::kEnd};
  f.tangent = as_tangent;
  if (as_tangent) {
    f.value = {0, 0, theta, 0, 0, 0};
  } else {
    const Quat q = exp_q({0, 0, theta});
    f.value = {q[0], q[1], q[2], q[3], 0, 0, 0};
  }
  pf.problem.fixed_states.push_back(f);
  const SolveResult r = solve(pf, host);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  const double J_star = 12 * Jz * Jz * theta * theta / (T * T * T);
  EXPECT_NEAR(r.summary.objective, J_star, 1e-8 * J_star);
  EXPECT_EQ(r.counts.manifold_constraints, 0) << "no normalization constraint";
  // |q| - 1 at every collocation point and every densely interpolated point.
  EXPECT_LT(unit_norm_error(r.trajectory), 1e-12);
  EXPECT_LT(unit_norm_error(r.dense), 1e-12);
  // The attitude follows the cubic angle profile.
  const PhaseTrajectory& ph = r.dense.phases[0];
  for (std::size_t i = 0; i < ph.t.size(); ++i) {
    const double s = ph.t[i] / T;
    const Quat ref = exp_q({0, 0, theta * (3 * s * s - 2 * s * s * s)});
    EXPECT_LT(angle_between({ph.x[i][0], ph.x[i][1], ph.x[i][2], ph.x[i][3]}, ref), 1e-7);
  }
}

TEST(RigidBody, Slew170DegreesKeepsUnitQuaternions) { expect_slew(170, false); }

TEST(RigidBody, Slew300DegreesWithinOneChart) { expect_slew(300, true); }

// The torque-free symmetric top (I_t = J_x = J_y, I_a = J_z): with h the fixed angular
// momentum, R(t) = Exp(w_p t h^) R0 Exp(w_s t e_z), w_p = |h| / I_t, w_s = w_z (I_t - I_a) / I_t,
// and the body rate w(t) = w_p R(t)^T h^ + w_s e_z.
struct TopReference {
  double It = 1, Ia = 2;
  Vec3 w0 = {0.3, 0, 0.6};
  Quat attitude(double t) const {
    const Vec3 h = {It * w0[0], It * w0[1], Ia * w0[2]};
    const double hn = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    const double wp = hn / It, ws = w0[2] * (It - Ia) / It;
    return mul(exp_q({wp * t * h[0] / hn, wp * t * h[1] / hn, wp * t * h[2] / hn}),
               exp_q({0, 0, ws * t}));
  }
};

// A second, independent reference: RK4 on q' = 1/2 q (0, w) and Euler's equations.
Quat integrate_top(const TopReference& top, double T, int steps, Vec3* w_end) {
  auto f = [&](const std::array<double, 7>& s) {
    const Quat q = {s[0], s[1], s[2], s[3]};
    const Quat dq = mul(q, {0, s[4], s[5], s[6]});
    const double w1 = s[4], w2 = s[5], w3 = s[6];
    return std::array<double, 7>{0.5 * dq[0],
                                 0.5 * dq[1],
                                 0.5 * dq[2],
                                 0.5 * dq[3],
                                 -(top.Ia - top.It) * w2 * w3 / top.It,
                                 -(top.It - top.Ia) * w3 * w1 / top.It,
                                 0.0};
  };
  std::array<double, 7> s = {1, 0, 0, 0, top.w0[0], top.w0[1], top.w0[2]};
  const double h = T / steps;
  for (int i = 0; i < steps; ++i) {
    auto k1 = f(s), y = s;
    for (int k = 0; k < 7; ++k) y[k] = s[k] + 0.5 * h * k1[k];
    auto k2 = f(y);
    for (int k = 0; k < 7; ++k) y[k] = s[k] + 0.5 * h * k2[k];
    auto k3 = f(y);
    for (int k = 0; k < 7; ++k) y[k] = s[k] + h * k3[k];
    auto k4 = f(y);
    for (int k = 0; k < 7; ++k) s[k] += h / 6 * (k1[k] + 2 * k2[k] + 2 * k3[k] + k4[k]);
  }
  *w_end = {s[4], s[5], s[6]};
  return {s[0], s[1], s[2], s[3]};
}

// Final attitude error (rad) against the closed form, and final body-rate error against RK4.
double final_attitude_error(TangentOde ode, PluginHost& host, double* norm_error,
                            double* rate_error) {
  ProblemFile pf = load("torque_free_body", host);
  pf.problem.phases[0].tangent_ode = ode;
  const SolveResult r = solve(pf, host);
  EXPECT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  const auto& x = r.trajectory.phases[0].x.back();
  *norm_error = unit_norm_error(r.dense);
  Vec3 w;
  integrate_top(TopReference{}, 3.0, 20000, &w);
  *rate_error = std::max({std::fabs(x[4] - w[0]), std::fabs(x[5] - w[1]), std::fabs(x[6] - w[2])});
  return angle_between({x[0], x[1], x[2], x[3]}, TopReference{}.attitude(3.0));
}

TEST(RigidBody, TorqueFreeTopReferenceIsConsistent) {
  Vec3 w;
  const Quat rk4 = integrate_top(TopReference{}, 3.0, 20000, &w);
  std::printf("closed form vs RK4: %.3e rad\n", angle_between(rk4, TopReference{}.attitude(3.0)));
  EXPECT_LT(angle_between(rk4, TopReference{}.attitude(3.0)), 1e-12);
}

TEST(RigidBody, ExactTangentOdeIsAtLeast100TimesMoreAccurateThanFirstOrder) {
  PluginHost host;
  double norm_exact = 0, norm_first = 0, rate_exact = 0, rate_first = 0;
  const double exact = final_attitude_error(TangentOde::kExact, host, &norm_exact, &rate_exact);
  const double first =
      final_attitude_error(TangentOde::kFirstOrder, host, &norm_first, &rate_first);
  std::printf(
      "torque-free top, 4 segments of degree 6 over 3 s: final attitude error "
      "exact %.3e rad, first_order %.3e rad; body rate error %.3e, %.3e rad/s\n",
      exact, first, rate_exact, rate_first);
  EXPECT_LT(exact, 1e-8);
  EXPECT_LT(rate_exact, 1e-8);
  EXPECT_GT(first, 100 * exact);
  EXPECT_LT(norm_exact, 1e-12);
  EXPECT_LT(norm_first, 1e-12);  // both stay on the manifold: only the ODE differs
}

TEST(RigidBody, NormalizedBaselineAddsExactlyItsConstraints) {
  // Same problem, both formulations: the normalized NLP has ambient defects (nx per point,
  // the paper's sum_p N_p nx d), one unit-norm equality per quaternion and collocation point
  // and one normal velocity per equality; the tangent NLP has ndx defects and none of these.
  PluginHost host;
  ProblemFile pf = load("torque_free_body", host);
  const Phase& ph = pf.problem.phases[0];
  const int N = ph.segments, d = ph.state_degree, nx = 7, ndx = 6;
  LgrTranscription tangent(pf.problem);
  pf.problem.phases[0].tangent_ode = TangentOde::kNormalized;
  LgrTranscription normalized(pf.problem);
  const auto ct = tangent.counts(), cn = normalized.counts();
  EXPECT_EQ(ct.manifold_constraints, 0);
  EXPECT_EQ(ct.normal_velocity_variables, 0);
  EXPECT_EQ(ct.defect_constraints, N * d * ndx);
  EXPECT_EQ(cn.defect_constraints, N * d * nx);
  EXPECT_EQ(cn.manifold_constraints, N * d);
  EXPECT_EQ(cn.normal_velocity_variables, N * d);
  EXPECT_EQ(cn.state_variables - ct.state_variables, (N * d + 1) * (nx - ndx));
  EXPECT_EQ(normalized.num_constraints() - tangent.num_constraints(), N * d * (nx - ndx) + N * d);
}

}  // namespace
}  // namespace galileo
