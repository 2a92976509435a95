// The LGR transcription: sizes, sparsity conventions and exact derivatives.
#include "galileo/core/transcription.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <regex>
#include <set>

#include "testing/testing.hpp"

namespace galileo {
namespace {

// Everything the transcription handles at once: three phases, free and fixed durations,
// non-uniform segments, d_u < d and d_u = d, path constraints at the start, a non-identity
// jump, terminal costs, and boundary constraints between phases.
const char* kRichProblem = R"(
name: rich
phases:
  - name: a
    dynamics: {type: van_der_pol, mu: 0.7}
    segments: 3
    degree: 4
    control_degree: 2
    segment_fractions: [1, 2, 1.5]
    duration: {lower: 0.5, upper: 3, guess: 1.3}
    initial_state: [1.0, 0.0]
    state_bounds: {lower: [-3, -3], upper: [3, 3]}
    running_cost: {type: quadratic, state_weights: [1, 0.5], control_weights: [0.1]}
    path_constraints:
      - {type: linear, state: [[1, 1]], control: [[0.5]], lower: [-4], upper: [4], at_start: true}
    jump: {type: affine, matrix: [[1, 0.2], [0, 0.9], [0.3, 0]], offset: [0.1, 0, 0.5]}
  - name: b
    dynamics: brachistochrone
    manifold: {type: euclidean, dim: 3}
    segments: 2
    degree: 3
    duration: 0.8
    jump: {type: affine, matrix: [[1, 0, 0], [0, 1, 0]]}
  - name: c
    dynamics: double_integrator
    segments: 2
    degree: 5
    control_degree: 5
    duration: {lower: 0.2, upper: 2, guess: 0.9}
    running_cost: {type: quadratic, control_weights: [1], state_weights: [0.3, 0.2]}
    terminal_cost:
      - {type: duration, weight: 0.5}
      - {type: quadratic, weights: [2, 1], reference: [0.5, 0]}
boundary:
  - type: linear
    points: [{phase: a, at: start}, {phase: c, at: end}]
    coefficients: [[1, 0, 1, 1]]
    lower: [-1]
    upper: [1]
  - {type: difference, points: [{phase: b, at: start}, {phase: b, at: end}], indices: [2], lower: [-5], upper: [5]}
)";

TEST(Transcription, VariableCountFollowsOurVariantOfThePaperFormula) {
  PluginHost host;
  ProblemFile pf = testing::LoadProblem(kRichProblem, host);
  LgrTranscription nlp(pf.problem);
  int expected = 0, paper = 0;
  for (const Phase& ph : pf.problem.phases) {
    const int N = ph.segments, d = ph.state_degree, du = ph.effective_control_degree();
    const int ndx = ph.dynamics->ndx(), nu = ph.dynamics->nu();
    // Shared knots: N d + 1 state nodes; N du + 1 control nodes, of which the phase's first
    // is no variable when du = d (it enters no equation).
    expected += ndx * (N * d + 1) + nu * (N * du + (du < d ? 1 : 0)) + (ph.duration.free ? 1 : 0);
    paper += N * (ndx * d + nu * du) + (N + 1) * (ndx + nu);
  }
  EXPECT_EQ(nlp.num_variables(), expected);
  const auto c = nlp.counts();
  EXPECT_EQ(c.state_variables + c.control_variables + c.duration_variables, expected);
  EXPECT_EQ(c.duration_variables, 2);
  // The paper's count duplicates each segment's end point tau_d = 1 and its next knot.
  int duplicated = 0;
  for (const Phase& ph : pf.problem.phases) {
    const int N = ph.segments, du = ph.effective_control_degree();
    duplicated +=
        N * ph.dynamics->ndx() + ph.dynamics->nu() * (N + 1 - (du < ph.state_degree ? 1 : 0));
  }
  EXPECT_EQ(paper - (expected - c.duration_variables), duplicated);
  // Defects: N d ndx per phase; linkage: ndx of each next phase.
  EXPECT_EQ(c.defect_constraints, 3 * 4 * 2 + 2 * 3 * 3 + 2 * 5 * 2);
  EXPECT_EQ(c.linkage_constraints, 3 + 2);
  EXPECT_EQ(c.path_constraints, 3 * 4 + 1);
  EXPECT_EQ(c.boundary_constraints, 2);
  EXPECT_EQ(nlp.num_constraints(), c.defect_constraints + c.linkage_constraints +
                                       c.path_constraints + c.boundary_constraints);
}

// Gradient, Jacobian and Hessian against differences at the initial point plus noise.
void expect_derivatives_near_the_guess(const std::string& yaml) {
  PluginHost host;
  ProblemFile pf = testing::LoadProblem(yaml, host);
  LgrTranscription nlp(pf.problem);
  std::vector<double> x(nlp.num_variables());
  nlp.initial_point(x.data());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-0.3, 0.3);
  for (double& v : x) v += noise(rng);
  testing::ExpectNlpDerivatives(nlp, x, 2e-6);
}

