// The tape against forward-over-forward dual numbers (an independent computation of the same
// derivatives) and central differences, on functions that use every recorded operation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstring>
#include <random>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/tape_derivatives.hpp"

namespace galileo {
namespace {

// Outputs mixing everything the tape records, with some outputs linear in some inputs
// (so that the colouring has something to compress) and one constant output.
struct Mixed {
  static constexpr int kIn = 7, kOut = 6;
  template <class T>
  void operator()(const T* z, T* out) const {
    using std::abs;
    using std::atan2;
    using std::cos;
    using std::exp;
    using std::fmax;
    using std::log;
    using std::pow;
    using std::sin;
    using std::sqrt;
    using std::tanh;
    Eigen::Matrix<T, 3, 3> R;
    R << cos(z[0]), -sin(z[0]), T(0.0), sin(z[0]), cos(z[0]), T(0.0), T(0.0), T(0.0), T(1.0);
    const Eigen::Matrix<T, 3, 1> v(z[1], z[2], T(2.0));
    const Eigen::Matrix<T, 3, 1> Rv = R * v;
    out[0] = Rv[0] * z[4] + Rv[1] * z[5];  // bilinear in (z0..z2) and (z4, z5)
    out[1] =
        exp(0.3 * z[1]) / (1.0 + z[2] * z[2]) + log(2.0 + z[3] * z[3]) - sqrt(1.5 + z[0] * z[0]);
    out[2] = atan2(z[2], 1.0 + z[1] * z[1]) + pow(1.2 + z[3] * z[3], 1.7) + tanh(z[6] * z[0]);
    out[3] = fmax(z[4], z[5] * z[5]) + abs(z[6]) * 2.0 - 3.0 / (2.0 + z[1] * z[1]);
    out[4] = T(4.0);
    out[5] = z[6] - 0.5 * z[4] + z[3] / z[6] + (z[5] * 0.0);
  }
};

std::vector<double> random_point(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> z(Mixed::kIn);
  for (double& v : z) v = u(rng);
  z[6] = 0.5 + std::abs(z[6]);  // away from 0 (abs, the division)
  return z;
}

struct Recorded {
  Tape tape;
  std::vector<Taped> out;
};

void record(const std::vector<double>& z, Recorded* r) {
  r->tape.clear();
  std::vector<Taped> in;
  for (double v : z) in.push_back(r->tape.input(v));
  r->out.assign(Mixed::kOut, Taped());
  Mixed{}(in.data(), r->out.data());
}

TEST(Tape, ValuesJacobianAndHessianMatchDualNumbersAndDifferences) {
  std::mt19937 rng(7);
  TapeSweeper sweeper;
  AdScratch scratch;
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<double> z = random_point(rng);
    Recorded rec;
    record(z, &rec);
    const TapeSparsity pattern = tape_sparsity(rec.tape, Mixed::kIn, rec.out.data(), Mixed::kOut);
    const HessianSeeds seeds = hessian_seeds(pattern);

    std::vector<double> f(Mixed::kOut), J_dual(Mixed::kOut * Mixed::kIn),
        J(Mixed::kOut * Mixed::kIn);
    ASSERT_TRUE(ad_jacobian(Mixed{}, Mixed::kIn, Mixed::kOut, z.data(), f.data(), J_dual.data(),
                            scratch, true));
    for (int r = 0; r < Mixed::kOut; ++r)
      EXPECT_NEAR(rec.out[r].v, f[r], 1e-12 * (1.0 + std::abs(f[r])));
    ASSERT_TRUE(sweeper.jacobian(rec.tape, seeds, rec.out.data(), Mixed::kOut, J.data()));
    for (std::size_t e = 0; e < J.size(); ++e)
      EXPECT_NEAR(J[e], J_dual[e], 1e-12 * (1.0 + std::abs(J_dual[e])));

    std::vector<double> w(Mixed::kOut);
    std::normal_distribution<double> g;
    for (double& v : w) v = g(rng);
    std::vector<double> H_dual(Mixed::kIn * Mixed::kIn), H(Mixed::kIn * Mixed::kIn);
    ASSERT_TRUE(
        ad_hessian(Mixed{}, Mixed::kIn, Mixed::kOut, z.data(), w.data(), H_dual.data(), scratch));
    ASSERT_TRUE(sweeper.hessian(rec.tape, seeds, rec.out.data(), Mixed::kOut, w.data(), H.data()));
    for (std::size_t e = 0; e < H.size(); ++e)
      EXPECT_NEAR(H[e], H_dual[e], 1e-11 * (1.0 + std::abs(H_dual[e])));

    // Central differences of the Jacobian's weighted rows: w^T J(z + h e_c) column by column.
    const double h = 1e-5;
    for (int c = 0; c < Mixed::kIn; ++c) {
      std::vector<double> zp = z, zm = z, Jp(J.size()), Jm(J.size()), fp(Mixed::kOut);
      zp[c] += h;
      zm[c] -= h;
      ad_jacobian(Mixed{}, Mixed::kIn, Mixed::kOut, zp.data(), fp.data(), Jp.data(), scratch, true);
      ad_jacobian(Mixed{}, Mixed::kIn, Mixed::kOut, zm.data(), fp.data(), Jm.data(), scratch, true);
      for (int r = 0; r < Mixed::kIn; ++r) {
        double fd = 0.0;
        for (int o = 0; o < Mixed::kOut; ++o)
          fd += w[o] * (Jp[o * Mixed::kIn + r] - Jm[o * Mixed::kIn + r]) / (2 * h);
        EXPECT_NEAR(H[r * Mixed::kIn + c], fd, 1e-6 * (1.0 + std::abs(fd)))
            << "entry " << r << ", " << c;
      }
    }
  }
}

TEST(Tape, PatternCoversEveryNonzeroAndLinearInputsGetNoSeed) {
  std::mt19937 rng(11);
  AdScratch scratch;
  Recorded rec;
  record(random_point(rng), &rec);
  const TapeSparsity pattern = tape_sparsity(rec.tape, Mixed::kIn, rec.out.data(), Mixed::kOut);
  // The constant output and the product by the constant 0 depend on nothing.
  EXPECT_TRUE(pattern.jacobian[4].empty());
  EXPECT_EQ(pattern.jacobian[5], (std::vector<int>{3, 4, 6}));
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<double> z = random_point(rng);
    std::vector<double> f(Mixed::kOut), J(Mixed::kOut * Mixed::kIn), H(Mixed::kIn * Mixed::kIn),
        w(Mixed::kOut, 1.0);
    ad_jacobian(Mixed{}, Mixed::kIn, Mixed::kOut, z.data(), f.data(), J.data(), scratch, true);
    for (int r = 0; r < Mixed::kOut; ++r)
      for (int c = 0; c < Mixed::kIn; ++c)
        if (J[r * Mixed::kIn + c] != 0.0) {
          const auto& cols = pattern.jacobian[r];
          EXPECT_TRUE(std::find(cols.begin(), cols.end(), c) != cols.end()) << r << ", " << c;
        }
    for (int k = 0; k < Mixed::kOut; ++k) {
      std::fill(w.begin(), w.end(), 0.0);
      w[k] = 1.0;
      ad_hessian(Mixed{}, Mixed::kIn, Mixed::kOut, z.data(), w.data(), H.data(), scratch);
      for (int r = 0; r < Mixed::kIn; ++r)
        for (int c = 0; c <= r; ++c)
          if (H[r * Mixed::kIn + c] != 0.0)
            EXPECT_TRUE(std::binary_search(pattern.hessian.begin(), pattern.hessian.end(),
                                           std::make_pair(r, c)))
                << "output " << k << " entry " << r << ", " << c;
    }
  }
  // out[0] is bilinear: z4 and z5 interact only with z0..z2 (and not with each other), so
  // their entries are read from the angle's and the vector's columns. fmax keeps z4 and z5
  // in out[3]'s pattern, linear there; z5 * z5 gives (5, 5) a seed.
  const HessianSeeds seeds = hessian_seeds(pattern);
  EXPECT_EQ(seeds.colour[4], -1);
  EXPECT_GE(seeds.colour[5], 0);
  EXPECT_LT(seeds.colours, Mixed::kIn);
}

