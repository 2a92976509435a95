// The LGR transcription's stage structure, and one SQP subproblem condensed stage by stage,
// solved by the interior-point method and expanded, against the same Newton-KKT system
// assembled densely over all variables and constraints and solved by LU.
#include "galileo/qp/stage_condenser.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <map>
#include <set>

#include "galileo/core/transcription.hpp"
#include "galileo/qp/ocp_ipm.hpp"
#include "ocp_qp_fixtures.hpp"
#include "testing/testing.hpp"

namespace galileo::qp {
namespace {

struct Loaded {
  PluginHost host;
  ProblemFile pf;
  std::unique_ptr<LgrTranscription> nlp;
  explicit Loaded(const std::string& yaml) : pf(::galileo::testing::LoadProblem(yaml, host)) {
    nlp = std::make_unique<LgrTranscription>(pf.problem);
  }
};

TEST(StageStructure, CoversEveryVariableOnceInTimeOrder) {
  Loaded l(qp::testing::kTwoPhases);
  StageStructure s;
  std::string why;
  ASSERT_TRUE(l.nlp->stage_structure(&s, &why)) << why;
  // Segments 3 + 2, a linkage stage after phase a and the final knot.
  ASSERT_EQ(s.stages.size(), 7u);
  const int ndx = 2, nu = 1;
  for (int k : {0, 1, 2, 4, 5}) {
    const int d = k < 3 ? 4 : 3;
    EXPECT_EQ(s.stages[k].state.size(), std::size_t(ndx)) << k;
    EXPECT_EQ(s.stages[k].controls.size(), std::size_t(d * nu)) << k;
    EXPECT_EQ(s.stages[k].interior.size(), std::size_t((d - 1) * ndx)) << k;
    EXPECT_EQ(s.stages[k].transition.size(), std::size_t(d * ndx)) << k;
  }
  EXPECT_TRUE(s.stages[3].controls.empty());
  EXPECT_EQ(s.stages[3].transition.size(), std::size_t(ndx));  // the jump into phase b
  EXPECT_TRUE(s.stages[6].transition.empty());
  std::set<int> vars;
  int last = -1;
  for (const auto& st : s.stages) {
    for (const auto* list : {&st.state, &st.controls, &st.interior})
      for (int v : *list) EXPECT_TRUE(vars.insert(v).second) << "variable " << v << " twice";
    EXPECT_GT(st.state.front(), last) << "stages out of time order";
    last = st.state.front();
  }
  EXPECT_EQ(static_cast<int>(vars.size()), l.nlp->num_variables());
  // Transition rows are the defects and the linkage: equalities.
  std::vector<double> xl(l.nlp->num_variables()), xu(xl.size()), gl(l.nlp->num_constraints()),
      gu(gl.size());
  l.nlp->bounds(xl.data(), xu.data(), gl.data(), gu.data());
  for (const auto& st : s.stages)
    for (int r : st.transition) EXPECT_EQ(gl[r], gu[r]) << l.nlp->constraint_name(r);
}

TEST(StageStructure, IsRefusedWhereStagesWouldCouple) {
  for (const char* file : {"examples/brachistochrone.yaml", "examples/two_phase_jump.yaml"}) {
    PluginHost host;
    ProblemFile pf = load_problem_file(::galileo::testing::SourcePath(file), host);
    LgrTranscription nlp(pf.problem);
    StageStructure s;
    std::string why;
    EXPECT_FALSE(nlp.stage_structure(&s, &why)) << file;
    EXPECT_NE(why.find("duration is free"), std::string::npos) << why;
  }
}

// Both phases with controls of degree 2: each segment's control nodes include both knots'.
std::string below_state_degree() {
  std::string yaml = qp::testing::kTwoPhases;
  for (const char* d : {"    degree: 4\n", "    degree: 3\n"}) {
    const std::size_t at = yaml.find(d) + std::string(d).size();
    yaml.insert(at, "    control_degree: 2\n");
  }
  return yaml;
}

// With control_degree below degree, the control node two segments share is a control of the
// first and carried in the state of the second, at its end; nothing else is listed twice.
TEST(StageStructure, CarriesTheControlNodeTwoSegmentsShare) {
  Loaded l(below_state_degree());
  StageStructure s;
  std::string why;
  ASSERT_TRUE(l.nlp->stage_structure(&s, &why)) << why;
  ASSERT_EQ(s.stages.size(), 7u);
  const int ndx = 2, nu = 1, du = 2;
  for (int k : {0, 1, 2, 4, 5}) {
    const bool first = k == 0 || k == 4;
    const int d = k < 3 ? 4 : 3;
    EXPECT_EQ(s.stages[k].state.size(), std::size_t(first ? ndx : ndx + nu)) << k;
    EXPECT_EQ(s.stages[k].controls.size(), std::size_t((first ? du + 1 : du) * nu)) << k;
    EXPECT_EQ(s.stages[k].interior.size(), std::size_t((d - 1) * ndx)) << k;
    EXPECT_EQ(s.stages[k].transition.size(), std::size_t(d * ndx)) << k;
    if (!first) EXPECT_EQ(s.stages[k].state.back(), s.stages[k - 1].controls.back()) << k;
  }
  for (int k : {3, 6}) EXPECT_EQ(s.stages[k].state.size(), std::size_t(ndx)) << k;
  std::map<int, int> seen;
  for (const auto& st : s.stages)
    for (const auto* list : {&st.state, &st.controls, &st.interior})
      for (int v : *list) ++seen[v];
  EXPECT_EQ(static_cast<int>(seen.size()), l.nlp->num_variables());
  int twice = 0;
  for (const auto& [v, count] : seen) {
    EXPECT_LE(count, 2) << l.nlp->variable_name(v);
    twice += count == 2;
  }
  EXPECT_EQ(twice, 2 + 1);  // phase a's two inner knots, phase b's one
}

// At a perturbed initial point, the Newton-KKT system of the NLP with the exact Hessian at
// multipliers lambda0: [H A^T; A 0] (dx, lambda) = -(grad, g - target), with A the rows of
// the equalities (every constraint here, and the fixed variables).
void expect_dense_kkt_step(const std::string& yaml) {
  Loaded l(yaml);
  Nlp& nlp = *l.nlp;
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::vector<double> xl(n), xu(n), gl(m), gu(m);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  testing::Linearization lin;
  ASSERT_TRUE(testing::linearize(nlp, true, &lin));
  const std::vector<double>&x = lin.x, &grad = lin.grad, &g = lin.g, &jac = lin.jac,
        &hess = lin.hess;

  StageStructure s;
  std::string why;
  ASSERT_TRUE(nlp.stage_structure(&s, &why)) << why;
  StageCondenser cond(nlp, s);
  OcpQp qp;
  ASSERT_TRUE(cond.condense(x.data(), grad.data(), g.data(), jac.data(), hess.data(), &qp, &why))
      << why;
  OcpIpm::Options o;
  o.tol_stationarity = o.tol_feasibility = o.tol_complementarity = 1e-12;
  OcpIpm ipm(qp, o);
  OcpQpSolution qs;
  const OcpIpm::Summary r = ipm.solve(qp, &qs);
  ASSERT_EQ(r.status, OcpIpm::Status::kSolved) << r.message;
  std::vector<double> dx(n), lam(m), blam(n);
  cond.expand(qs, dx.data(), lam.data(), blam.data());

  // Dense reference. Only the fixed variables' bounds are active; the path rows are not.
  std::vector<int> rows, cols;
  rows.resize(jac.size());
  cols.resize(jac.size());
  nlp.jacobian_structure(rows.data(), cols.data());
  std::vector<int> hr(hess.size()), hc(hess.size());
  nlp.hessian_structure(hr.data(), hc.data());
  std::vector<int> eq_rows, fixed;
  for (int j = 0; j < m; ++j)
    if (gl[j] == gu[j]) eq_rows.push_back(j);
  for (int i = 0; i < n; ++i)
    if (xl[i] == xu[i]) fixed.push_back(i);
  const int me = static_cast<int>(eq_rows.size()), mf = static_cast<int>(fixed.size());
  ASSERT_LT(me, m) << "the path constraint rows are missing";
  std::vector<int> eq_index(m, -1);
  for (int e = 0; e < me; ++e) eq_index[eq_rows[e]] = e;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + me + mf, n + me + mf);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + me + mf);
  for (std::size_t t = 0; t < hess.size(); ++t) {
    K(hr[t], hc[t]) += hess[t];
    if (hr[t] != hc[t]) K(hc[t], hr[t]) += hess[t];
  }
  for (std::size_t t = 0; t < jac.size(); ++t) {
    const int e = eq_index[rows[t]];
    if (e < 0) continue;
    K(n + e, cols[t]) += jac[t];
    K(cols[t], n + e) += jac[t];
  }
  for (int f = 0; f < mf; ++f) K(n + me + f, fixed[f]) = K(fixed[f], n + me + f) = 1.0;
  for (int i = 0; i < n; ++i) rhs[i] = -grad[i];
  for (int e = 0; e < me; ++e) rhs[n + e] = -(g[eq_rows[e]] - gl[eq_rows[e]]);
  for (int f = 0; f < mf; ++f) rhs[n + me + f] = xl[fixed[f]] - x[fixed[f]];
  const Eigen::VectorXd ref = K.fullPivLu().solve(rhs);
  ASSERT_LT((K * ref - rhs).lpNorm<Eigen::Infinity>(), 1e-9);

