// The QP file: what is written reads back exactly (infinite bounds, empty stages and all);
// a file that is not one, is cut anywhere, announces sizes it does not hold, holds an
// invalid QP or trails bytes is an error that says where, never a crash or a huge allocation.
#include "galileo/qp/ocp_qp_file.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>

#include "galileo/core/error.hpp"
#include "ocp_qp_fixtures.hpp"

namespace galileo::qp {
namespace {

std::vector<OcpQp> some_qps() {
  std::mt19937 rng(2);
  std::vector<OcpQp> qps;
  for (int c = 0; c < 4; ++c) qps.push_back(testing::random_feasible_qp(rng, c % 2 == 0));
  testing::Sizes z;
  z.eliminate_x0 = true;
  z.ng_max = 2;
  qps.push_back(testing::random_lq(rng, z));  // nx_0 = 0, nu_N = 0, no bounds
  return qps;
}

std::string error_of(const std::string& bytes) {
  std::istringstream in(bytes);
  try {
    read_ocp_qps(in, "qps.bin");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

TEST(OcpQpFile, WhatIsWrittenReadsBackExactly) {
  const std::vector<OcpQp> qps = some_qps();
  std::istringstream in(ocp_qps_to_string(qps));
  const std::vector<OcpQp> back = read_ocp_qps(in, "qps.bin");
  ASSERT_EQ(back.size(), qps.size());
  for (std::size_t i = 0; i < qps.size(); ++i) {
    ASSERT_EQ(back[i].stages.size(), qps[i].stages.size()) << i;
    for (std::size_t k = 0; k < qps[i].stages.size(); ++k) {
      const OcpQpStage &a = qps[i].stages[k], &b = back[i].stages[k];
      for (auto [x, y] : {std::pair{&a.Q, &b.Q},
                          {&a.S, &b.S},
                          {&a.R, &b.R},
                          {&a.A, &b.A},
                          {&a.B, &b.B},
                          {&a.C, &b.C},
                          {&a.D, &b.D}})
        EXPECT_TRUE(same(*x, *y)) << i << " " << k;
      for (auto [x, y] : {std::pair{&a.q, &b.q},
                          {&a.r, &b.r},
                          {&a.b, &b.b},
                          {&a.lbx, &b.lbx},
                          {&a.ubx, &b.ubx},
                          {&a.lbu, &b.lbu},
                          {&a.ubu, &b.ubu},
                          {&a.lg, &b.lg},
                          {&a.ug, &b.ug}})
        EXPECT_TRUE(same(*x, *y)) << i << " " << k;
    }
  }
  std::istringstream none(ocp_qps_to_string({}));
  EXPECT_TRUE(read_ocp_qps(none, "none.bin").empty());
}

TEST(OcpQpFile, AFileCutAnywhereSaysWhere) {
  const std::string bytes = ocp_qps_to_string(some_qps());
  // Every cut in the header and the first stage's sizes, then every few hundred bytes.
  for (std::size_t cut = 0; cut + 1 < bytes.size(); cut += cut < 120 ? 1 : 397) {
    const std::string e = error_of(bytes.substr(0, cut));
    ASSERT_FALSE(e.empty()) << "cut at " << cut;
    EXPECT_NE(e.find("qps.bin"), std::string::npos) << e;
    // Past the header: the QP and stage it was in, or that the file cannot hold its count.
    if (cut > 25)
      EXPECT_TRUE(e.find("QP ") != std::string::npos ||
                  e.find("what the file can hold") != std::string::npos)
          << "cut at " << cut << ": " << e;
  }
}

TEST(OcpQpFile, RefusesWhatIsNotAValidQpFile) {
  EXPECT_NE(error_of("hello").find("not a QP file"), std::string::npos);
  EXPECT_NE(error_of("galileo ocp_qp 2\n").find("not a QP file"), std::string::npos);
  std::string bytes = ocp_qps_to_string(some_qps());
  // A count far beyond what the file holds: refused before anything is sized for it.
  std::string big = bytes;
  const std::int64_t huge = std::int64_t{1} << 40;
  std::memcpy(&big[17], &huge, sizeof huge);
  EXPECT_NE(error_of(big).find("the number of QPs"), std::string::npos) << error_of(big);
  // The first stage's nx announces more numbers than follow.
  std::string sizes = bytes;
  const std::int64_t nx = 1 << 19;
  std::memcpy(&sizes[17 + 16], &nx, sizeof nx);
  const std::string e = error_of(sizes);
  EXPECT_NE(e.find("QP 0 stage 0"), std::string::npos) << e;
  // A NaN in the first stage's Q.
  std::string nan = bytes;
  const double q = std::nan("");
  std::memcpy(&nan[17 + 16 + 32], &q, sizeof q);
  EXPECT_NE(error_of(nan).find("invalid QP"), std::string::npos) << error_of(nan);
  EXPECT_NE(error_of(bytes + "x").find("1 bytes after the last QP"), std::string::npos);
  try {
    read_ocp_qps_file("/nonexistent/qps.bin");
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("cannot open"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace galileo::qp