TEST(Transcription, DerivativesMatchFiniteDifferences) {
  expect_derivatives_near_the_guess(kRichProblem);
}

// Everything a backend reads from an Nlp at x, so that two transcriptions can be compared.
struct NlpSnapshot {
  std::vector<int> jr, jc, hr, hc, rr, rc;
  std::vector<double> xl, xu, gl, gu, x0, g, jac, grad, hess, res, res_jac;
  double f = 0;
  bool operator==(const NlpSnapshot& o) const {
    return jr == o.jr && jc == o.jc && hr == o.hr && hc == o.hc && xl == o.xl && xu == o.xu &&
           gl == o.gl && gu == o.gu && x0 == o.x0 && g == o.g && jac == o.jac && grad == o.grad &&
           hess == o.hess && f == o.f && rr == o.rr && rc == o.rc && res == o.res &&
           res_jac == o.res_jac;
  }
};
NlpSnapshot snapshot(Nlp& nlp) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  NlpSnapshot s;
  s.jr.resize(nlp.jacobian_nonzeros());
  s.jc.resize(s.jr.size());
  s.hr.resize(nlp.hessian_nonzeros());
  s.hc.resize(s.hr.size());
  nlp.jacobian_structure(s.jr.data(), s.jc.data());
  nlp.hessian_structure(s.hr.data(), s.hc.data());
  s.xl.resize(n), s.xu.resize(n), s.gl.resize(m), s.gu.resize(m), s.x0.resize(n);
  nlp.bounds(s.xl.data(), s.xu.data(), s.gl.data(), s.gu.data());
  nlp.initial_point(s.x0.data());
  std::vector<double> x = s.x0, lambda(m, 0.3);
  for (int i = 0; i < n; ++i) x[i] += 0.01 * std::sin(i);
  s.g.resize(m), s.jac.resize(s.jr.size()), s.grad.resize(n), s.hess.resize(s.hr.size());
  EXPECT_TRUE(nlp.objective(x.data(), &s.f) && nlp.constraints(x.data(), s.g.data()) &&
              nlp.gradient(x.data(), s.grad.data()) && nlp.jacobian(x.data(), s.jac.data()) &&
              nlp.hessian(x.data(), 0.7, lambda.data(), s.hess.data()));
  s.rr.resize(nlp.residual_jacobian_nonzeros());
  s.rc.resize(s.rr.size());
  nlp.residual_jacobian_structure(s.rr.data(), s.rc.data());
  s.res.resize(nlp.num_residuals());
  s.res_jac.resize(s.rr.size());
  EXPECT_TRUE(nlp.residuals(x.data(), s.res.data()) &&
              nlp.residual_jacobian(x.data(), s.res_jac.data()));
  EXPECT_FALSE(s.res.empty());
  return s;
}