  double step_err = 0.0, step_size = 0.0, lam_err = 0.0, lam_size = 0.0;
  for (int i = 0; i < n; ++i) {
    step_err = std::max(step_err, std::fabs(dx[i] - ref[i]));
    step_size = std::max(step_size, std::fabs(ref[i]));
  }
  for (int e = 0; e < me; ++e) {
    lam_err = std::max(lam_err, std::fabs(lam[eq_rows[e]] - ref[n + e]));
    lam_size = std::max(lam_size, std::fabs(ref[n + e]));
  }
  for (int j = 0; j < m; ++j)
    if (eq_index[j] < 0) EXPECT_NEAR(lam[j], 0.0, 1e-9) << "inactive " << nlp.constraint_name(j);
  for (int f = 0; f < mf; ++f) {
    lam_err = std::max(lam_err, std::fabs(blam[fixed[f]] - ref[n + me + f]));
  }
  EXPECT_GT(step_size, 1e-3);
  EXPECT_GT(lam_size, 1e-3);
  // The IPM holds fixed variables as equalities regularized by 1e-8 (ocp_ipm.hpp).
  EXPECT_LT(step_err, 1e-7 * (1 + step_size)) << "step size " << step_size;
  EXPECT_LT(lam_err, 1e-6 * (1 + lam_size)) << "multiplier size " << lam_size;
}

