// The stage QP's solution: carrying a warm start to a horizon that moved on by some stages.
#include <gtest/gtest.h>

#include "galileo/qp/ocp_qp.hpp"
#include "ocp_qp_fixtures.hpp"

namespace galileo::qp {
namespace {

TEST(OcpQpSolution, CarryMovesLaterStagesForwardWhereTheSizesAgree) {
  std::mt19937 rng(5);
  testing::Sizes z;
  z.N = 5;
  z.nx_min = z.nx_max = 3;
  z.nu_min = z.nu_max = 2;
  OcpQp qp = testing::random_lq(rng, z);
  OcpQpSolution s;
  s.resize(qp);
  // Stage k's vectors hold k + 1 (the last stage has no controls and no dynamics).
  for (std::size_t k = 0; k < qp.stages.size(); ++k)
    for (auto* v : {&s.u, &s.x, &s.pi, &s.lam_u, &s.lam_x, &s.lam_g}) (*v)[k].setConstant(k + 1.0);
  // Stages 0-2 take 2-4 (a phase of two segments and its end, 2 stages on); stage 3 names
  // the last stage, whose sizes differ, stage 4 an earlier one, stage 5 nothing.
  EXPECT_EQ(s.carry({2, 3, 4, 5, 1, -1}), 3);
  const std::vector<double> expected = {3, 4, 5, 4, 5, 6};
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    EXPECT_TRUE((s.x[k].array() == expected[k]).all()) << k;
    EXPECT_TRUE((s.lam_x[k].array() == expected[k]).all()) << k;
    if (k < qp.stages.size() - 1) {
      EXPECT_TRUE((s.u[k].array() == expected[k]).all()) << k;
      EXPECT_TRUE((s.pi[k].array() == expected[k]).all()) << k;
    }
  }
  EXPECT_TRUE(s.fits(qp));
  // A map shorter than the horizon leaves the rest; an empty one changes nothing.
  EXPECT_EQ(s.carry({1}), 1);
  EXPECT_TRUE((s.x[0].array() == 4).all());
  EXPECT_EQ(s.carry({}), 0);
}

}  // namespace
}  // namespace galileo::qp