// The MPC's case: a new problem of the same shape with other values (start, duration,
// weights) reuses the last one's sparsity and is the NLP a fresh transcription makes; a
// problem of another shape is analysed anew.
TEST(Transcription, ReusesTheSparsityOfAnEarlierProblemOfTheSameShape) {
  PluginHost host;
  const ProblemFile first = testing::LoadProblem(kRichProblem, host);
  const LgrTranscription like(first.problem);
  std::string text =
      testing::Replaced(kRichProblem, "initial_state: [1.0, 0.0]", "initial_state: [0.4, -0.2]");
  text = testing::Replaced(text, "duration: 0.8", "duration: 0.65");
  text = testing::Replaced(text, "state_weights: [1, 0.5]", "state_weights: [2, 0.25]");
  const ProblemFile same = testing::LoadProblem(text, host);
  LgrTranscription reused(same.problem, &like), fresh(same.problem);
  EXPECT_TRUE(reused.reused_structure());
  EXPECT_FALSE(fresh.reused_structure());
  // The structure id tells a backend the same without comparing (Nlp::structure_id).
  EXPECT_NE(like.structure_id(), 0u);
  EXPECT_EQ(reused.structure_id(), like.structure_id());
  EXPECT_NE(fresh.structure_id(), like.structure_id());
  EXPECT_TRUE(snapshot(reused) == snapshot(fresh));
  EXPECT_FALSE(snapshot(reused) == snapshot(const_cast<LgrTranscription&>(like)))
      << "the values did not change";

  const ProblemFile other = testing::LoadProblem(
      testing::Replaced(kRichProblem, "segments: 2\n    degree: 3", "segments: 3\n    degree: 3"),
      host);
  LgrTranscription analysed(other.problem, &like), alone(other.problem);
  EXPECT_FALSE(analysed.reused_structure());
  EXPECT_NE(analysed.structure_id(), like.structure_id());
  EXPECT_NE(analysed.structure_id(), alone.structure_id());
  EXPECT_TRUE(snapshot(analysed) == snapshot(alone));
}

// An MPC's cycle without a transcription: rebind takes a problem of the same shape with
// other values (start, bounds of variables, rows and boundary, mesh fractions, durations,
// weights, a guess with controls) and is then the NLP a fresh transcription of it makes, with
// the old structure id. Values it cached at a point are not the new problem's. Back to the
// first problem it is that one's NLP again (nothing of the second's guess is left). Another
// shape is refused and leaves it as it was.
TEST(Transcription, RebindsToAProblemOfTheSameShapeInPlace) {
  PluginHost host;
  const ProblemFile first = testing::LoadProblem(kRichProblem, host);
  std::string text =
      testing::Replaced(kRichProblem, "initial_state: [1.0, 0.0]", "initial_state: [0.4, -0.2]");
  text = testing::Replaced(text, "duration: 0.8", "duration: 0.65");
  text = testing::Replaced(text, "state_weights: [1, 0.5]", "state_weights: [2, 0.25]");
  text = testing::Replaced(text, "segment_fractions: [1, 2, 1.5]", "segment_fractions: [2, 1, 1]");
  text = testing::Replaced(text, "upper: [3, 3]}", "upper: [2.5, 3]}");
  text = testing::Replaced(text, "lower: [-4], upper: [4]", "lower: [-3.5], upper: [4.5]");
  text = testing::Replaced(text, "indices: [2], lower: [-5]", "indices: [2], lower: [-6]");
  text = testing::Replaced(text, "terminal_cost:\n",
                           "guess: {time: [0, 1], state: [[0, 1], [0.5, 0]], control: [[0.2], "
                           "[-0.1]]}\n    terminal_cost:\n");
  const ProblemFile second = testing::LoadProblem(text, host);
  ASSERT_FALSE(second.problem.phases[2].guess.u.empty());

  LgrTranscription nlp(first.problem);
  const std::uint64_t id = nlp.structure_id();
  const NlpSnapshot as_first = snapshot(nlp);
  std::vector<double> x(nlp.num_variables());
  nlp.initial_point(x.data());
  double f_first = 0, f_second = 0, f_fresh = 0;
  ASSERT_TRUE(nlp.objective(x.data(), &f_first));

  ASSERT_TRUE(nlp.rebind(second.problem));
  EXPECT_EQ(nlp.structure_id(), id);
  LgrTranscription fresh(second.problem);
  ASSERT_TRUE(nlp.objective(x.data(), &f_second) && fresh.objective(x.data(), &f_fresh));
  EXPECT_EQ(f_second, f_fresh);
  EXPECT_NE(f_second, f_first) << "the objective at the cached point is the first problem's";
  const NlpSnapshot as_second = snapshot(nlp);
  EXPECT_TRUE(as_second == snapshot(fresh));
  EXPECT_FALSE(as_second == as_first) << "the values did not change";
  EXPECT_NE(as_second.gl, as_first.gl);
  EXPECT_NE(as_second.xu, as_first.xu);

  ASSERT_TRUE(nlp.rebind(first.problem));
  EXPECT_TRUE(snapshot(nlp) == as_first);

  const ProblemFile other = testing::LoadProblem(
      testing::Replaced(kRichProblem, "segments: 2\n    degree: 3", "segments: 3\n    degree: 3"),
      host);
  EXPECT_FALSE(nlp.rebind(other.problem));
  EXPECT_EQ(nlp.num_variables(), static_cast<int>(x.size()));
  EXPECT_TRUE(snapshot(nlp) == as_first);
}

