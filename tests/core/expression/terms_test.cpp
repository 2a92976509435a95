// The `expression` dynamics, costs, constraints and jump map against the compiled plugins and
// built-in terms they restate: the same values and derivatives, the same optima.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "testing/testing.hpp"

namespace galileo {
namespace {

using testing::Replaced;

Config Yaml(const std::string& text) { return Config::from_yaml_string(text, "t.yaml"); }

// Values and first and second derivatives (dual numbers in random directions) of two models
// at random points, to 1e-12 relative.
void ExpectSameDynamics(const Dynamics& a, const Dynamics& b, int samples) {
  ASSERT_EQ(a.nx(), b.nx());
  ASSERT_EQ(a.ndx(), b.ndx());
  ASSERT_EQ(a.nu(), b.nu());
  const int nx = a.nx(), nu = a.nu(), ndx = a.ndx();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  auto close = [](double p, double q) { return std::fabs(p - q) <= 1e-12 * (1 + std::fabs(q)); };
  for (int s = 0; s < samples; ++s) {
    std::vector<Jet2> x(nx), u(nu), xa(ndx), xb(ndx);
    for (auto* v : {&x, &u})
      for (Jet2& e : *v) {
        e = Jet2(U(rng));
        for (int k = 0; k < kJetWidth; ++k) {
          e.v[k] = Jet1(U(rng));
          e.a.v[k] = U(rng);
        }
      }
    const double t = U(rng);
    a.evaluate(t, x.data(), u.data(), xa.data(), nullptr);
    b.evaluate(t, x.data(), u.data(), xb.data(), nullptr);
    for (int i = 0; i < ndx; ++i) {
      EXPECT_TRUE(close(xa[i].a.a, xb[i].a.a)) << "rate " << i;
      for (int k = 0; k < kJetWidth; ++k) {
        EXPECT_TRUE(close(xa[i].a.v[k], xb[i].a.v[k])) << "rate " << i << " direction " << k;
        for (int l = 0; l < kJetWidth; ++l)
          EXPECT_TRUE(close(xa[i].v[k].v[l], xb[i].v[k].v[l])) << "rate " << i;
      }
    }
  }
}

TEST(ExpressionTerms, DynamicsMatchTheCompiledPlugins) {
  PluginHost host;
  ExpectSameDynamics(*host.make_dynamics("expression", Yaml(R"(
states: [x, y, v]
controls: [theta]
constants: {g: 9.8}
rates: {x: v * sin(theta), y: v * cos(theta), v: g * cos(theta)}
)")),
                     *host.make_dynamics("brachistochrone", Yaml("g: 9.8")), 20);
  ExpectSameDynamics(*host.make_dynamics("expression", Yaml(R"(
states: [x1, x2]
controls: [u]
rates: {x2: -x1 + mu * (1 - x1^2) * x2 + u, x1: x2}
constants: {mu: 1.5}
)")),
                     *host.make_dynamics("van_der_pol", Yaml("mu: 1.5")), 20);
  // On so3 x R^3: the tangent rates are the body rates and Euler's equations.
  const auto attitude = host.make_dynamics("expression", Yaml(R"(
states: [qw, qx, qy, qz, wx, wy, wz]
controls: [tx, ty, tz]
constants: {J1: 1, J2: 2, J3: 3}
rates:
  - wx
  - wy
  - wz
  - (tx - (J3 - J2) * wy * wz) / J1
  - (ty - (J1 - J3) * wz * wx) / J2
  - (tz - (J2 - J1) * wx * wy) / J3
)"));
  ExpectSameDynamics(*attitude,
                     *host.make_dynamics("rigid_body_attitude", Yaml("inertia: [1, 2, 3]")), 20);
  EXPECT_FALSE(attitude->time_varying());
}

const char* const kBrachistochrone = R"(
solver: {tolerance: 1.0e-12, constraint_tolerance: 1.0e-12}
phases:
  - name: descent
    dynamics: {type: brachistochrone, g: 9.8}
    segments: 4
    degree: 8
    duration: {lower: 0.1, upper: 5.0, guess: 1.0}
    initial_state: [0, 0, 0]
    final_state: [2, 2, null]
    control_bounds: {lower: [-3.2], upper: [3.2]}
    guess: {state: [[0, 0, 0], [2, 2, 6]], control: [[1.5], [0.5]]}
    terminal_cost: {type: duration}
)";

TEST(ExpressionTerms, TheSameOptimaAsThePluginsAndBuiltInTerms) {
  PluginHost host;
  const SolveResult plugin = testing::SolveYaml(kBrachistochrone, host);
  const SolveResult expr = testing::SolveYaml(
      Replaced(Replaced(kBrachistochrone, "{type: brachistochrone, g: 9.8}",
                        "{type: expression, states: [x, y, v], controls: [theta], constants: "
                        "{g: 9.8}, rates: {x: v * sin(theta), y: v * cos(theta), v: g * "
                        "cos(theta)}}"),
               "{type: duration}", "{type: expression, expression: duration}"),
      host);
  ASSERT_EQ(plugin.summary.status, SolverStatus::kSuccess) << plugin.summary.message;
  ASSERT_EQ(expr.summary.status, SolverStatus::kSuccess) << expr.summary.message;
  EXPECT_NEAR(expr.summary.objective, plugin.summary.objective, 1e-10);
  EXPECT_NEAR(expr.summary.objective, 0.824759143157, 1e-10);  // the cycloid
  EXPECT_EQ(expr.summary.iterations, plugin.summary.iterations);

  // Van der Pol with a quadratic cost and a state constraint, as built-in terms and as
  // expressions.
  const std::string vdp = R"(
solver: {tolerance: 1.0e-10}
phases:
  - dynamics: {type: van_der_pol, mu: 1.0}
    segments: 10
    degree: 5
    duration: 5.0
    initial_state: [1.0, 0.0]
    control_bounds: {lower: [-1], upper: [1]}
    running_cost: {type: quadratic, state_weights: [1, 1], control_weights: [1]}
    path_constraints: [{type: linear, state: [[0, 1]], lower: [-0.4]}]
)";
  const SolveResult built_in = testing::SolveYaml(vdp, host);
  const SolveResult as_text = testing::SolveYaml(
      Replaced(Replaced(vdp, "{type: quadratic, state_weights: [1, 1], control_weights: [1]}",
                        "{type: expression, expression: '0.5 * (x1^2 + x2^2 + u^2)'}"),
               "{type: linear, state: [[0, 1]], lower: [-0.4]}",
               "{type: expression, expression: x2, lower: -0.4}"),
      host);
  ASSERT_EQ(built_in.summary.status, SolverStatus::kSuccess) << built_in.summary.message;
  ASSERT_EQ(as_text.summary.status, SolverStatus::kSuccess) << as_text.summary.message;
  EXPECT_NEAR(as_text.summary.objective, built_in.summary.objective, 1e-10);
  // The same cost as residuals.
  const SolveResult residuals = testing::SolveYaml(
      Replaced(vdp, "{type: quadratic, state_weights: [1, 1], control_weights: [1]}",
               "{type: expression, residuals: [x1, x2, u]}"),
      host);
  EXPECT_NEAR(residuals.summary.objective, built_in.summary.objective, 1e-10);
}

TEST(ExpressionTerms, AnAttitudeOnSo3SolvesAsThePlugin) {
  PluginHost host;
  const std::string slew = R"(
solver: {tolerance: 1.0e-10}
phases:
  - dynamics: {type: rigid_body_attitude, inertia: [1, 2, 3]}
    segments: 4
    degree: 4
    duration: 2.0
    initial_state: [1, 0, 0, 0, 0, 0, 0]
    final_tangent: [0, 0, 5.235987755982989, 0, 0, 0]
    running_cost: {type: quadratic, control_weights: [2, 2, 2]}
)";
  const SolveResult plugin = testing::SolveYaml(slew, host);
  const SolveResult expr = testing::SolveYaml(
      Replaced(slew, "{type: rigid_body_attitude, inertia: [1, 2, 3]}",
               "{type: expression, states: [qw, qx, qy, qz, wx, wy, wz], controls: [tx, ty, tz],"
               " rates: [wx, wy, wz, '-(3 - 2) * wy * wz + tx', '(ty - (1 - 3) * wz * wx) / 2',"
               " '(tz - (2 - 1) * wx * wy) / 3']}\n"
               "    manifold: [so3, {type: euclidean, dim: 3}]"),
      host);
  ASSERT_EQ(plugin.summary.status, SolverStatus::kSuccess) << plugin.summary.message;
  ASSERT_EQ(expr.summary.status, SolverStatus::kSuccess) << expr.summary.message;
  EXPECT_NEAR(expr.summary.objective, plugin.summary.objective, 1e-10);
  // The quaternion stays unit (it is never a decision variable).
  for (const auto& x : expr.trajectory.phases[0].x)
    EXPECT_NEAR(x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3], 1.0, 1e-12);
}

const char* const kInteriorPoint = R"(
solver: {tolerance: 1.0e-12}
phases:
  - name: first
    dynamics: integrator
    segments: 2
    degree: 8
    duration: 0.75
    initial_state: [1.0]
    final_state: [0.9]
    control_bounds: {lower: [-1], upper: [1]}
    running_cost: {type: quadratic, state_weights: [2], control_weights: [2]}
  - name: second
    dynamics: integrator
    segments: 2
    degree: 8
    duration: 0.25
    control_bounds: {lower: [-1], upper: [1]}
    running_cost: {type: quadratic, state_weights: [2], control_weights: [2]}
boundary:
  - {type: linear, points: [{phase: second, at: end}], coefficients: [[1]], lower: 0.75, upper: 0.75}
)";