// A dense block of 20 inputs in which half enter linearly: seeds only for the other half.
struct HalfLinear {
  template <class T>
  void operator()(const T* z, T* out) const {
    using std::sin;
    T s(0.0);
    for (int i = 0; i < 10; ++i) s += sin(z[i] * z[(i + 1) % 10]) * z[10 + i];
    out[0] = s;
    out[1] = z[10] + z[19];
  }
};

TEST(Tape, ColouringSeedsOnlyTheNonlinearHalf) {
  Tape tape;
  std::vector<Taped> in, out(2);
  for (int i = 0; i < 20; ++i) in.push_back(tape.input(0.1 * i - 0.7));
  HalfLinear{}(in.data(), out.data());
  const TapeSparsity pattern = tape_sparsity(tape, 20, out.data(), 2);
  const HessianSeeds seeds = hessian_seeds(pattern);
  for (int i = 10; i < 20; ++i) EXPECT_EQ(seeds.colour[i], -1) << i;
  EXPECT_LE(seeds.colours, 10);
  std::vector<double> z(20), w{1.3, -2.0}, H(400), Hd(400);
  for (int i = 0; i < 20; ++i) z[i] = 0.1 * i - 0.7;
  TapeSweeper sweeper;
  AdScratch scratch;
  ASSERT_TRUE(sweeper.hessian(tape, seeds, out.data(), 2, w.data(), H.data()));
  ASSERT_TRUE(ad_hessian(HalfLinear{}, 20, 2, z.data(), w.data(), Hd.data(), scratch));
  for (int e = 0; e < 400; ++e) EXPECT_NEAR(H[e], Hd[e], 1e-12) << e / 20 << ", " << e % 20;
}

