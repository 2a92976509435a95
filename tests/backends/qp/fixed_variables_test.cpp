// Eliminating the variables a stage QP fixes by equal bounds: the reduced QP's solution,
// expanded, is the full QP's (solved with the fixed entries kept as equality rows), and it
// meets the full QP's KKT conditions itself, on random feasible QPs with stages whose
// controls are all fixed, none or some, fixed initial and later states, a stage whose states
// are all fixed, general rows and bounds.
#include "galileo/qp/fixed_variables.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "galileo/core/constants.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/transcription.hpp"
#include "galileo/qp/stage_condenser.hpp"
#include "testing/testing.hpp"
#include "galileo/qp/ocp_ipm.hpp"
#include "ocp_qp_fixtures.hpp"

namespace galileo::qp {
namespace {

// Fixes entries of qp to the feasible point f (so it stays feasible), per stage all
// controls, none or each with probability 1/2; with `states`, the states of stages 1, 4, ...
// likewise (never every state of every stage).
void fix_entries(std::mt19937& rng, const OcpQpSolution& f, bool states, OcpQp* qp) {
  std::uniform_int_distribution<int> mode(0, 3);
  std::bernoulli_distribution half(0.5);
  for (int k = 0; k <= qp->horizon(); ++k) {
    OcpQpStage& s = qp->stages[k];
    const int mu = mode(rng), mx = states ? mode(rng) : 0;
    for (int i = 0; i < s.nu(); ++i)
      if (mu == 1 || (mu == 2 && half(rng))) s.lbu[i] = s.ubu[i] = f.u[k][i];
    for (int i = 0; i < s.nx(); ++i)
      if ((mx == 1 && k % 3 == 1) || (mx == 2 && half(rng))) s.lbx[i] = s.ubx[i] = f.x[k][i];
  }
}

// The random QPs put some bounds and rows exactly at the feasible point f. Where fixed
// entries then pin a free one (a state the fixed entries of the stage before determine),
// such a bound leaves the reduced QP no interior, which an interior-point method needs (the
// full QP's regularized equality rows give it one). Those sides move 0.05 away from f.
void keep_an_interior(const OcpQpSolution& f, OcpQp* qp) {
  auto away = [](double v, double* lo, double* hi) {
    if (*lo == *hi) return;
    if (*lo == v) *lo -= 0.05;
    if (*hi == v) *hi += 0.05;
  };
  for (int k = 0; k <= qp->horizon(); ++k) {
    OcpQpStage& s = qp->stages[k];
    for (int i = 0; i < s.nu(); ++i) away(f.u[k][i], &s.lbu[i], &s.ubu[i]);
    for (int i = 0; i < s.nx(); ++i) away(f.x[k][i], &s.lbx[i], &s.ubx[i]);
    const Eigen::VectorXd rows = s.C * f.x[k] + s.D * f.u[k];
    for (int i = 0; i < s.ng(); ++i) away(rows[i], &s.lg[i], &s.ug[i]);
  }
}

double largest_difference(const std::vector<Eigen::VectorXd>& a,
                          const std::vector<Eigen::VectorXd>& b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].size() > 0) d = std::max(d, (a[k] - b[k]).lpNorm<Eigen::Infinity>());
  return d;
}

double largest(const std::vector<Eigen::VectorXd>& a) {
  double d = 1.0;
  for (const Eigen::VectorXd& v : a)
    if (v.size() > 0) d = std::max(d, v.lpNorm<Eigen::Infinity>());
  return d;
}

struct Solved {
  OcpIpm::Summary full_summary;
  OcpQpSolution full, expanded;
  int fixed = 0;
};

// The full QP (fixed entries as equality rows) and the reduced one, expanded.
Solved solve_both(const OcpQp& qp, const char* where) {
  Solved out;
  OcpIpm::Options o = testing::tight();
  o.tol_stationarity = 1e-10;
  o.tol_feasibility = o.tol_complementarity = 1e-12;
  o.max_iterations = 200;
  OcpIpm full_ipm(qp, o);
  out.full_summary = full_ipm.solve(qp, &out.full);
  FixedVariables elim(qp);
  EXPECT_TRUE(elim.matches(qp)) << where;
  elim.reduce(qp);
  EXPECT_TRUE(elim.reduced().check().empty()) << where << ": " << elim.reduced().check();
  EXPECT_LT(elim.constant_violation(), 1e-12) << where;
  OcpIpm reduced_ipm(elim.reduced(), o);
  OcpQpSolution reduced;
  const OcpIpm::Summary rs = reduced_ipm.solve(elim.reduced(), &reduced);
  EXPECT_EQ(rs.status, OcpIpm::Status::kSolved) << where << ": " << rs.message;
  elim.expand(qp, reduced, &out.expanded);
  EXPECT_TRUE(out.expanded.fits(qp)) << where;
  out.fixed = elim.num_fixed();
  return out;
}

