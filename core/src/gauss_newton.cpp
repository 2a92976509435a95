#include "galileo/core/gauss_newton.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

namespace galileo {

GaussNewtonNlp::GaussNewtonNlp(Nlp& wrapped) : GaussNewtonNlp(wrapped, nullptr) {}

GaussNewtonNlp::GaussNewtonNlp(Nlp& wrapped, const GaussNewtonNlp* like) : ForwardingNlp(wrapped) {
  const int nnz = inner().residual_jacobian_nonzeros();
  const int m = inner().num_residuals();
  res_rows_.resize(nnz);
  res_cols_.resize(nnz);
  if (nnz > 0) inner().residual_jacobian_structure(res_rows_.data(), res_cols_.data());
  jac_.resize(nnz);
  res_.resize(m);
  if (like != nullptr && like->res_.size() == res_.size() && like->res_rows_ == res_rows_ &&
      like->res_cols_ == res_cols_) {
    rows_ = like->rows_;
    cols_ = like->cols_;
    row_start_ = like->row_start_;
    row_entries_ = like->row_entries_;
    runs_ = like->runs_;
    pairs_ = like->pairs_;
    block_.resize(like->block_.size());
    gram_.resize(like->gram_.size());
    reused_ = true;
    return;
  }
  const std::vector<int>& r = res_rows_;
  const std::vector<int>& c = res_cols_;
  // The entries of each residual row, in their order (a counting sort by row).
  row_start_.assign(m + 1, 0);
  for (int k = 0; k < nnz; ++k) ++row_start_[r[k] + 1];
  for (int row = 0; row < m; ++row) row_start_[row + 1] += row_start_[row];
  row_entries_.resize(nnz);
  std::vector<int> fill(row_start_.begin(), row_start_.end() - 1);
  for (int k = 0; k < nnz; ++k) row_entries_[fill[r[k]]++] = k;
  const auto column = [&](int row, int i) { return c[row_entries_[row_start_[row] + i]]; };
  const auto width = [&](int row) { return row_start_[row + 1] - row_start_[row]; };
  // Each pair (lower triangle) of a run's columns is looked up once (the MPC rebuilds this
  // structure every cycle).
  std::unordered_map<long long, int> index;
  std::size_t block_size = 0, gram_size = 0;
  for (int row = 0; row < m;) {
    const int w = width(row);
    auto same_columns = [&](int other) {
      if (width(other) != w) return false;
      for (int i = 0; i < w; ++i)
        if (column(other, i) != column(row, i)) return false;
      return true;
    };
    int end = row + 1;
    while (end < m && same_columns(end)) ++end;
    Run run{row, end, w, static_cast<int>(pairs_.size()), 0};
    for (int i = 0; i < w; ++i) {
      for (int j = 0; j < w; ++j) {
        const int ci = column(row, i), cj = column(row, j);
        if (ci < cj) continue;
        const long long key = (static_cast<long long>(ci) << 32) | static_cast<unsigned>(cj);
        auto it = index.find(key);
        if (it == index.end()) {
          it = index.emplace(key, static_cast<int>(rows_.size())).first;
          rows_.push_back(ci);
          cols_.push_back(cj);
        }
        pairs_.push_back({i, j, it->second});
      }
    }
    run.end_pair = static_cast<int>(pairs_.size());
    runs_.push_back(run);
    block_size = std::max(block_size, static_cast<std::size_t>(end - row) * w);
    gram_size = std::max(gram_size, static_cast<std::size_t>(w) * w);
    row = end;
  }
  block_.resize(block_size);
  gram_.resize(gram_size);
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
  // Per run, the Gram matrix G = J^T J of its dense block J (rows x width, BLAS-3), then
  // one scatter of its lower triangle: on the Go1's MPC (8 runs of 48 rows by 48 columns)
  // the products row by row through the pair indices took 0.45 ms of each cycle.
  for (const Run& run : runs_) {
    const int rows = run.end_row - run.first_row, w = run.width;
    Eigen::Map<Eigen::MatrixXd> J(block_.data(), rows, w), G(gram_.data(), w, w);
    for (int r = 0; r < rows; ++r) {
      const int* e = row_entries_.data() + row_start_[run.first_row + r];
      for (int i = 0; i < w; ++i) J(r, i) = jac_[e[i]];
    }
    G.setZero();
    G.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
    for (int k = run.first_pair; k < run.end_pair; ++k) {
      const Pair& p = pairs_[k];
      values[p.hessian] += objective_factor * (p.i >= p.j ? G(p.i, p.j) : G(p.j, p.i));
    }
  }
  return true;
}

}  // namespace galileo