// H S with every input its own seed holds each entry twice, H(r, c) in column c and H(c, r)
// in column r, from different sums of the reverse sweep: reading every entry both ways gives
// the same matrix to rounding.
TEST(Tape, TheSecondOrderSweepIsSymmetric) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    Recorded rec;
    record(random_point(rng), &rec);
    HessianSeeds below, above;
    for (HessianSeeds* s : {&below, &above}) {
      s->colour.resize(Mixed::kIn);
      s->colours = Mixed::kIn;
      for (int j = 0; j < Mixed::kIn; ++j) s->colour[j] = j;
      for (int r = 0; r < Mixed::kIn; ++r)
        for (int c = 0; c <= r; ++c) {
          s->entries.emplace_back(r, c);
          s->read_input.push_back(s == &below ? r : c);
          s->read_colour.push_back(s == &below ? c : r);
        }
    }
    std::vector<double> w(Mixed::kOut), Hb(Mixed::kIn * Mixed::kIn), Ha(Hb.size());
    std::normal_distribution<double> g;
    for (double& v : w) v = g(rng);
    TapeSweeper sweeper;
    ASSERT_TRUE(sweeper.hessian(rec.tape, below, rec.out.data(), Mixed::kOut, w.data(), Hb.data()));
    ASSERT_TRUE(sweeper.hessian(rec.tape, above, rec.out.data(), Mixed::kOut, w.data(), Ha.data()));
    double largest = 0.0;
    for (double v : Hb) largest = std::max(largest, std::abs(v));
    ASSERT_GT(largest, 0.1);
    for (std::size_t e = 0; e < Hb.size(); ++e) EXPECT_NEAR(Hb[e], Ha[e], 1e-14 * largest) << e;
  }
}

TEST(Tape, RecordingsNeverCompareEqualByteForByte) {
  Tape tape;
  const Taped a = tape.input(1.0);
  tape.clear();
  const Taped b = tape.input(1.0);
  EXPECT_NE(std::memcmp(&a, &b, sizeof(Taped)), 0);
  EXPECT_TRUE(carries_no_derivative(Taped(2.0)));
  EXPECT_FALSE(carries_no_derivative(b));
}

TEST(Tape, NonFiniteDerivativesAreReported) {
  Tape tape;
  std::vector<Taped> in{tape.input(0.0)}, out(1);
  using std::sqrt;
  out[0] = sqrt(in[0]);  // infinite derivative at 0
  const TapeSparsity pattern = tape_sparsity(tape, 1, out.data(), 1);
  const HessianSeeds seeds = hessian_seeds(pattern);
  TapeSweeper sweeper;
  double J = 0, H = 0, w = 1.0;
  EXPECT_FALSE(sweeper.jacobian(tape, seeds, out.data(), 1, &J));
  EXPECT_FALSE(sweeper.hessian(tape, seeds, out.data(), 1, &w, &H));
}

}  // namespace
}  // namespace galileo
