// The whole-body controller's QP solver (Goldfarb-Idnani) against Ipopt on random strictly
// convex QPs, feasible (same solution and objective, and its own KKT conditions) and
// infeasible by construction (both say so), plus small cases solved by hand.
#include "galileo/qp/dense_qp.hpp"

#include <gtest/gtest.h>

#include <random>

#include "testing/test_nlps.hpp"
#include "testing/testing.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::qp {
namespace {

struct Qp {
  Eigen::MatrixXd H, A, C;
  Eigen::VectorXd g, b, lower, upper;
  int n() const { return static_cast<int>(g.size()); }
};

DenseQp::Summary solve(const Qp& qp, Eigen::VectorXd* x, DenseQp* solver = nullptr) {
  DenseQp own(qp.n(), static_cast<int>(qp.b.size()), static_cast<int>(qp.lower.size()));
  DenseQp& s = solver ? *solver : own;
  return s.solve(qp.H, qp.g, qp.A, qp.b, qp.C, qp.lower, qp.upper, x);
}

// The same QP as an Nlp for Ipopt: constraints A x = b then lower <= C x <= upper.
std::unique_ptr<Nlp> as_nlp(const Qp& qp) {
  const int n = qp.n(), me = static_cast<int>(qp.b.size()), mi = static_cast<int>(qp.lower.size());
  Eigen::MatrixXd G(me + mi, n);
  G << qp.A, qp.C;
  std::vector<double> gl(me + mi), gu(me + mi);
  for (int i = 0; i < me; ++i) gl[i] = gu[i] = qp.b[i];
  for (int i = 0; i < mi; ++i) {
    gl[me + i] = qp.lower[i];
    gu[me + i] = qp.upper[i];
  }
  testing::SmallNlp::Functions f;
  f.f = [qp](const double* x) {
    const Eigen::Map<const Eigen::VectorXd> v(x, qp.n());
    return 0.5 * v.dot(qp.H * v) + qp.g.dot(v);
  };
  f.grad = [qp](const double* x, double* out) {
    Eigen::Map<Eigen::VectorXd>(out, qp.n()) =
        qp.H * Eigen::Map<const Eigen::VectorXd>(x, qp.n()) + qp.g;
  };
  f.g = [G, n](const double* x, double* out) {
    Eigen::Map<Eigen::VectorXd>(out, G.rows()) = G * Eigen::Map<const Eigen::VectorXd>(x, n);
  };
  f.jac = [G](const double*, double* out) {
    for (int r = 0; r < G.rows(); ++r)
      for (int c = 0; c < G.cols(); ++c) out[r * G.cols() + c] = G(r, c);
  };
  f.hess = [qp](const double*, double sigma, const double*, double* out) {
    Eigen::Map<Eigen::MatrixXd>(out, qp.n(), qp.n()) = sigma * qp.H;
  };
  return std::make_unique<testing::SmallNlp>(n, me + mi, std::vector<double>(n, -kInfinity),
                                             std::vector<double>(n, kInfinity), gl, gu,
                                             std::vector<double>(n, 0.0), f);
}

// A random strictly convex QP with a known feasible point x_f: equalities through x_f,
// inequalities with x_f inside (some tight, so that they become active), some one-sided.
Qp random_qp(std::mt19937& rng) {
  std::uniform_int_distribution<int> size(2, 30);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unif(0, 1);
  const int n = size(rng);
  const int me = std::uniform_int_distribution<int>(0, n / 3)(rng);
  const int mi = std::uniform_int_distribution<int>(0, 2 * n)(rng);
  Qp qp;
  const Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
  qp.H = M.transpose() * M + 0.1 * Eigen::MatrixXd::Identity(n, n);
  qp.g = Eigen::VectorXd::NullaryExpr(n, [&] { return 3 * normal(rng); });
  const Eigen::VectorXd xf = Eigen::VectorXd::NullaryExpr(n, [&] { return normal(rng); });
  qp.A = Eigen::MatrixXd::NullaryExpr(me, n, [&] { return normal(rng); });
  qp.b = qp.A * xf;
  qp.C = Eigen::MatrixXd::NullaryExpr(mi, n, [&] { return normal(rng); });
  const Eigen::VectorXd cx = qp.C * xf;
  qp.lower.resize(mi);
  qp.upper.resize(mi);
  for (int i = 0; i < mi; ++i) {
    const double kind = unif(rng);
    qp.lower[i] = kind < 0.3 ? -kInfinity : cx[i] - (kind < 0.5 ? 0.0 : unif(rng));
    qp.upper[i] = kind > 0.8 ? kInfinity : cx[i] + (kind > 0.6 ? 0.0 : unif(rng));
  }
  return qp;
}

// Infeasible by Farkas: c_i x >= l_i for some rows and, in one more row, the negated
// positive combination of them above the negated combination of their bounds.
Qp infeasible_qp(std::mt19937& rng) {
  Qp qp = random_qp(rng);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unif(0.1, 1);
  const int n = qp.n(), k = std::uniform_int_distribution<int>(1, 4)(rng);
  Eigen::MatrixXd rows = Eigen::MatrixXd::NullaryExpr(k, n, [&] { return normal(rng); });
  Eigen::VectorXd lows = Eigen::VectorXd::NullaryExpr(k, [&] { return normal(rng); });
  Eigen::VectorXd w = Eigen::VectorXd::NullaryExpr(k, [&] { return unif(rng); });
  const int mi = static_cast<int>(qp.lower.size());
  qp.C.conservativeResize(mi + k + 1, n);
  qp.lower.conservativeResize(mi + k + 1);
  qp.upper.conservativeResize(mi + k + 1);
  for (int i = 0; i < k; ++i) {
    qp.C.row(mi + i) = rows.row(i);
    qp.lower[mi + i] = lows[i];
    qp.upper[mi + i] = kInfinity;
  }
  qp.C.row(mi + k) = -(w.transpose() * rows);
  qp.lower[mi + k] = -w.dot(lows) + 0.5;
  qp.upper[mi + k] = kInfinity;
  return qp;
}

TEST(DenseQp, SolvesSmallProblemsByHand) {
  // min 1/2 |x|^2  s.t.  x1 + x2 = 1: x = (1/2, 1/2), y = 1/2; with x1 >= 0.7: (0.7, 0.3).
  Qp qp;
  qp.H = Eigen::MatrixXd::Identity(2, 2);
  qp.g = Eigen::VectorXd::Zero(2);
  qp.A = Eigen::MatrixXd::Ones(1, 2);
  qp.b = Eigen::VectorXd::Ones(1);
  qp.C.resize(0, 2);
  qp.lower.resize(0);
  qp.upper.resize(0);
  Eigen::VectorXd x;
  DenseQp s(2, 1, 0);
  ASSERT_EQ(solve(qp, &x, &s).status, DenseQp::Status::kSolved);
  EXPECT_NEAR(x[0], 0.5, 1e-14);
  EXPECT_NEAR(x[1], 0.5, 1e-14);
  EXPECT_NEAR(s.equality_multipliers()[0], 0.5, 1e-14);
  qp.C = Eigen::MatrixXd(1, 2);
  qp.C << 1, 0;
  qp.lower = Eigen::VectorXd::Constant(1, 0.7);
  qp.upper = Eigen::VectorXd::Constant(1, kInfinity);
  DenseQp s2(2, 1, 1);
  const DenseQp::Summary r = solve(qp, &x, &s2);
  ASSERT_EQ(r.status, DenseQp::Status::kSolved);
  EXPECT_NEAR(x[0], 0.7, 1e-14);
  EXPECT_NEAR(x[1], 0.3, 1e-14);
  EXPECT_EQ(r.active, 2);
  // Stationarity x = y (1, 1) + z (1, 0): y = 0.3, z = 0.4.
  EXPECT_NEAR(s2.equality_multipliers()[0], 0.3, 1e-14);
  EXPECT_NEAR(s2.inequality_multipliers()[0], 0.4, 1e-14);
  // An upper bound active instead: x1 <= 0.2 gives (0.2, 0.8), z = -0.6.
  qp.lower[0] = -kInfinity;
  qp.upper[0] = 0.2;
  ASSERT_EQ(solve(qp, &x, &s2).status, DenseQp::Status::kSolved);
  EXPECT_NEAR(x[0], 0.2, 1e-14);
  EXPECT_NEAR(s2.inequality_multipliers()[0], -0.6, 1e-14);
}

TEST(DenseQp, RefusesWhatItCannotSolve) {
  Qp qp;
  qp.H = Eigen::MatrixXd::Identity(2, 2);
  qp.H(1, 1) = -1;
  qp.g = Eigen::VectorXd::Zero(2);
  qp.A.resize(0, 2);
  qp.b.resize(0);
  qp.C.resize(0, 2);
  qp.lower.resize(0);
  qp.upper.resize(0);
  Eigen::VectorXd x;
  EXPECT_EQ(solve(qp, &x).status, DenseQp::Status::kNotConvex);
  qp.H(1, 1) = 1;
  qp.A = Eigen::MatrixXd(2, 2);
  qp.A << 1, 1, 2, 2;  // parallel equalities that disagree
  qp.b = Eigen::Vector2d(1, 3);
  const DenseQp::Summary r = solve(qp, &x);
  EXPECT_EQ(r.status, DenseQp::Status::kInfeasible);
  EXPECT_NE(r.message.find("equality 1"), std::string::npos) << r.message;
  DenseQp wrong(3, 0, 0);
  EXPECT_EQ(wrong.solve(qp.H, qp.g, qp.A, qp.b, qp.C, qp.lower, qp.upper, &x).status,
            DenseQp::Status::kInvalid);
}

TEST(DenseQp, AgreesWithIpoptOnRandomFeasibleQps) {
  PluginHost host;
  auto ipopt = host.make_backend("ipopt", Config::map());
  const SolverOptions o = testing::StrictIpoptOptions(1e-11);
  std::mt19937 rng(11);
  int active_total = 0;
  for (int k = 0; k < 300; ++k) {
    const Qp qp = random_qp(rng);
    Eigen::VectorXd x;
    DenseQp s(qp.n(), static_cast<int>(qp.b.size()), static_cast<int>(qp.lower.size()));
    const DenseQp::Summary r = solve(qp, &x, &s);
    ASSERT_EQ(r.status, DenseQp::Status::kSolved) << "QP " << k << ": " << r.message;
    active_total += r.active - static_cast<int>(qp.b.size());
    // Its own KKT conditions.
    const Eigen::VectorXd stat = qp.H * x + qp.g - qp.A.transpose() * s.equality_multipliers() -
                                 qp.C.transpose() * s.inequality_multipliers();
    EXPECT_LT(stat.lpNorm<Eigen::Infinity>(), 1e-8 * (1 + qp.g.lpNorm<Eigen::Infinity>())) << k;
    const Eigen::VectorXd cx = qp.C * x;
    for (int i = 0; i < cx.size(); ++i) {
      EXPECT_GE(cx[i], qp.lower[i] - 1e-8 * (1 + std::fabs(qp.lower[i]))) << k;
      EXPECT_LE(cx[i], qp.upper[i] + 1e-8 * (1 + std::fabs(qp.upper[i]))) << k;
      const double zi = s.inequality_multipliers()[i];
      if (zi > 1e-9) EXPECT_NEAR(cx[i], qp.lower[i], 1e-7 * (1 + std::fabs(qp.lower[i]))) << k;
      if (zi < -1e-9) EXPECT_NEAR(cx[i], qp.upper[i], 1e-7 * (1 + std::fabs(qp.upper[i]))) << k;
    }
    EXPECT_LT((qp.A * x - qp.b).lpNorm<Eigen::Infinity>(),
              1e-8 * (1 + qp.b.lpNorm<Eigen::Infinity>()))
        << k;
    // Ipopt's answer.
    auto nlp = as_nlp(qp);
    NlpSolution sol;
    const SolverSummary ip = ipopt->solve(*nlp, o, &sol);
    ASSERT_TRUE(ip.converged()) << "Ipopt on QP " << k << ": " << ip.message;
    const Eigen::Map<const Eigen::VectorXd> xi(sol.x.data(), qp.n());
    EXPECT_LT((x - xi).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + x.lpNorm<Eigen::Infinity>())) << k;
    EXPECT_NEAR(r.objective, ip.objective, 1e-6 * (1 + std::fabs(ip.objective))) << k;
  }
  EXPECT_GT(active_total, 300) << "too few active inequalities to exercise the active set";
}

TEST(DenseQp, ReportsInfeasibleQpsAsIpoptDoes) {
  PluginHost host;
  auto ipopt = host.make_backend("ipopt", Config::map());
  const SolverOptions o = testing::StrictIpoptOptions(1e-9);
  std::mt19937 rng(13);
  for (int k = 0; k < 60; ++k) {
    const Qp qp = infeasible_qp(rng);
    Eigen::VectorXd x;
    const DenseQp::Summary r = solve(qp, &x);
    EXPECT_EQ(r.status, DenseQp::Status::kInfeasible) << "QP " << k;
    auto nlp = as_nlp(qp);
    NlpSolution sol;
    const SolverSummary ip = ipopt->solve(*nlp, o, &sol);
    EXPECT_FALSE(ip.converged()) << "Ipopt found a point of an infeasible QP " << k;
  }
}

}  // namespace
}  // namespace galileo::qp