TEST(Transcription, StagesAreLabelledByPhaseAndSegmentAndRenamedPhasesKeepTheSparsity) {
  const std::string text = R"(
phases:
  - name: stand
    dynamics: double_integrator
    segments: 2
    degree: 3
    duration: 0.5
    initial_state: [0, 0]
    running_cost: {type: quadratic, control_weights: [1]}
  - name: walk
    dynamics: double_integrator
    segments: 1
    degree: 3
    duration: 0.4
    final_state: [1, 0]
)";
  PluginHost host;
  const ProblemFile first = testing::LoadProblem(text, host);
  const LgrTranscription like(first.problem);
  StageStructure st;
  std::string why;
  ASSERT_TRUE(like.stage_structure(&st, &why)) << why;
  std::vector<std::string> labels;
  for (const auto& s : st.stages) labels.push_back(s.label);
  EXPECT_EQ(labels,
            (std::vector<std::string>{"stand/0", "stand/1", "stand/end", "walk/0", "walk/end"}));
  // An MPC's next horizon names its phases anew; the NLP's shape, and so its sparsity, is
  // the same.
  const ProblemFile renamed =
      testing::LoadProblem(testing::Replaced(testing::Replaced(text, "name: walk", "name: stand3"),
                                             "name: stand\n", "name: walk2\n"),
                           host);
  const LgrTranscription next(renamed.problem, &like);
  EXPECT_TRUE(next.reused_structure());
  ASSERT_TRUE(next.stage_structure(&st, &why)) << why;
  EXPECT_EQ(st.stages.front().label, "walk2/0");
  EXPECT_EQ(st.stages.back().label, "stand3/end");
}

