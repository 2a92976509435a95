// Portable and native code (the root CMakeLists.txt's GALILEO_ARCH_FLAGS) share Eigen objects
// across Galileo's libraries and plugins: galileo::core fixes Eigen's alignment so that both
// agree on heap blocks and fixed-size layouts. This file is portable; eigen_abi_native.cpp is
// built for the building machine's instruction set.

#include <gtest/gtest.h>

#include <cstdint>

#include "core/eigen_abi_native.hpp"

namespace galileo::testing {
namespace {

TEST(EigenAbi, AlignmentIsTheSameForEveryInstructionSet) {
  EXPECT_EQ(native_max_align_bytes(), EIGEN_MAX_ALIGN_BYTES);
  EXPECT_EQ(native_alignof_matrix4d(), alignof(Eigen::Matrix4d));
  EXPECT_EQ(native_sizeof_fixed_struct(), sizeof(FixedStruct));
}

TEST(EigenAbi, HeapBlocksCrossInstructionSets) {
  // Allocated here, read with aligned loads and freed there: the block must meet the native
  // side's alignment, which a 16-byte malloc meets only by chance.
  for (int n : {3, 17, 1000}) {
    Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
    ASSERT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % native_max_align_bytes(), 0u) << n;
    EXPECT_NEAR(native_sum_and_shrink(&v), 0.5 * n, 1e-12 * n) << n;
    EXPECT_EQ(v.size(), 1);
  }
  // Allocated there, freed here.
  Eigen::VectorXd w = native_vector(257);
  ASSERT_EQ(reinterpret_cast<std::uintptr_t>(w.data()) % EIGEN_MAX_ALIGN_BYTES, 0u);
  EXPECT_DOUBLE_EQ(w(256), 1.0);
  w.resize(3);
  w.setZero();
  EXPECT_EQ(w.sum(), 0.0);
}

}  // namespace
}  // namespace galileo::testing