TEST(ExpressionTerms, BoundaryConstraintsAndJumps) {
  PluginHost host;
  const SolveResult linear = testing::SolveYaml(kInteriorPoint, host);
  const SolveResult expr = testing::SolveYaml(
      Replaced(kInteriorPoint,
               "{type: linear, points: [{phase: second, at: end}], coefficients: [[1]]",
               "{type: expression, points: [{phase: first, at: start}, {phase: second, at: end}], "
               "expression: 'p2.q * p1.q'"),
      host);
  ASSERT_EQ(expr.summary.status, SolverStatus::kSuccess) << expr.summary.message;
  EXPECT_NEAR(linear.summary.objective, 0.9205314415, 1e-9);  // analytic (MISER3)
  EXPECT_NEAR(expr.summary.objective, linear.summary.objective, 1e-10);

  // x+ = 2 x- between two phases (J* = 7/4 with a free first duration).
  const std::string jump = R"(
solver: {tolerance: 1.0e-12}
phases:
  - dynamics: integrator
    segments: 2
    degree: 3
    duration: {lower: 0.1, upper: 5.0, guess: 1.0}
    initial_state: [0]
    running_cost: {type: quadratic, control_weights: [2]}
    terminal_cost: {type: duration, weight: 1}
    jump: {type: affine, matrix: [[2]], offset: [0]}
  - dynamics: integrator
    segments: 2
    degree: 3
    duration: 1.0
    final_state: [2]
    running_cost: {type: quadratic, control_weights: [2]}
)";
  const SolveResult affine = testing::SolveYaml(jump, host);
  const SolveResult mapped =
      testing::SolveYaml(Replaced(jump, "{type: affine, matrix: [[2]], offset: [0]}",
                                  "{type: expression, map: {q: 2 * q}}"),
                         host);
  ASSERT_EQ(mapped.summary.status, SolverStatus::kSuccess) << mapped.summary.message;
  EXPECT_NEAR(affine.summary.objective, 1.75, 1e-9);
  EXPECT_NEAR(mapped.summary.objective, affine.summary.objective, 1e-10);
}

