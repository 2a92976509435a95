#pragma once

// Functions compiled for the building machine's instruction set (GALILEO_ARCH_FLAGS), called
// from the portable test: the two sides of one Eigen ABI.

#include <Eigen/Core>
#include <cstddef>

namespace galileo::testing {

int native_max_align_bytes();
std::size_t native_alignof_matrix4d();
std::size_t native_sizeof_fixed_struct();
/// Allocated by native code; the caller frees it.
Eigen::VectorXd native_vector(int n);
/// Reads v with the native vector width's aligned loads, then frees it (resize to 1).
double native_sum_and_shrink(Eigen::VectorXd* v);

/// A struct with fixed-size members, laid out alike on both sides.
struct FixedStruct {
  double a;
  Eigen::Matrix4d m;
  Eigen::Vector4d v;
};

}  // namespace galileo::testing