TEST(StageCondenser, GivesTheStepAndMultipliersOfTheDenseKktSystem) {
  expect_dense_kkt_step(qp::testing::kTwoPhases);
}

// The carried control nodes: a control of one stage, copied into the next one's state.
TEST(StageCondenser, GivesTheDenseKktSystemsStepWithControlsBelowTheStateDegree) {
  expect_dense_kkt_step(below_state_degree());
}

// An NLP whose Jacobian and Hessian list every triplet twice, each copy with half its value:
// repeated triplets sum (Ipopt's convention), so it is the same NLP.
class Repeated final : public ForwardingNlp {
 public:
  using ForwardingNlp::ForwardingNlp;
  int jacobian_nonzeros() const override { return 2 * inner().jacobian_nonzeros(); }
  void jacobian_structure(int* r, int* c) const override {
    twice(inner().jacobian_nonzeros(), r, c, false);
  }
  int hessian_nonzeros() const override { return 2 * inner().hessian_nonzeros(); }
  void hessian_structure(int* r, int* c) const override {
    twice(inner().hessian_nonzeros(), r, c, true);
  }
  // Values of the inner NLP's triplets, halved into both copies.
  static std::vector<double> halved(const std::vector<double>& v) {
    std::vector<double> out(2 * v.size());
    for (std::size_t t = 0; t < v.size(); ++t) out[t] = out[v.size() + t] = 0.5 * v[t];
    return out;
  }

 private:
  void twice(int nnz, int* r, int* c, bool hessian) const {
    hessian ? inner().hessian_structure(r, c) : inner().jacobian_structure(r, c);
    std::copy(r, r + nnz, r + nnz);
    std::copy(c, c + nnz, c + nnz);
  }
};

double largest_difference(const OcpQp& a, const OcpQp& b) {
  double d = 0.0;
  const auto diff = [&](const auto& x, const auto& y) {
    if (x.size() > 0) d = std::max(d, (x - y).cwiseAbs().maxCoeff());
  };
  for (std::size_t k = 0; k < a.stages.size(); ++k) {
    const OcpQpStage &p = a.stages[k], &q = b.stages[k];
    for (auto [x, y] : {std::pair{&p.Q, &q.Q},
                        {&p.S, &q.S},
                        {&p.R, &q.R},
                        {&p.A, &q.A},
                        {&p.B, &q.B},
                        {&p.C, &q.C},
                        {&p.D, &q.D}})
      diff(*x, *y);
    for (auto [x, y] :
         {std::pair{&p.q, &q.q}, {&p.r, &q.r}, {&p.b, &q.b}, {&p.lg, &q.lg}, {&p.ug, &q.ug}})
      diff(*x, *y);
  }
  return d;
}

// The condenser fills its stage blocks from the triplets without zeroing them first (the
// first triplet into an entry assigns it): repeated triplets must still sum, and a second
// linearization must not keep anything of the first.
TEST(StageCondenser, SumsRepeatedTripletsAndKeepsNothingOfTheLastLinearization) {
  Loaded l(qp::testing::kTwoPhases);
  Nlp& nlp = *l.nlp;
  testing::Linearization lin;
  ASSERT_TRUE(testing::linearize(nlp, true, &lin));
  StageStructure s;
  std::string why;
  ASSERT_TRUE(nlp.stage_structure(&s, &why)) << why;
  Repeated repeated(nlp);
  StageCondenser twice(repeated, s);  // kept across the linearizations
  for (double scale : {1.0, 1.7}) {
    StageCondenser plain(nlp, s);
    std::vector<double> jac = lin.jac, hess = lin.hess;
    for (double& v : jac) v *= scale;
    for (double& v : hess) v *= scale * scale;
    OcpQp a, b;
    ASSERT_TRUE(plain.condense(lin.x.data(), lin.grad.data(), lin.g.data(), jac.data(), hess.data(),
                               &a, &why))
        << why;
    ASSERT_TRUE(twice.condense(lin.x.data(), lin.grad.data(), lin.g.data(),
                               Repeated::halved(jac).data(), Repeated::halved(hess).data(), &b,
                               &why))
        << why;
    ASSERT_EQ(a.stages.size(), b.stages.size());
    EXPECT_LT(largest_difference(a, b), 1e-10) << "scale " << scale;
  }
}

}  // namespace
}  // namespace galileo::qp