// An MPC's next horizon drops its first phase and appends one: the phases it keeps
// correspond by name, variable by variable and row by row (the same names in both NLPs),
// and nothing else does: not the new phase, not a phase of the same name laid out otherwise.
TEST(Transcription, CorrespondenceFollowsPhasesByNameAcrossAShiftedHorizon) {
  const std::string phase = R"(
  - name: NAME
    dynamics: double_integrator
    segments: SEG
    degree: 3
    duration: 0.5
    running_cost: {type: quadratic, state_weights: [1, 1], control_weights: [1]}
    path_constraints: [{type: linear, state: [[1, 0]], lower: [-2], upper: [2]}]
)";
  auto make = [&](const std::vector<std::pair<std::string, int>>& phases) {
    std::string text = "phases:";
    for (const auto& [name, seg] : phases)
      text += testing::Replaced(testing::Replaced(phase, "NAME", name), "SEG", std::to_string(seg));
    return text;
  };
  PluginHost host;
  const ProblemFile a = testing::LoadProblem(make({{"p1", 2}, {"p2", 2}, {"p3", 1}}), host);
  const ProblemFile b = testing::LoadProblem(make({{"p2", 2}, {"p3", 2}, {"p4", 2}}), host);
  const LgrTranscription earlier(a.problem), now(b.problem, &earlier);
  const LgrTranscription::Correspondence c = now.correspondence(earlier);
  ASSERT_EQ(static_cast<int>(c.variables.size()), now.num_variables());
  ASSERT_EQ(static_cast<int>(c.constraints.size()), now.num_constraints());
  auto phase_of = [](const std::string& name) { return name.substr(0, name.find('\'', 7) + 1); };
  // A row's name without its time (p2 starts at 0.5 s in the earlier horizon, at 0 now) and
  // where its term was declared (another line of the file).
  auto timeless = [](const std::string& name) {
    return std::regex_replace(name, std::regex(R"( \(t = [^)]*\)| at [^']*)"), "");
  };
  int vars = 0, rows = 0;
  for (int i = 0; i < now.num_variables(); ++i) {
    // Only p2 is alike in both (p3 has another mesh, p4 is new).
    EXPECT_EQ(c.variables[i] >= 0, phase_of(now.variable_name(i)) == "phase 'p2'")
        << now.variable_name(i);
    if (c.variables[i] < 0) continue;
    ++vars;
    EXPECT_EQ(now.variable_name(i), earlier.variable_name(c.variables[i]));
  }
  for (int j = 0; j < now.num_constraints(); ++j) {
    if (c.constraints[j] < 0) continue;
    ++rows;
    EXPECT_EQ(timeless(now.constraint_name(j)),
              timeless(earlier.constraint_name(c.constraints[j])));
    EXPECT_EQ(phase_of(now.constraint_name(j)), "phase 'p2'") << now.constraint_name(j);
  }
  // p2's variables: 2 segments of degree 3 (6 more state nodes, 6 control nodes) and its
  // start state; its rows: 6 collocation points of 2 defects and 1 path constraint. The
  // linkage p2 -> p3 has no counterpart: p3 differs.
  EXPECT_EQ(vars, 7 * 2 + 6 * 1);
  EXPECT_EQ(rows, 6 * 3);

  // The same problem again: everything corresponds, to itself.
  const LgrTranscription same(b.problem, &now);
  const LgrTranscription::Correspondence id = same.correspondence(now);
  for (int i = 0; i < now.num_variables(); ++i) EXPECT_EQ(id.variables[i], i);
  for (int j = 0; j < now.num_constraints(); ++j) EXPECT_EQ(id.constraints[j], j);
}

// A Lie-group problem in each formulation: two phases on SO(3) x R^3 and SE(3) x R^6.
std::string lie_problem(const std::string& ode) {
  return R"(
tangent_ode: )" +
         ode + R"(
phases:
  - name: turn
    dynamics: {type: rigid_body_attitude, inertia: [1, 2, 3]}
    segments: 2
    degree: 3
    control_degree: 2
    duration: {lower: 0.5, upper: 3, guess: 1.2}
    initial_state: [1, 0, 0, 0, 0.1, 0.2, 0.3]
    running_cost: {type: quadratic, control_weights: [1, 1, 1], state_weights: [1, 1, 1, 0.5, 0.5, 0.5], state_reference: [0.5, 0.5, 0.5, 0.5, 0, 0, 0]}
    terminal_cost: {type: quadratic, weights: [1, 2, 3, 0, 0, 0], reference: [0, 1, 0, 0, 0, 0, 0]}
    jump: {type: affine, matrix: [[0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0, 0], [0, 0, 0, 1, 0, 0, 0], [0, 0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 0, 1], [0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0]]}
  - name: fly
    dynamics: {type: free_flyer, mass: 2, inertia: [1, 2, 3]}
    segments: 2
    degree: 3
    duration: 0.7
    running_cost: {type: quadratic, control_weights: 1, state_weights: 0.3}
)";
}

