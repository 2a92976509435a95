// The Riccati recursion against a dense Bunch-Kaufman LDL^T (LAPACK dsytrf) of the assembled
// KKT matrix on random stage LQs: free and eliminated initial states, stages without
// controls, an indefinite state cost with a positive definite reduced Hessian (checked by
// the LDL^T's inertia), singular and ill-conditioned systems, and the LQR gain of a scalar
// system with its Riccati equation's closed-form solution as terminal cost.
#include "galileo/qp/riccati.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "ocp_qp_fixtures.hpp"
#include "galileo/core/constants.hpp"

extern "C" {
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info);
}

namespace galileo::qp {
namespace {

using testing::Sizes;

// Dense LDL^T of a symmetric matrix with its inertia and smallest |eigenvalue of D|.
struct DenseLdlt {
  Eigen::MatrixXd a;
  std::vector<int> ipiv;
  int info = 0;
  int positive = 0, negative = 0, zero = 0;
  double smallest = 0.0, largest = 0.0;

  explicit DenseLdlt(const Eigen::MatrixXd& m) : a(m), ipiv(m.rows()) {
    const int n = static_cast<int>(m.rows());
    int lwork = std::max(1, 64 * n);
    std::vector<double> work(lwork);
    dsytrf_("L", &n, a.data(), &n, ipiv.data(), work.data(), &lwork, &info);
    smallest = INFINITY;
    auto count = [&](double e) {
      const double ae = std::fabs(e);
      smallest = std::min(smallest, ae);
      largest = std::max(largest, ae);
      (e > 0 ? positive : e < 0 ? negative : zero) += 1;
    };
    for (int k = 0; k < n; ++k) {
      if (ipiv[k] > 0) {
        count(a(k, k));
      } else {  // 2x2 block at k, k+1 (LAPACK: ipiv[k] = ipiv[k+1] < 0)
        const double p = a(k, k), q = a(k + 1, k), r = a(k + 1, k + 1);
        const double mean = 0.5 * (p + r), rad = std::sqrt(0.25 * (p - r) * (p - r) + q * q);
        count(mean + rad);
        count(mean - rad);
        ++k;
      }
    }
  }
  Eigen::VectorXd solve(Eigen::VectorXd b) const {
    const int n = static_cast<int>(a.rows()), one = 1;
    int inf = 0;
    dsytrs_("L", &n, &one, a.data(), &n, ipiv.data(), b.data(), &n, &inf);
    return b;
  }
};

struct Kkt {
  Eigen::MatrixXd K;
  Eigen::VectorXd rhs;
  int n = 0, m = 0;
};

// [H E^T; E 0] (w, pi) = (-g, -b), with E w = -b the dynamics (the multiplier convention of
// OcpQpSolution: stationarity H w + g + E^T pi = 0).
Kkt assemble(const OcpQp& qp) {
  Eigen::MatrixXd H, E;
  Eigen::VectorXd g, e;
  testing::dense_cost(qp, &H, &g);
  testing::dense_dynamics(qp, &E, &e);
  Kkt k;
  k.n = static_cast<int>(H.rows());
  k.m = static_cast<int>(E.rows());
  k.K = Eigen::MatrixXd::Zero(k.n + k.m, k.n + k.m);
  k.K.topLeftCorner(k.n, k.n) = H;
  k.K.bottomLeftCorner(k.m, k.n) = E;
  k.K.topRightCorner(k.n, k.m) = E.transpose();
  k.rhs.resize(k.n + k.m);
  k.rhs << -g, e;
  return k;
}

std::vector<Eigen::VectorXd> gradients(const OcpQp& qp) {
  std::vector<Eigen::VectorXd> g;
  for (const OcpQpStage& s : qp.stages) {
    Eigen::VectorXd v(s.nu() + s.nx());
    v << s.r, s.q;
    g.push_back(v);
  }
  return g;
}

std::vector<Eigen::VectorXd> offsets_b(const OcpQp& qp) {
  std::vector<Eigen::VectorXd> b;
  for (const OcpQpStage& s : qp.stages) b.push_back(s.b);
  return b;
}

Eigen::VectorXd stack_pi(const OcpQpSolution& s) {
  Eigen::Index n = 0;
  for (const auto& p : s.pi) n += p.size();
  Eigen::VectorXd v(n);
  Eigen::Index o = 0;
  for (const auto& p : s.pi) {
    v.segment(o, p.size()) = p;
    o += p.size();
  }
  return v;
}

struct Solved {
  Riccati::Summary summary;
  OcpQpSolution solution;
};

Solved riccati(const OcpQp& qp, Riccati::Options o = Riccati::Options()) {
  Solved r;
  Riccati ric(qp, o);
  r.summary = ric.factorize(qp, testing::hessians(qp));
  r.solution.resize(qp);
  if (r.summary.status != Riccati::Status::kSingular)
    ric.solve(qp, gradients(qp), offsets_b(qp), &r.solution);
  return r;
}

// Compares the recursion's (w, pi) with the dense solve; returns the relative error.
double error_against_dense(const OcpQp& qp, const Solved& r, const DenseLdlt& ldlt, const Kkt& k) {
  const Eigen::VectorXd ref = ldlt.solve(k.rhs);
  Eigen::VectorXd got(k.n + k.m);
  got << testing::stack(r.solution), stack_pi(r.solution);
  return (got - ref).lpNorm<Eigen::Infinity>() / (1.0 + ref.lpNorm<Eigen::Infinity>());
}

TEST(Riccati, MatchesADenseLdltOnRandomStageKktSystems) {
  std::mt19937 rng(3);
  int cases = 0;
  for (int N : {1, 2, 5, 20}) {
    for (bool eliminate : {false, true}) {
      for (bool last_control : {false, true}) {
        for (int rep = 0; rep < 5; ++rep) {
          Sizes z;
          z.N = N;
          z.eliminate_x0 = eliminate;
          z.no_last_control = !last_control;
          const OcpQp qp = testing::random_lq(rng, z);
          ASSERT_EQ(qp.check(), "");
          const Kkt k = assemble(qp);
          const DenseLdlt ldlt(k.K);
          ASSERT_EQ(ldlt.info, 0);
          // A convex LQ's KKT matrix has n positive and m negative eigenvalues.
          ASSERT_EQ(ldlt.positive, k.n);
          ASSERT_EQ(ldlt.negative, k.m);
          const Solved r = riccati(qp);
          ASSERT_EQ(r.summary.status, Riccati::Status::kOk) << r.summary.message;
          EXPECT_LT(error_against_dense(qp, r, ldlt, k), 1e-10)
              << "N " << N << " eliminated x0 " << eliminate << " rep " << rep;
          ++cases;
        }
      }
    }
  }
  EXPECT_EQ(cases, 80);
}

TEST(Riccati, SolvesAnIndefiniteStateCostWithAPositiveDefiniteReducedHessian) {
  std::mt19937 rng(5);
  int indefinite_stages = 0, cases = 0;
  for (int rep = 0; rep < 40 && cases < 10; ++rep) {
    Sizes z;
    z.N = 6;
    z.nu_min = 2;
    z.eliminate_x0 = true;
    OcpQp qp = testing::random_lq(rng, z);
    for (OcpQpStage& s : qp.stages) {
      s.R += 5.0 * Eigen::MatrixXd::Identity(s.nu(), s.nu());
      if (s.nx() > 0) s.Q(0, 0) -= 1.0;
    }
    const Kkt k = assemble(qp);
    const DenseLdlt ldlt(k.K);
    // Keep the cases whose reduced Hessian is positive definite (inertia n, m) although
    // some Q is indefinite.
    if (ldlt.info != 0 || ldlt.positive != k.n || ldlt.negative != k.m) continue;
    int here = 0;
    for (const OcpQpStage& s : qp.stages)
      if (s.nx() > 0 && Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.Q).eigenvalues()[0] < 0)
        ++here;
    if (here == 0) continue;
    indefinite_stages += here;
    const Solved r = riccati(qp);
    ASSERT_NE(r.summary.status, Riccati::Status::kSingular) << r.summary.message;
    EXPECT_EQ(r.summary.status, Riccati::Status::kOk) << r.summary.message;
    EXPECT_LT(error_against_dense(qp, r, ldlt, k), 1e-10);
    ++cases;
  }
  EXPECT_EQ(cases, 10);
  EXPECT_GE(indefinite_stages, 10);
}

// One control that costs nothing and moves nothing: the KKT matrix is singular.
OcpQp with_idle_control(std::mt19937& rng) {
  Sizes z;
  z.N = 4;
  z.nu_min = 2;
  OcpQp qp = testing::random_lq(rng, z);
  OcpQpStage& s = qp.stages[2];
  s.R.row(1).setZero();
  s.R.col(1).setZero();
  s.S.row(1).setZero();
  s.B.col(1).setZero();
  s.r[1] = 0.0;
  return qp;
}

TEST(Riccati, ReportsASingularSystemAndWhereItFailed) {
  std::mt19937 rng(7);
  const OcpQp qp = with_idle_control(rng);
  const Kkt k = assemble(qp);
  const DenseLdlt ldlt(k.K);
  // The dense factorization sees it too: an exactly zero pivot, or one at rounding level.
  EXPECT_TRUE(ldlt.info > 0 || ldlt.smallest < 1e-12 * ldlt.largest);
  Riccati::Options o;
  o.regularize = false;
  const Solved r = riccati(qp, o);
  EXPECT_EQ(r.summary.status, Riccati::Status::kSingular);
  EXPECT_EQ(r.summary.stage, 2);
  EXPECT_NE(r.summary.message.find("stage 2"), std::string::npos) << r.summary.message;
}

TEST(Riccati, RegularizesASingularSystemAndSaysSo) {
  std::mt19937 rng(7);
  const OcpQp qp = with_idle_control(rng);
  const Solved r = riccati(qp);
  ASSERT_EQ(r.summary.status, Riccati::Status::kRegularized) << r.summary.message;
  EXPECT_GT(r.summary.regularization, 0.0);
  EXPECT_NE(r.summary.message.find("regularization"), std::string::npos);
  // The idle control stays at zero (its regularized equation is delta u = 0), and the
  // dynamics hold exactly.
  EXPECT_NEAR(r.solution.u[2][1], 0.0, 1e-12);
  for (int k = 0; k < qp.horizon(); ++k) {
    const OcpQpStage& s = qp.stages[k];
    const Eigen::VectorXd d =
        s.A * r.solution.x[k] + s.B * r.solution.u[k] + s.b - r.solution.x[k + 1];
    EXPECT_LT(d.lpNorm<Eigen::Infinity>(), 1e-10) << k;
  }
}

TEST(Riccati, ReportsAnIllConditionedSystemAndStillSolvesIt) {
  std::mt19937 rng(9);
  Sizes z;
  z.N = 4;
  z.nu_min = 2;
  OcpQp qp = testing::random_lq(rng, z);
  OcpQpStage& s = qp.stages[1];
  // Controls 0 and 1 of stage 1 nearly dependent, with no other coupling: the second
  // Cholesky pivot is 1e-11 of its diagonal entry.
  s.R.topLeftCorner(2, 2) << 1.0, 1.0, 1.0, 1.0 + 1e-11;
  s.R.block(0, 2, 2, s.nu() - 2).setZero();
  s.R.block(2, 0, s.nu() - 2, 2).setZero();
  s.S.topRows(2).setZero();
  s.B.leftCols(2).setZero();
  s.r.head(2) << 0.0, 1e-11;
  const Kkt k = assemble(qp);
  const DenseLdlt ldlt(k.K);
  ASSERT_EQ(ldlt.info, 0);
  EXPECT_LT(ldlt.smallest / ldlt.largest, 1e-9);
  const Solved r = riccati(qp);
  EXPECT_EQ(r.summary.status, Riccati::Status::kIllConditioned) << r.summary.message;
  EXPECT_LT(r.summary.pivot_ratio, 1e-9);
  // (u0, u1) solves R (u0, u1) = -(0, 1e-11): u1 = -1, u0 = 1.
  EXPECT_NEAR(r.solution.u[1][1], -1.0, 1e-4);
  EXPECT_NEAR(r.solution.u[1][0], 1.0, 1e-4);
  EXPECT_LT(error_against_dense(qp, r, ldlt, k), 1e-8);
}

TEST(Riccati, GivesTheLqrGainWithTheRiccatiEquationsSolutionAsTerminalCost) {
  // x+ = a x + b u, cost 1/2 (q x^2 + r u^2): the discrete algebraic Riccati equation
  // b^2 p^2 + (r - a^2 r - q b^2) p - q r = 0 has the positive root p, and the gain is
  // K = -a b p / (r + b^2 p) at every stage.
  const double a = 1.2, b = 0.5, q = 2.0, r = 0.3;
  const double c1 = b * b, c2 = r - a * a * r - q * b * b, c3 = -q * r;
  const double p = (-c2 + std::sqrt(c2 * c2 - 4 * c1 * c3)) / (2 * c1);
  const double K = -a * b * p / (r + b * b * p);
  OcpQp qp;
  const int N = 10;
  for (int k = 0; k <= N; ++k) {
    OcpQpStage s = OcpQpStage::zero(1, k < N ? 1 : 0, k < N ? 1 : 0);
    s.Q(0, 0) = k < N ? q : p;
    if (k < N) {
      s.R(0, 0) = r;
      s.A(0, 0) = a;
      s.B(0, 0) = b;
    }
    qp.stages.push_back(s);
  }
  Riccati ric(qp);
  ASSERT_EQ(ric.factorize(qp, testing::hessians(qp)).status, Riccati::Status::kOk);
  OcpQpSolution sol;
  sol.resize(qp);
  std::vector<Eigen::VectorXd> g = gradients(qp);
  g[0][1] = -1.0;  // a linear term -x_0 on the free initial state
  ric.solve(qp, g, offsets_b(qp), &sol);
  // u_k = K x_k along the whole horizon, and x_0 minimizes 1/2 p x^2 - x: x_0 = 1 / p.
  EXPECT_NEAR(sol.x[0][0], 1.0 / p, 1e-12);
  for (int k = 0; k < N; ++k) EXPECT_NEAR(sol.u[k][0], K * sol.x[k][0], 1e-12) << k;
}

// The interior-point solver hands over Hessians whose lower triangle alone is the stage's:
// NaN above the diagonal changes nothing, bit for bit.
TEST(Riccati, ReadsOnlyTheLowerTriangleOfTheStageHessians) {
  std::mt19937 rng(11);
  for (int N : {1, 4}) {
    Sizes z;
    z.N = N;
    const OcpQp qp = testing::random_lq(rng, z);
    std::vector<Eigen::MatrixXd> H = testing::hessians(qp), upper_nan = H;
    for (Eigen::MatrixXd& M : upper_nan) M.triangularView<Eigen::StrictlyUpper>().setConstant(kNaN);
    OcpQpSolution a, b;
    a.resize(qp);
    b.resize(qp);
    Riccati full(qp), lower(qp);
    ASSERT_EQ(full.factorize(qp, H).status, Riccati::Status::kOk);
    ASSERT_EQ(lower.factorize(qp, upper_nan).status, Riccati::Status::kOk);
    full.solve(qp, gradients(qp), offsets_b(qp), &a);
    lower.solve(qp, gradients(qp), offsets_b(qp), &b);
    EXPECT_EQ(testing::stack(a), testing::stack(b)) << N;
    EXPECT_EQ(stack_pi(a), stack_pi(b)) << N;
  }
}

}  // namespace
}  // namespace galileo::qp