TEST(ExpressionTerms, TimeAppearsAsT) {
  PluginHost host;
  // Tracking sin(t) with x' = u: a time-varying running cost on a fixed duration.
  const std::string track = R"(
solver: {tolerance: 1.0e-10}
phases:
  - dynamics: {type: expression, states: [x], controls: [u], rates: {x: u}}
    segments: 8
    degree: 6
    duration: 3.0
    initial_state: [0]
    running_cost: {type: expression, expression: '(x - sin(t))^2 + 1e-2 * u^2'}
)";
  const ProblemFile pf = testing::LoadProblem(track, host);
  EXPECT_TRUE(pf.problem.phases[0].running_costs[0].term->time_varying());
  EXPECT_FALSE(pf.problem.phases[0].dynamics->time_varying());
  const SolveResult r = testing::SolveYaml(track, host);
  ASSERT_EQ(r.summary.status, SolverStatus::kSuccess) << r.summary.message;
  // x' = u with a small control weight follows sin(t) closely, away from both ends (the free
  // end lets x coast).
  const PhaseTrajectory& ph = r.trajectory.phases[0];
  for (std::size_t i = 0; i < ph.t.size(); ++i)
    if (ph.t[i] > 1.0 && ph.t[i] < 2.5) EXPECT_NEAR(ph.x[i][0], std::sin(ph.t[i]), 0.05) << ph.t[i];
  // Expressions read t as the transcription's scalar, so a free duration is allowed
  // (tests/core/transcription/free_time_test.cpp has the derivatives and optima).
  EXPECT_TRUE(pf.problem.phases[0].running_costs[0].term->time_differentiable());
  const ProblemFile free = testing::LoadProblem(
      Replaced(track, "duration: 3.0", "duration: {lower: 1, upper: 5}"), host);
  EXPECT_TRUE(free.problem.phases[0].duration.free);
}

