// The stage-QP interior-point solver against Ipopt on a few hundred random feasible stage
// QPs (bounds on states and controls, general rows, fixed initial states, equal bounds,
// duplicated rows) and on infeasible ones (both must say so), plus its own KKT conditions,
// warm starts from a nearby QP's multipliers, the unconstrained case (one Newton step) and
// refused input.
#include "galileo/qp/ocp_ipm.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "galileo/core/plugin_host.hpp"
#include "ocp_qp_fixtures.hpp"
#include "testing/test_nlps.hpp"
#include "testing/testing.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::qp {
namespace {

using testing::Sizes;

// The stage QP as a dense Nlp for Ipopt: variables w with the stage bounds, constraints the
// dynamics (E w = -b) and then the general rows.
std::unique_ptr<Nlp> as_nlp(const OcpQp& qp) {
  Eigen::MatrixXd H, E, G;
  Eigen::VectorXd g, e, glo, ghi;
  testing::dense_cost(qp, &H, &g);
  testing::dense_dynamics(qp, &E, &e);
  testing::dense_rows(qp, &G, &glo, &ghi);
  const int n = static_cast<int>(H.rows()), me = static_cast<int>(E.rows()),
            mg = static_cast<int>(G.rows());
  Eigen::MatrixXd J(me + mg, n);
  J << E, G;
  std::vector<double> xl, xu, gl(me + mg), gu(me + mg);
  for (const OcpQpStage& s : qp.stages) {
    for (int i = 0; i < s.nu(); ++i) xl.push_back(s.lbu[i]), xu.push_back(s.ubu[i]);
    for (int i = 0; i < s.nx(); ++i) xl.push_back(s.lbx[i]), xu.push_back(s.ubx[i]);
  }
  for (int i = 0; i < me; ++i) gl[i] = gu[i] = e[i];
  for (int i = 0; i < mg; ++i) gl[me + i] = glo[i], gu[me + i] = ghi[i];
  std::vector<double> x0(n);
  for (int i = 0; i < n; ++i)
    x0[i] = std::isfinite(xl[i]) ? (std::isfinite(xu[i]) ? 0.5 * (xl[i] + xu[i]) : xl[i]) : 0.0;
  ::galileo::testing::SmallNlp::Functions f;
  f.f = [H, g, n](const double* x) {
    const Eigen::Map<const Eigen::VectorXd> v(x, n);
    return 0.5 * v.dot(H * v) + g.dot(v);
  };
  f.grad = [H, g, n](const double* x, double* out) {
    Eigen::Map<Eigen::VectorXd>(out, n) = H * Eigen::Map<const Eigen::VectorXd>(x, n) + g;
  };
  f.g = [J, n](const double* x, double* out) {
    Eigen::Map<Eigen::VectorXd>(out, J.rows()) = J * Eigen::Map<const Eigen::VectorXd>(x, n);
  };
  f.jac = [J](const double*, double* out) {
    for (int r = 0; r < J.rows(); ++r)
      for (int c = 0; c < J.cols(); ++c) out[r * J.cols() + c] = J(r, c);
  };
  f.hess = [H, n](const double*, double sigma, const double*, double* out) {
    Eigen::Map<Eigen::MatrixXd>(out, n, n) = sigma * H;
  };
  return std::make_unique<::galileo::testing::SmallNlp>(n, me + mg, xl, xu, gl, gu, x0, f);
}

TEST(OcpIpm, AgreesWithIpoptOnRandomFeasibleStageQps) {
  PluginHost host;
  auto ipopt = host.make_backend("ipopt", Config::map());
  const SolverOptions io = ::galileo::testing::StrictIpoptOptions(1e-11);
  std::mt19937 rng(17);
  int max_iterations = 0, total_iterations = 0, active = 0, unsolved = 0, disagreements = 0;
  const int count = 300;
  for (int c = 0; c < count; ++c) {
    const OcpQp qp = testing::random_feasible_qp(rng, c % 3 == 0);
    OcpIpm ipm(qp, testing::tight());
    OcpQpSolution sol;
    const OcpIpm::Summary r = ipm.solve(qp, &sol);
    if (r.status != OcpIpm::Status::kSolved) {
      // Allowed rarely (degenerate vertices with multipliers near 1e6), as a status.
      std::printf("QP %d not solved: %s\n", c, r.message.c_str());
      EXPECT_NE(r.status, OcpIpm::Status::kInfeasible) << c;
      ++unsolved;
      continue;
    }
    max_iterations = std::max(max_iterations, r.iterations);
    total_iterations += r.iterations;
    EXPECT_LT(testing::kkt_violation(qp, sol), 1e-8) << c;
    for (int k = 0; k <= qp.horizon(); ++k)
      active += static_cast<int>((sol.lam_u[k].array().abs() > 1e-6).count() +
                                 (sol.lam_x[k].array().abs() > 1e-6).count() +
                                 (sol.lam_g[k].array().abs() > 1e-6).count());
    auto nlp = as_nlp(qp);
    NlpSolution ip;
    const SolverSummary is = ipopt->solve(*nlp, io, &ip);
    ASSERT_TRUE(is.converged()) << "Ipopt on QP " << c << ": " << is.message;
    // Our point is feasible (checked above), so it may cost less than Ipopt's, never more.
    const double scale = 1e-6 * (1 + std::fabs(is.objective));
    EXPECT_LE(r.objective, is.objective + scale) << c;
    const Eigen::VectorXd w = testing::stack(sol);
    const Eigen::Map<const Eigen::VectorXd> wi(ip.x.data(), w.size());
    if (std::fabs(r.objective - is.objective) > scale ||
        (w - wi).lpNorm<Eigen::Infinity>() > 1e-6 * (1 + wi.lpNorm<Eigen::Infinity>())) {
      std::printf("QP %d differs from Ipopt (%s): objective %.12g vs %.12g, solution by %.2e\n", c,
                  is.message.c_str(), r.objective, is.objective,
                  (w - wi).lpNorm<Eigen::Infinity>());
      ++disagreements;
    }
  }
  // Ipopt's scaled stopping test leaves 1e-5 and more on a few degenerate instances, where
  // ours has the lower cost; all others agree within 1e-6.
  EXPECT_LE(disagreements, 5);
  EXPECT_LE(unsolved, 3);
  EXPECT_GT(active, count) << "too few active constraints to exercise the solver";
  EXPECT_LE(max_iterations, 40);
  std::printf(
      "OcpIpm: %d QPs, %d solved in %.1f iterations on average, at most %d; %d active rows\n",
      count, count - unsolved, static_cast<double>(total_iterations) / (count - unsolved),
      max_iterations, active);
}

TEST(OcpIpm, SolvesDegenerateQpsAsIpoptDoes) {
  // x_0 fixed by equal bounds, a control fixed by equal bounds, one equality row on u_0
  // given twice (dependent constraint gradients: LICQ fails), and an inequality row that
  // touches the point the equality forces (active with a zero multiplier, likely).
  PluginHost host;
  auto ipopt = host.make_backend("ipopt", Config::map());
  std::mt19937 rng(19);
  int disagreements = 0, ipopt_unsolved = 0;
  for (int c = 0; c < 30; ++c) {
    Sizes z;
    z.N = std::uniform_int_distribution<int>(3, 8)(rng);
    z.nx_max = 4;
    z.nu_min = 2;
    OcpQp qp = testing::random_lq(rng, z);
    const Eigen::VectorXd x0 = testing::random_matrix(rng, qp.stages[0].nx(), 1);
    qp.stages[0].lbx = qp.stages[0].ubx = x0;
    for (int k = 0; k < qp.horizon(); ++k) {
      OcpQpStage& s = qp.stages[k];
      s.lbu = Eigen::VectorXd::Constant(s.nu(), -2.0);
      s.ubu = Eigen::VectorXd::Constant(s.nu(), 2.0);
    }
    qp.stages[1].lbu[0] = qp.stages[1].ubu[0] = 0.5;
    OcpQpStage& s0 = qp.stages[0];
    const Eigen::RowVectorXd row = testing::random_matrix(rng, 1, s0.nu());
    const double val = 0.3 * row.cwiseAbs().sum();  // reachable inside the box
    s0.C = Eigen::MatrixXd::Zero(3, s0.nx());
    s0.D.resize(3, s0.nu());
    s0.D << row, row, row;
    s0.lg = Eigen::Vector3d(val, val, val);
    s0.ug = Eigen::Vector3d(val, val, kInfinity);
    ASSERT_EQ(qp.check(), "") << c;
    auto nlp = as_nlp(qp);
    NlpSolution ip;
    const SolverSummary is = ipopt->solve(*nlp, ::galileo::testing::StrictIpoptOptions(1e-10), &ip);
    OcpIpm ipm(qp, testing::tight());
    OcpQpSolution sol;
    const OcpIpm::Summary r = ipm.solve(qp, &sol);
    ASSERT_EQ(r.status, OcpIpm::Status::kSolved) << "QP " << c << ": " << r.message;
    // The dependent rows can keep Ipopt from its strict tolerance altogether: which instance
    // depends on rounding (QP 6 with ocp_sqp's kernels built for AVX-512). Ours is then
    // checked by its KKT conditions alone.
    if (!is.converged()) {
      std::printf("Ipopt did not solve QP %d: %s\n", c, is.message.c_str());
      ++ipopt_unsolved;
    }
    // With dependent rows Ipopt often stops at its "acceptable" level: the interior-point
    // solution, feasible by the KKT check below, must cost no more; it agrees where Ipopt
    // reports an optimum.
    const double scale = 1e-6 * (1 + std::fabs(is.objective));
    if (is.converged()) EXPECT_LE(r.objective, is.objective + scale) << c;
    if (is.status == SolverStatus::kSuccess && std::fabs(r.objective - is.objective) > scale) {
      std::printf("QP %d differs from Ipopt: objective %.12g vs %.12g\n", c, r.objective,
                  is.objective);
      ++disagreements;
    }
    EXPECT_NEAR(row.dot(sol.u[0]), val, 1e-8) << c;
    EXPECT_NEAR(sol.u[1][0], 0.5, 1e-8) << c;
    EXPECT_LT(testing::kkt_violation(qp, sol), 1e-8) << c;
  }
  EXPECT_LE(disagreements, 2);
  EXPECT_LE(ipopt_unsolved, 2);
}

// Infeasible by construction: x_0 fixed, u_0 in [-1, 1], and a bound on x_1 beyond reach.
OcpQp unreachable_qp(std::mt19937& rng) {
  OcpQp qp = testing::random_feasible_qp(rng, true);
  while (qp.horizon() < 1) qp = testing::random_feasible_qp(rng, true);
  OcpQpStage& s = qp.stages[0];
  s.lbu = Eigen::VectorXd::Constant(s.nu(), -1.0);
  s.ubu = Eigen::VectorXd::Constant(s.nu(), 1.0);
  s.C.resize(0, s.nx());
  s.D.resize(0, s.nu());
  s.lg.resize(0);
  s.ug.resize(0);
  const Eigen::VectorXd free = s.A * s.lbx + s.b;
  const double reach = free[0] + s.B.row(0).cwiseAbs().sum();
  OcpQpStage& n = qp.stages[1];
  n.lbx[0] = reach + 0.5;
  n.ubx[0] = std::max(n.ubx[0], n.lbx[0] + 1.0);
  return qp;
}

// Infeasible by Farkas: rows c_i z >= l_i of one stage and their negated positive
// combination above the negated combination of the bounds.
OcpQp contradictory_rows_qp(std::mt19937& rng) {
  OcpQp qp = testing::random_feasible_qp(rng, false);
  OcpQpStage& s = qp.stages[0];
  const int k = std::uniform_int_distribution<int>(1, 3)(rng);
  std::uniform_real_distribution<double> unif(0.1, 1);
  const Eigen::MatrixXd C = testing::random_matrix(rng, k, s.nx()),
                        D = testing::random_matrix(rng, k, s.nu());
  const Eigen::VectorXd l = testing::random_matrix(rng, k, 1);
  const Eigen::VectorXd wts = Eigen::VectorXd::NullaryExpr(k, [&] { return unif(rng); });
  s.C.resize(k + 1, s.nx());
  s.D.resize(k + 1, s.nu());
  s.C << C, -(wts.transpose() * C);
  s.D << D, -(wts.transpose() * D);
  s.lg.resize(k + 1);
  s.lg << l, -wts.dot(l) + 0.5;
  s.ug = Eigen::VectorXd::Constant(k + 1, kInfinity);
  return qp;
}

TEST(OcpIpm, ReportsInfeasibleQpsAsIpoptDoes) {
  PluginHost host;
  auto ipopt = host.make_backend("ipopt", Config::map());
  std::mt19937 rng(23);
  int max_iterations = 0;
  for (int c = 0; c < 60; ++c) {
    const OcpQp qp = c % 2 == 0 ? unreachable_qp(rng) : contradictory_rows_qp(rng);
    ASSERT_EQ(qp.check(), "");
    OcpIpm ipm(qp);
    OcpQpSolution sol;
    const OcpIpm::Summary r = ipm.solve(qp, &sol);
    EXPECT_EQ(r.status, OcpIpm::Status::kInfeasible) << "QP " << c << ": " << r.message;
    max_iterations = std::max(max_iterations, r.iterations);
    auto nlp = as_nlp(qp);
    NlpSolution ip;
    EXPECT_FALSE(ipopt->solve(*nlp, ::galileo::testing::StrictIpoptOptions(1e-9), &ip).converged())
        << c;
  }
  std::printf("OcpIpm: infeasible QPs reported after at most %d iterations\n", max_iterations);
}

// An MPC's next QP is a nearby one: started from the multipliers of its neighbour's solution
// it reaches the cold start's solution in fewer iterations; from multipliers that are
// nonsense (large, either sign) it still reaches it, if need be by starting again cold (from
// such a start the multipliers can diverge as on an infeasible QP).
TEST(OcpIpm, AWarmStartFromANearbyQpsMultipliersReachesTheColdStartsSolution) {
  std::mt19937 rng(41);
  OcpIpm::Options warm_options = testing::tight();
  warm_options.warm_start = true;
  int cold_total = 0, warm_total = 0, compared = 0, restarts = 0, near_restarts = 0;
  for (int c = 0; c < 100; ++c) {
    const OcpQp qp = testing::random_feasible_qp(rng, c % 3 == 0);
    OcpQp nearby = qp;
    for (OcpQpStage& s : nearby.stages) {
      s.q += 0.05 * testing::random_matrix(rng, s.nx(), 1);
      s.r += 0.05 * testing::random_matrix(rng, s.nu(), 1);
    }
    OcpIpm cold(qp, testing::tight()), warm(qp, warm_options);
    OcpQpSolution neighbour, from_cold;
    if (cold.solve(qp, &neighbour).status != OcpIpm::Status::kSolved) continue;
    const OcpIpm::Summary rc = cold.solve(nearby, &from_cold);
    if (rc.status != OcpIpm::Status::kSolved) continue;
    OcpQpSolution from_warm = neighbour, from_nonsense = neighbour;
    const OcpIpm::Summary rw = warm.solve(nearby, &from_warm);
    ASSERT_EQ(rw.status, OcpIpm::Status::kSolved) << c << ": " << rw.message;
    EXPECT_NEAR(rw.objective, rc.objective, 1e-8 * (1 + std::fabs(rc.objective))) << c;
    EXPECT_LT(testing::kkt_violation(nearby, from_warm), 1e-7) << c;
    for (int k = 0; k <= nearby.horizon(); ++k)
      for (Eigen::VectorXd* l :
           {&from_nonsense.lam_u[k], &from_nonsense.lam_x[k], &from_nonsense.lam_g[k]})
        *l = 1e3 * testing::random_matrix(rng, static_cast<int>(l->size()), 1);
    const OcpIpm::Summary rn = warm.solve(nearby, &from_nonsense);
    ASSERT_EQ(rn.status, OcpIpm::Status::kSolved) << c << ": " << rn.message;
    EXPECT_NEAR(rn.objective, rc.objective, 1e-8 * (1 + std::fabs(rc.objective))) << c;
    restarts += rn.cold_restart ? 1 : 0;
    if (rw.cold_restart)
      std::printf("QP %d: the neighbour's start restarted cold (%d iterations in all)\n", c,
                  rw.iterations);
    near_restarts += rw.cold_restart ? 1 : 0;
    cold_total += rc.iterations;
    warm_total += rw.iterations;
    ++compared;
  }
  EXPECT_GE(compared, 90);
  // A neighbour's start stalls rarely: which QP depends on rounding (QP 34 with ocp_sqp's
  // kernels built for AVX-512: 50 iterations, then 15 cold). Its cold restart reached the
  // solution (checked above), and its iterations count in warm_total.
  EXPECT_LE(near_restarts, 1);
  EXPECT_LT(warm_total, cold_total);
  std::printf(
      "OcpIpm: %d nearby QPs in %.1f iterations from the neighbour's multipliers, %.1f cold; %d of "
      "the "
      "nonsense starts restarted cold\n",
      compared, static_cast<double>(warm_total) / compared,
      static_cast<double>(cold_total) / compared, restarts);
}

// Multipliers of another QP's shape are no start: the solve is the cold one, bit for bit.
TEST(OcpIpm, AWarmStartOfAnotherShapeIsTheColdStart) {
  std::mt19937 rng(43);
  const OcpQp qp = testing::random_feasible_qp(rng, true);
  OcpIpm::Options warm_options = testing::tight();
  warm_options.warm_start = true;
  OcpIpm cold(qp, testing::tight()), warm(qp, warm_options);
  OcpQpSolution a, b;
  b.resize(qp);
  b.lam_u.pop_back();
  const OcpIpm::Summary ra = cold.solve(qp, &a), rb = warm.solve(qp, &b);
  ASSERT_EQ(ra.status, OcpIpm::Status::kSolved) << ra.message;
  EXPECT_EQ(rb.iterations, ra.iterations);
  EXPECT_EQ(testing::stack(b), testing::stack(a));
}

TEST(OcpIpm, SolvesAnUnconstrainedQpInOneNewtonStep) {
  std::mt19937 rng(29);
  Sizes z;
  z.N = 8;
  const OcpQp qp = testing::random_lq(rng, z);
  OcpIpm ipm(qp, testing::tight());
  OcpQpSolution sol;
  const OcpIpm::Summary r = ipm.solve(qp, &sol);
  ASSERT_EQ(r.status, OcpIpm::Status::kSolved) << r.message;
  EXPECT_EQ(r.iterations, 1);
  EXPECT_LT(testing::kkt_violation(qp, sol), 1e-10);
}

TEST(OcpIpm, ReportsAQpUnboundedAlongAFeasibleRay) {
  // Stage 1's second control costs nothing quadratically, falls linearly and moves nothing:
  // the cost decreases without limit along it; a lower bound on it makes the QP bounded.
  std::mt19937 rng(37);
  Sizes z;
  z.N = 3;
  z.nu_min = 2;
  OcpQp qp = testing::random_lq(rng, z);
  OcpQpStage& s = qp.stages[1];
  s.R.row(1).setZero();
  s.R.col(1).setZero();
  s.S.row(1).setZero();
  s.B.col(1).setZero();
  s.r[1] = -1.0;
  s.ubu[1] = 5.0;
  OcpIpm ipm(qp);
  OcpQpSolution sol;
  OcpIpm::Summary r = ipm.solve(qp, &sol);
  EXPECT_EQ(r.status, OcpIpm::Status::kSolved) << r.message;  // bounded above: u = 5
  EXPECT_NEAR(sol.u[1][1], 5.0, 1e-6);
  qp.stages[1].ubu[1] = kInfinity;
  r = ipm.solve(qp, &sol);
  EXPECT_EQ(r.status, OcpIpm::Status::kUnbounded) << r.message;
}

TEST(OcpIpm, RefusesAnInvalidQpAndSaysWhere) {
  std::mt19937 rng(31);
  Sizes z;
  z.N = 3;
  z.nx_min = 2;
  OcpQp qp = testing::random_lq(rng, z);
  qp.stages[2].lbx[1] = 1.0;
  qp.stages[2].ubx[1] = 0.0;
  OcpIpm ipm(qp);
  OcpQpSolution sol;
  OcpIpm::Summary r = ipm.solve(qp, &sol);
  EXPECT_EQ(r.status, OcpIpm::Status::kInvalid);
  EXPECT_NE(r.message.find("stage 2"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("lower"), std::string::npos) << r.message;
  qp.stages[2].ubx[1] = 2.0;
  qp.stages[1].Q(0, 0) = std::nan("");
  r = ipm.solve(qp, &sol);
  EXPECT_EQ(r.status, OcpIpm::Status::kInvalid);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("stage 1"), std::string::npos) << r.message;
}

// Entries are checked for non-finite numbers only after a solve that failed (OcpIpm::solve):
// wherever one sits (a row without bounds, the dynamics, a warm start's QP), it fails the
// solve, which then says where.
TEST(OcpIpm, ANonFiniteEntryAnywhereIsAnInvalidQp) {
  std::mt19937 rng(37);
  Sizes z;
  z.N = 4;
  z.nx_min = 2;
  z.nu_min = 1;
  z.ng_max = 2;
  const OcpQp clean = testing::random_lq(rng, z);
  int k_row = -1;
  for (int k = 0; k <= clean.horizon() && k_row < 0; ++k)
    if (clean.stages[k].ng() > 0 && clean.stages[k].nu() > 0) k_row = k;
  ASSERT_GE(k_row, 0);
  constexpr double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::function<void(OcpQp*)>> spoil = {
      [&](OcpQp* q) { q->stages[k_row].C(0, 0) = std::nan(""); },  // row with no bounds
      [&](OcpQp* q) { q->stages[k_row].D(0, 0) = inf; },
      [](OcpQp* q) { q->stages[0].b[0] = std::nan(""); },
      [](OcpQp* q) { q->stages[2].R(0, 0) = inf; }, [](OcpQp* q) { q->stages[3].q[1] = -inf; }};
  for (bool warm : {false, true}) {
    for (std::size_t i = 0; i < spoil.size(); ++i) {
      OcpQp qp = clean;
      spoil[i](&qp);
      OcpIpm::Options o;
      o.warm_start = warm;
      OcpIpm ipm(qp, o);
      OcpQpSolution sol;
      if (warm) ASSERT_EQ(OcpIpm(clean).solve(clean, &sol).status, OcpIpm::Status::kSolved);
      const OcpIpm::Summary r = ipm.solve(qp, &sol);
      EXPECT_EQ(r.status, OcpIpm::Status::kInvalid) << i << " warm " << warm << ": " << r.message;
      EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
    }
  }
}

}  // namespace
}  // namespace galileo::qp
