#include "galileo/core/gauss_newton.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace galileo {

GaussNewtonNlp::GaussNewtonNlp(Nlp& wrapped) : ForwardingNlp(wrapped) {
  const int nnz = inner().residual_jacobian_nonzeros();
  std::vector<int> r(nnz), c(nnz);
  if (nnz > 0) inner().residual_jacobian_structure(r.data(), c.data());
  // Entries of each residual row, then every pair of them (lower triangle) is one product.
  std::vector<std::vector<int>> by_row(inner().num_residuals());
  for (int k = 0; k < nnz; ++k) by_row[r[k]].push_back(k);
  std::map<std::pair<int, int>, int> index;
  for (const auto& entries : by_row) {
    for (int a : entries) {
      for (int b : entries) {
        if (c[a] < c[b]) continue;
        const auto key = std::make_pair(c[a], c[b]);
        auto it = index.find(key);
        if (it == index.end()) {
          it = index.emplace(key, static_cast<int>(rows_.size())).first;
          rows_.push_back(c[a]);
          cols_.push_back(c[b]);
        }
        products_.push_back({it->second, a, b});
      }
    }
  }
  jac_.resize(nnz);
  res_.resize(inner().num_residuals());
}

bool GaussNewtonNlp::objective_mismatch(const double* x, double* mismatch) {
  double f = 0;
  if (!inner().objective(x, &f) || !inner().residuals(x, res_.data())) return false;
  double half_sq = 0;
  for (double v : res_) half_sq += 0.5 * v * v;
  *mismatch = std::fabs(f - half_sq) / std::max(1.0, std::fabs(f));
  return true;
}

void GaussNewtonNlp::hessian_structure(int* rows, int* cols) const {
  std::copy(rows_.begin(), rows_.end(), rows);
  std::copy(cols_.begin(), cols_.end(), cols);
}

bool GaussNewtonNlp::hessian(const double* x, double objective_factor, const double*,
                             double* values) {
  std::fill(values, values + rows_.size(), 0.0);
  if (jac_.empty()) return true;
  if (!inner().residual_jacobian(x, jac_.data())) return false;
  for (const Product& p : products_) values[p.hessian] += objective_factor * jac_[p.left] * jac_[p.right];
  return true;
}

}  // namespace galileo