TEST(ExpressionTerms, ANonFiniteRateDuringTheSolveNamesItsPlace) {
  PluginHost host;
  // sqrt(x) with x driven below 0: the dynamics turn NaN between the solver's iterates.
  const SolveResult r = testing::SolveYaml(R"(
solver: {max_iterations: 50}
phases:
  - dynamics: {type: expression, states: [x], controls: [u], rates: {x: sqrt(x) + u}}
    segments: 2
    degree: 3
    duration: 1.0
    initial_state: [1]
    final_state: [-1]
    guess: {state: [[1], [-1]]}
)",
                                           host);
  EXPECT_NE(r.summary.status, SolverStatus::kSuccess);
  EXPECT_TRUE(testing::contains(r.summary.message, "dynamics 'expression' (state rate 0, of 'x')"))
      << r.summary.message;
}

std::string ErrorOf(const std::string& kind, const std::string& yaml) {
  PluginHost host;
  try {
    host.make_dynamics(kind, Yaml(yaml));
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ExpressionTerms, BadModelsAreRefusedAtTheirKeys) {
  EXPECT_EQ(ErrorOf("expression", "states: [x, v]\nrates: {x: v}\n"),
            "t.yaml:2:8: rates: no rate for state 'v'");
  EXPECT_EQ(ErrorOf("expression", "states: [x, vel]\nrates: {x: vel, vel: 1, vol: 2}\n"),
            "t.yaml:2:30: rates.vol: 'vol' is not a state (did you mean 'vel'?)");
  EXPECT_EQ(ErrorOf("expression", "states: [x, t]\nrates: {x: 1, t: 1}\n"),
            "t.yaml:1:9: states: 't' cannot name a state or control (names are letters, digits, "
            "'_' and inner dots, and not t, pi, e or a function)");
  EXPECT_EQ(ErrorOf("expression", "states: [x]\ncontrols: [x]\nrates: {x: 1}\n"),
            "t.yaml:2:11: controls: 'x' is named twice");
  EXPECT_EQ(ErrorOf("expression", "states: [x]\nrates: [1, 2]\n"),
            "t.yaml:2:8: rates: 2 rates for 1 states: a manifold's tangent space is never larger "
            "than its coordinates");
  EXPECT_TRUE(testing::contains(ErrorOf("expression", "states: [x]\nrates: {x: xx}\n"),
                                "t.yaml:2:12: rates.x: unknown name 'xx' (did you mean 'x'?)"));
}

}  // namespace
}  // namespace galileo
