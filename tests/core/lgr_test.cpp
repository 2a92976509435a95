// LGR nodes, weights, derivative and interpolation matrices.
#include "galileo/core/lgr.hpp"

#include "galileo/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace galileo {
namespace {

// Flipped Radau points on (0, 1] for d = 1..8, as tabulated in CasADi's
// casadi/core/integration_tools.cpp (radau_points1..8, long double tables).
const std::vector<std::vector<double>> kTabulatedPoints = {
    {1.0},
    {0.33333333333333337034, 1.0},
    {0.15505102572168222297, 0.64494897427831787695, 1.0},
    {0.08858795951270420632, 0.40946686444073465694, 0.78765946176084700170, 1.0},
    {0.05710419611451822419, 0.27684301363812369168, 0.58359043236891683382, 0.86024013565621926247,
     1.0},
    {0.03980985705146905529, 0.19801341787360787761, 0.43797481024738621480, 0.69546427335363603106,
     0.90146491420117347282, 1.0},
    {0.02931642715978521885, 0.14807859966848435640, 0.33698469028115418666, 0.55867151877155019069,
     0.76923386203005450490, 0.92694567131974103802, 1.0},
    {0.02247938643871305597, 0.11467905316090415413, 0.26578982278458951338, 0.45284637366944457959,
     0.64737528288683043876, 0.81975930826310761113, 0.94373743946307731001, 1.0},
};

TEST(Lgr, PointsMatchTabulatedValues) {
  for (int d = 1; d <= 8; ++d) {
    const auto tau = flipped_radau_points(d);
    ASSERT_EQ(static_cast<int>(tau.size()), d);
    for (int j = 0; j < d; ++j) EXPECT_NEAR(tau[j], kTabulatedPoints[d - 1][j], 2e-15) << "d=" << d;
  }
}

TEST(Lgr, PointsOfDegreeThreeAreRadauIIA) {
  // Closed form: c = (4 -+ sqrt 6) / 10, 1 (Hairer and Wanner, Table IV.5.6).
  const auto tau = flipped_radau_points(3);
  EXPECT_NEAR(tau[0], (4 - std::sqrt(6.0)) / 10, 1e-15);
  EXPECT_NEAR(tau[1], (4 + std::sqrt(6.0)) / 10, 1e-15);
  EXPECT_EQ(tau[2], 1.0);
}

TEST(Lgr, WeightsMatchPublishedValues) {
  // Radau IIA weights b: d = 1, 2, 3 in closed form, d = 5 as tabulated by Hairer and Wanner.
  EXPECT_NEAR(flipped_radau_weights(1)[0], 1.0, 1e-15);
  const auto w2 = flipped_radau_weights(2);
  EXPECT_NEAR(w2[0], 0.75, 1e-15);
  EXPECT_NEAR(w2[1], 0.25, 1e-15);
  const auto w3 = flipped_radau_weights(3);
  EXPECT_NEAR(w3[0], (16 - std::sqrt(6.0)) / 36, 1e-15);
  EXPECT_NEAR(w3[1], (16 + std::sqrt(6.0)) / 36, 1e-15);
  EXPECT_NEAR(w3[2], 1.0 / 9, 1e-15);
  const std::vector<double> w5_table = {0.1437135607912259, 0.2813560151494621, 0.3118265229757413,
                                        0.2231039010835707, 0.04};
  const auto w5 = flipped_radau_weights(5);
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(w5[j], w5_table[j], 1e-15);
  for (int d = 1; d <= 8; ++d) {
    const auto w = flipped_radau_weights(d);
    EXPECT_NEAR(w.back(), 1.0 / (d * d), 1e-15) << "weight of tau = 1, d=" << d;
  }
}

TEST(Lgr, QuadratureIsExactUpToDegree2dMinus2) {
  for (int d = 1; d <= 8; ++d) {
    const auto tau = flipped_radau_points(d);
    const auto w = flipped_radau_weights(d);
    auto quad = [&](int k) {
      double s = 0;
      for (int j = 0; j < d; ++j) s += w[j] * std::pow(tau[j], k);
      return s;
    };
    for (int k = 0; k <= 2 * d - 2; ++k)
      EXPECT_NEAR(quad(k), 1.0 / (k + 1), 1e-14) << "d=" << d << " degree " << k;
    // And not beyond: the rule is not exact for degree 2d - 1 (it is Radau, not Gauss).
    EXPECT_GT(std::fabs(quad(2 * d - 1) - 1.0 / (2 * d)), 1e-12) << "d=" << d;
  }
}

TEST(Lgr, DifferentiationMatrixOfDegreeTwo) {
  // Nodes 0, 1/3, 1: derivatives of the Lagrange basis worked out by hand.
  const LgrSegment seg(2);
  const double expected[2][3] = {{-2.0, 1.5, 0.5}, {2.0, -4.5, 2.5}};
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(seg.D(j, i), expected[j][i], 1e-14);
}

TEST(Lgr, DifferentiationIsExactOnPolynomialsOfDegreeD) {
  for (int d = 1; d <= 8; ++d) {
    const LgrSegment seg(d);
    ASSERT_EQ(seg.D.rows(), d);
    ASSERT_EQ(seg.D.cols(), d + 1);
    for (int k = 0; k <= d; ++k) {
      for (int j = 1; j <= d; ++j) {
        double s = 0;
        for (int i = 0; i <= d; ++i) s += seg.D(j - 1, i) * std::pow(seg.nodes[i], k);
        const double exact = k == 0 ? 0.0 : k * std::pow(seg.nodes[j], k - 1);
        EXPECT_NEAR(s, exact, 1e-11 * std::max(1.0, std::fabs(exact))) << "d=" << d << " k=" << k;
      }
    }
  }
}

TEST(Lgr, BarycentricInterpolationIsExactUpToControlDegree) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  std::vector<double> at;
  for (int i = 0; i < 25; ++i) at.push_back(unif(rng));
  for (int du = 1; du <= 8; ++du) {
    const auto nodes = control_nodes(du);
    ASSERT_EQ(static_cast<int>(nodes.size()), du + 1);
    const Eigen::MatrixXd E = interpolation_matrix(nodes, at);
    for (int k = 0; k <= du; ++k) {
      for (std::size_t r = 0; r < at.size(); ++r) {
        double s = 0;
        for (int i = 0; i <= du; ++i) s += E(r, i) * std::pow(nodes[i], k);
        EXPECT_NEAR(s, std::pow(at[r], k), 1e-13) << "du=" << du << " k=" << k;
      }
    }
  }
}

TEST(Lgr, InterpolationAtANodeIsAnExactUnitRow) {
  const auto nodes = control_nodes(4);
  const Eigen::MatrixXd E = interpolation_matrix(nodes, {nodes[2]});
  for (int i = 0; i < 5; ++i) EXPECT_EQ(E(0, i), i == 2 ? 1.0 : 0.0);
}

TEST(Lgr, RefusesDegreeZero) { EXPECT_THROW(flipped_radau_points(0), Error); }

}  // namespace
}  // namespace galileo