TEST(Transcription, LieGroupDerivativesMatchFiniteDifferencesInEveryFormulation) {
  for (const char* ode : {"exact", "first_order", "normalized"}) {
    SCOPED_TRACE(ode);
    expect_derivatives_near_the_guess(lie_problem(ode));
  }
}

TEST(Transcription, QuadraticCostsAreLeastSquaresResiduals) {
  PluginHost host;
  // All costs quadratic: f = 1/2 |r|^2 exactly.
  ProblemFile lqr = load_problem_file(testing::SourcePath("examples/lqr_fixed_end.yaml"), host);
  LgrTranscription nlp(lqr.problem);
  std::vector<double> x(nlp.num_variables());
  nlp.initial_point(x.data());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += 0.01 * static_cast<double>(i % 7);
  ASSERT_GT(nlp.num_residuals(), 0);
  std::vector<double> r(nlp.num_residuals());
  ASSERT_TRUE(nlp.residuals(x.data(), r.data()));
  double half_sq = 0, f = 0;
  for (double v : r) half_sq += 0.5 * v * v;
  ASSERT_TRUE(nlp.objective(x.data(), &f));
  EXPECT_NEAR(f, half_sq, 1e-13 * std::max(1.0, f));

  // Mixed costs and a free duration: the residual Jacobian against differences.
  ProblemFile rich = testing::LoadProblem(kRichProblem, host);
  LgrTranscription rnlp(rich.problem);
  std::vector<double> y(rnlp.num_variables());
  rnlp.initial_point(y.data());
  const int nr = rnlp.num_residuals(), nnz = rnlp.residual_jacobian_nonzeros();
  ASSERT_GT(nr, 0);
  std::vector<int> rows(nnz), cols(nnz);
  std::vector<double> vals(nnz);
  rnlp.residual_jacobian_structure(rows.data(), cols.data());
  ASSERT_TRUE(rnlp.residual_jacobian(y.data(), vals.data()));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nr, rnlp.num_variables());
  for (int k = 0; k < nnz; ++k) J(rows[k], cols[k]) += vals[k];
  std::vector<double> rp(nr), rm(nr), yp = y;
  const double h = 1e-6;
  for (int c = 0; c < rnlp.num_variables(); ++c) {
    yp = y;
    yp[c] += h;
    ASSERT_TRUE(rnlp.residuals(yp.data(), rp.data()));
    yp[c] -= 2 * h;
    ASSERT_TRUE(rnlp.residuals(yp.data(), rm.data()));
    for (int i = 0; i < nr; ++i)
      EXPECT_NEAR(J(i, c), (rp[i] - rm[i]) / (2 * h), 1e-6 * std::max(1.0, std::fabs(J(i, c))))
          << "residual " << i << " / " << rnlp.variable_name(c);
  }
}

TEST(Transcription, HessianStructureIsLowerTriangularWithoutDuplicates) {
  PluginHost host;
  ProblemFile pf = testing::LoadProblem(kRichProblem, host);
  LgrTranscription nlp(pf.problem);
  const int nnz = nlp.hessian_nonzeros();
  std::vector<int> r(nnz), c(nnz);
  nlp.hessian_structure(r.data(), c.data());
  std::set<std::pair<int, int>> seen;
  for (int k = 0; k < nnz; ++k) {
    EXPECT_GE(r[k], c[k]);
    EXPECT_TRUE(seen.insert({r[k], c[k]}).second) << "duplicate entry " << r[k] << "," << c[k];
  }
  const int jnz = nlp.jacobian_nonzeros();
  std::vector<int> jr(jnz), jc(jnz);
  nlp.jacobian_structure(jr.data(), jc.data());
  std::set<std::pair<int, int>> jseen;
  for (int k = 0; k < jnz; ++k) {
    EXPECT_TRUE(jseen.insert({jr[k], jc[k]}).second);
    EXPECT_LT(jr[k], nlp.num_constraints());
    EXPECT_LT(jc[k], nlp.num_variables());
  }
}