// Fixed states anywhere, whole stages fixed: dependent equalities, whose multipliers are
// not unique. The expanded point is a KKT point of the full QP and its (u, x) the full QP's.
TEST(FixedVariables, TheExpandedSolutionSolvesTheFullQp) {
  std::mt19937 rng(7);
  int compared = 0, fixed = 0;
  for (int c = 0; c < 120; ++c) {
    OcpQpSolution f;
    OcpQp qp = testing::random_feasible_qp(rng, c % 2 == 0, &f);
    fix_entries(rng, f, true, &qp);
    keep_an_interior(f, &qp);
    const std::string where = "QP " + std::to_string(c);
    const Solved s = solve_both(qp, where.c_str());
    EXPECT_LT(testing::kkt_violation(qp, s.expanded), 1e-9) << where;
    fixed += s.fixed;
    if (s.full_summary.status != OcpIpm::Status::kSolved) continue;
    ++compared;
    // (u, x) are unique (the cost is strictly convex); both solves stop at their tolerance.
    EXPECT_LT(largest_difference(s.expanded.u, s.full.u), 2e-8 * largest(s.full.u)) << where;
    EXPECT_LT(largest_difference(s.expanded.x, s.full.x), 2e-8 * largest(s.full.x)) << where;
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(fixed, 500);
}

// Only the fixed entries bound: the rest is an equality-constrained QP.
void drop_inequalities(OcpQp* qp) {
  for (OcpQpStage& s : qp->stages) {
    for (int i = 0; i < s.nu(); ++i)
      if (s.lbu[i] != s.ubu[i]) s.lbu[i] = -kInfinity, s.ubu[i] = kInfinity;
    for (int i = 0; i < s.nx(); ++i)
      if (s.lbx[i] != s.ubx[i]) s.lbx[i] = -kInfinity, s.ubx[i] = kInfinity;
    s.lg.setConstant(-kInfinity);
    s.ug.setConstant(kInfinity);
  }
}

// Fixed controls (all of a stage's, none or some) and initial states, as an MPC's QP has
// them: the active rows stay independent, and the multipliers agree too.
TEST(FixedVariables, FixedControlsAndInitialStatesGiveTheFullQpsMultipliers) {
  std::mt19937 rng(5);
  int compared = 0;
  for (int c = 0; c < 240; ++c) {
    OcpQpSolution f;
    OcpQp qp = testing::random_feasible_qp(rng, true, &f);
    fix_entries(rng, f, false, &qp);
    keep_an_interior(f, &qp);
    if (c % 2) drop_inequalities(&qp);
    const std::string where = "QP " + std::to_string(c);
    const Solved s = solve_both(qp, where.c_str());
    if (s.full_summary.status != OcpIpm::Status::kSolved) continue;
    ++compared;
    // Equality-constrained, both solves are exact up to rounding; with inequalities both
    // interior-point solves stop at their tolerance (observed: 2e-12 and 5e-9).
    const double tol = c % 2 ? 1e-9 : 1e-7;
    EXPECT_LT(testing::kkt_violation(qp, s.expanded), 1e-9) << where;
    for (auto [name, a, b] : {std::tuple{"u", &s.expanded.u, &s.full.u},
                              {"x", &s.expanded.x, &s.full.x},
                              {"pi", &s.expanded.pi, &s.full.pi},
                              {"lam_u", &s.expanded.lam_u, &s.full.lam_u},
                              {"lam_x", &s.expanded.lam_x, &s.full.lam_x},
                              {"lam_g", &s.expanded.lam_g, &s.full.lam_g}})
      EXPECT_LT(largest_difference(*a, *b), tol * largest(*b)) << where << ": " << name;
  }
  EXPECT_GT(compared, 200);
}

// Real QPs: the condensed linearizations of transcribed problems (fixed initial states,
// bounds, path constraints), their stage blocks shifted to be convex.
TEST(FixedVariables, CondensedTranscriptionsGiveTheFullQpsSolution) {
  int compared = 0;
  for (const char* name : {"van_der_pol", "hypersensitive", "bryson_denham", "lqr_fixed_end"}) {
    SCOPED_TRACE(name);
    PluginHost host;
    ProblemFile pf = load_problem_file(
        ::galileo::testing::SourcePath(std::string("examples/") + name + ".yaml"), host);
    LgrTranscription nlp(pf.problem);
    testing::Linearization lin;
    ASSERT_TRUE(testing::linearize(nlp, true, &lin));
    StageStructure structure;
    std::string why;
    ASSERT_TRUE(nlp.stage_structure(&structure, &why)) << why;
    StageCondenser cond(nlp, structure);
    OcpQp qp;
    ASSERT_TRUE(cond.condense(lin.x.data(), lin.grad.data(), lin.g.data(), lin.jac.data(),
                              lin.hess.data(), &qp, &why))
        << why;
    for (OcpQpStage& st : qp.stages) {
      Eigen::MatrixXd H(st.nu() + st.nx(), st.nu() + st.nx());
      H << st.R, st.S, st.S.transpose(), st.Q;
      const double shift = 1.0 - std::min(0.0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                                   H, Eigen::EigenvaluesOnly)
                                                   .eigenvalues()
                                                   .minCoeff());
      st.R += shift * Eigen::MatrixXd::Identity(st.nu(), st.nu());
      st.Q += shift * Eigen::MatrixXd::Identity(st.nx(), st.nx());
    }
    for (bool equalities_only : {false, true}) {
      OcpQp q = qp;
      if (equalities_only) drop_inequalities(&q);
      const Solved s = solve_both(q, name);
      ASSERT_GT(s.fixed, 0);
      ASSERT_EQ(s.full_summary.status, OcpIpm::Status::kSolved) << s.full_summary.message;
      ++compared;
      EXPECT_LT(testing::kkt_violation(q, s.expanded), 1e-9);
      // Equality-constrained, both solves are exact up to rounding (observed 9e-13); with
      // an active state bound (bryson_denham) both interior-point solves stop at their
      // tolerance (observed 9e-13 in a release build, 5e-9 under the sanitizers).
      const double tol = equalities_only ? 1e-9 : 1e-7;
      for (auto [what, a, b] : {std::tuple{"u", &s.expanded.u, &s.full.u},
                                {"x", &s.expanded.x, &s.full.x},
                                {"pi", &s.expanded.pi, &s.full.pi},
                                {"lam_u", &s.expanded.lam_u, &s.full.lam_u},
                                {"lam_x", &s.expanded.lam_x, &s.full.lam_x},
                                {"lam_g", &s.expanded.lam_g, &s.full.lam_g}})
        EXPECT_LT(largest_difference(*a, *b), tol * largest(*b)) << what;
    }
  }
  EXPECT_EQ(compared, 8);
}

