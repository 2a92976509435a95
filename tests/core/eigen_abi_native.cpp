#include "eigen_abi_native.hpp"

namespace galileo::testing {

int native_max_align_bytes() { return EIGEN_MAX_ALIGN_BYTES; }
std::size_t native_alignof_matrix4d() { return alignof(Eigen::Matrix4d); }
std::size_t native_sizeof_fixed_struct() { return sizeof(FixedStruct); }

Eigen::VectorXd native_vector(int n) { return Eigen::VectorXd::LinSpaced(n, 0.0, 1.0); }

double native_sum_and_shrink(Eigen::VectorXd* v) {
  const double s = v->sum();
  v->resize(1);
  return s;
}

}  // namespace galileo::testing