TEST(Transcription, FixedStatesBecomeBoundsAndTheGuessInterpolatesThem) {
  PluginHost host;
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/bryson_denham.yaml"), host);
  LgrTranscription nlp(pf.problem);
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::vector<double> xl(n), xu(n), gl(m), gu(m), x0(n);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  nlp.initial_point(x0.data());
  // First knot (0, 1, 0) fixed; last knot x1 = 0, x2 = -1 fixed, the cost state free.
  EXPECT_EQ(xl[0], 0.0);
  EXPECT_EQ(xu[0], 0.0);
  EXPECT_EQ(xl[1], xu[1]);
  const Trajectory t = nlp.collocation_trajectory(x0.data());
  EXPECT_DOUBLE_EQ(t.phases[0].x.front()[1], 1.0);
  EXPECT_DOUBLE_EQ(t.phases[0].x.back()[1], -1.0);
  EXPECT_EQ(nlp.counts().boundary_constraints, 0);  // no equality rows needed on R^n
}

// The message of the Error f throws, or "" if it returns.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// An MPC's feedback: a new measured start changes the bounds of the first knot exactly as a
// transcription of the changed problem would have them, in the same reference chart.
TEST(Transcription, SetFixedStateGivesTheBoundsOfTheChangedProblem) {
  PluginHost host;
  ProblemFile pf = testing::LoadProblem(lie_problem("exact"), host);
  // One chart for both: without a reference the guess at the start, so the start, sets it.
  pf.problem.phases[0].reference = {1, 0, 0, 0, 0.1, 0.2, 0.3};
  const std::size_t i = testing::StartStateIndex(pf.problem);
  const std::vector<double> value = {std::cos(0.3), 0, 0, std::sin(0.3), -0.2, 0.4, 0.1};
  Problem moved = pf.problem;
  moved.fixed_states[i].value = value;
  LgrTranscription before(pf.problem), changed(pf.problem), fresh(moved);
  changed.set_fixed_state(i, value);
  const int n = fresh.num_variables(), m = fresh.num_constraints();
  auto bounds_of = [&](const LgrTranscription& t) {
    std::vector<double> b(2 * n + 2 * m);
    t.bounds(b.data(), b.data() + n, b.data() + 2 * n, b.data() + 2 * n + m);
    return b;
  };
  const std::vector<double> b = bounds_of(changed), b_fresh = bounds_of(fresh);
  ASSERT_EQ(b.size(), b_fresh.size());
  for (std::size_t k = 0; k < b.size(); ++k)
    if (b[k] != b_fresh[k])
      EXPECT_NEAR(b[k], b_fresh[k], 1e-15) << "bound " << k;  // infinities equal
  EXPECT_NE(b, bounds_of(before)) << "the bounds did not change";
  std::vector<double> x(n);
  changed.initial_point(x.data());
  int fixed = 0;
  for (int k = 0; k < n; ++k)
    if (b[k] == b[n + k]) {
      EXPECT_EQ(x[k], b[k]) << "variable " << k;
      ++fixed;
    }
  EXPECT_EQ(fixed, 6);  // the start's tangent: rotation and angular velocity
  EXPECT_EQ(changed.problem().fixed_states[i].value, value);

  const auto refused = [&](LgrTranscription& t, std::size_t index, const std::vector<double>& v,
                           const std::string& part) {
    const std::string e = error_of([&] { t.set_fixed_state(index, v); });
    EXPECT_NE(e.find(part), std::string::npos) << "'" << e << "' lacks '" << part << "'";
  };
  refused(changed, pf.problem.fixed_states.size(), value, "there is no fixed state");
  refused(changed, i, {1, 0, 0}, "has 7 entries, got 3");
  std::vector<double> freed = value;
  freed[4] = std::nan("");
  refused(changed, i, freed, "would change between free and fixed");
  const ProblemFile rich = testing::LoadProblem(kRichProblem, host);
  LgrTranscription bounded(rich.problem);
  refused(bounded, testing::StartStateIndex(rich.problem), {5.0, 0.0}, "violates the state bounds");
}