TEST(FixedVariables, RestrictTakesTheFreeEntriesExpandPutsBack) {
  std::mt19937 rng(11);
  OcpQpSolution f;
  OcpQp qp = testing::random_feasible_qp(rng, true, &f);
  fix_entries(rng, f, true, &qp);
  FixedVariables elim(qp);
  elim.reduce(qp);
  OcpQpSolution r, full, back;
  r.resize(elim.reduced());
  for (auto* vs : {&r.u, &r.x, &r.pi, &r.lam_u, &r.lam_x, &r.lam_g})
    for (Eigen::VectorXd& v : *vs) v = testing::random_matrix(rng, v.size(), 1);
  elim.expand(qp, r, &full);
  elim.restrict(full, &back);
  for (auto [a, b] : {std::pair{&r.u, &back.u},
                      {&r.x, &back.x},
                      {&r.pi, &back.pi},
                      {&r.lam_u, &back.lam_u},
                      {&r.lam_x, &back.lam_x},
                      {&r.lam_g, &back.lam_g}})
    EXPECT_EQ(largest_difference(*a, *b), 0.0);
  // The fixed entries sit at their values.
  for (int k = 0; k <= qp.horizon(); ++k) {
    for (int i = 0; i < qp.stages[k].nu(); ++i)
      if (qp.stages[k].lbu[i] == qp.stages[k].ubu[i]) EXPECT_EQ(full.u[k][i], qp.stages[k].lbu[i]);
    for (int i = 0; i < qp.stages[k].nx(); ++i)
      if (qp.stages[k].lbx[i] == qp.stages[k].ubx[i]) EXPECT_EQ(full.x[k][i], qp.stages[k].lbx[i]);
  }
}

TEST(FixedVariables, APatternThatMovesKeepsItsSizesOneThatGrowsDoesNot) {
  testing::Sizes z;
  z.N = 3;
  z.nx_min = z.nx_max = 4;
  z.nu_min = z.nu_max = 6;
  std::mt19937 rng(3);
  OcpQp qp = testing::random_lq(rng, z);
  // Stage 0 fixes controls 0-2 (a swinging foot's force), then 3-5: same sizes.
  for (int i = 0; i < 3; ++i) qp.stages[0].lbu[i] = qp.stages[0].ubu[i] = 0.0;
  FixedVariables elim(qp);
  EXPECT_EQ(elim.num_fixed(), 3);
  EXPECT_EQ(elim.reduced().stages[0].nu(), 3);
  OcpQp moved = qp;
  for (int i = 0; i < 6; ++i) {
    moved.stages[0].lbu[i] = i < 3 ? -1.0 : 0.0;
    moved.stages[0].ubu[i] = i < 3 ? 1.0 : 0.0;
  }
  EXPECT_FALSE(elim.matches(moved));
  EXPECT_TRUE(elim.update_pattern(moved));
  EXPECT_TRUE(elim.matches(moved));
  // One more fixed control and a fixed state of stage 2 (a dynamics row of stage 1 becomes a
  // general row there): other sizes.
  moved.stages[0].lbu[0] = moved.stages[0].ubu[0] = 0.5;
  moved.stages[2].lbx[1] = moved.stages[2].ubx[1] = 0.25;
  EXPECT_FALSE(elim.update_pattern(moved));
  EXPECT_EQ(elim.reduced().stages[0].nu(), 2);
  EXPECT_EQ(elim.reduced().stages[1].ng(), qp.stages[1].ng() + 1);
  EXPECT_EQ(elim.reduced().stages[1].b.size(), 3);
  EXPECT_EQ(elim.reduced().stages[2].nx(), 3);
}

}  // namespace
}  // namespace galileo::qp
