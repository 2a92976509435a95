#include "galileo/core/gauss_newton.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

namespace galileo {

GaussNewtonNlp::GaussNewtonNlp(Nlp& wrapped) : ForwardingNlp(wrapped) {
  const int nnz = inner().residual_jacobian_nonzeros();
  std::vector<int> r(nnz), c(nnz);
  if (nnz > 0) inner().residual_jacobian_structure(r.data(), c.data());
  // Entries of each residual row, then every pair of them (lower triangle) is one product.
  std::vector<std::vector<int>> by_row(inner().num_residuals());
  for (int k = 0; k < nnz; ++k) by_row[r[k]].push_back(k);
  // Rows of one collocation point share their columns: the Hessian entries of each run of
  // rows with equal columns are looked up once, not once per row (the MPC rebuilds this
  // structure every cycle).
  std::unordered_map<long long, int> index;
  std::vector<int> pair_index;  // per (i, j) of the current run's columns, -1 below the diagonal
  for (std::size_t row = 0; row < by_row.size();) {
    const std::vector<int>& first = by_row[row];
    auto same_columns = [&](const std::vector<int>& e) {
      if (e.size() != first.size()) return false;
      for (std::size_t i = 0; i < e.size(); ++i)
        if (c[e[i]] != c[first[i]]) return false;
      return true;
    };
    std::size_t end = row + 1;
    while (end < by_row.size() && same_columns(by_row[end])) ++end;
    const std::size_t s = first.size();
    pair_index.assign(s * s, -1);
    for (std::size_t i = 0; i < s; ++i) {
      for (std::size_t j = 0; j < s; ++j) {
        if (c[first[i]] < c[first[j]]) continue;
        const long long key = (static_cast<long long>(c[first[i]]) << 32) | static_cast<unsigned>(c[first[j]]);
        auto it = index.find(key);
        if (it == index.end()) {
          it = index.emplace(key, static_cast<int>(rows_.size())).first;
          rows_.push_back(c[first[i]]);
          cols_.push_back(c[first[j]]);
        }
        pair_index[i * s + j] = it->second;
      }
    }
    for (std::size_t r = row; r < end; ++r)
      for (std::size_t i = 0; i < s; ++i)
        for (std::size_t j = 0; j < s; ++j)
          if (pair_index[i * s + j] >= 0) products_.push_back({pair_index[i * s + j], by_row[r][i], by_row[r][j]});
    row = end;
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