struct ClockCost : RunningCostT<ClockCost> {
  bool time_varying() const override { return true; }
  template <class T>
  T eval(double t, const T*, const T* u) const {
    return t * u[0] * u[0];
  }
};

TEST(Transcription, RefusesTimeVaryingTermsWithFreeDurations) {
  PluginHost host;
  ProblemFile pf = load_problem_file(testing::SourcePath("examples/two_phase_jump.yaml"), host);
  pf.problem.phases[1].running_costs.push_back({"clock", std::make_shared<ClockCost>()});
  try {
    LgrTranscription nlp(pf.problem);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("time-varying"), std::string::npos) << e.what();
  }
}

// The taped sparsity comes from recordings near the guess. A branch on a value that the
// solver crosses later is followed: with other operations on the same variables the
// evaluation goes on; with an output that uses a variable it did not use, the evaluation
// fails and says what to do, and dense_forward evaluates the same point.
TEST(Transcription, ABranchOutsideTheDetectedSparsityIsReportedNotDropped) {
  PluginHost host;
  host.load_library(std::string(GALILEO_TEST_PLUGIN_DIR) + "/test_nan_dynamics.so");
  auto text = [](bool same) {
    return std::string(R"(
phases:
  - dynamics: {type: branch_above, threshold: 5.0, same_sparsity: )") +
           (same ? "true" : "false") + R"(}
    segments: 2
    degree: 3
    duration: 1.0
    initial_state: [0]
    running_cost: {type: quadratic, control_weights: [1]}
)";
  };
  for (const bool same : {true, false}) {
    const ProblemFile pf = testing::LoadProblem(text(same), host);
    LgrTranscription taped(pf.problem);
    LgrTranscription::Options o;
    o.derivatives = DerivativeStrategy::kDenseForward;
    LgrTranscription dense(pf.problem, o);
    std::vector<double> x(taped.num_variables(), 0.5), lambda(taped.num_constraints(), 1.0);
    std::vector<double> jac(taped.jacobian_nonzeros()), hess(taped.hessian_nonzeros());
    ASSERT_TRUE(taped.jacobian(x.data(), jac.data())) << taped.failure_message();
    // Past the threshold, beyond where the sparsity was detected.
    for (double& v : x) v = 7.0;
    std::vector<double> dense_jac(dense.jacobian_nonzeros());
    EXPECT_TRUE(dense.jacobian(x.data(), dense_jac.data()));
    if (same) {
      EXPECT_TRUE(taped.jacobian(x.data(), jac.data())) << taped.failure_message();
      EXPECT_TRUE(taped.hessian(x.data(), 1.0, lambda.data(), hess.data()))
          << taped.failure_message();
    } else {
      EXPECT_FALSE(taped.jacobian(x.data(), jac.data()));
      const std::string why = taped.failure_message();
      EXPECT_NE(why.find("did not depend on where the sparsity was detected"), std::string::npos)
          << why;
      EXPECT_NE(why.find("collocation point"), std::string::npos) << why;
      EXPECT_NE(why.find("dense_forward"), std::string::npos) << why;
    }
  }
}

}  // namespace
}  // namespace galileo
