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
  jac_.resize(nnz);
  res_.resize(m);
  inner_id_ = inner().structure_id();
  if (like != nullptr && inner_id_ != 0 && like->inner_id_ == inner_id_) {
    pattern_ = like->pattern_;
    reused_ = true;
    id_ = like->id_;
  } else {
    std::vector<int> res_rows(nnz), res_cols(nnz);
    if (nnz > 0) inner().residual_jacobian_structure(res_rows.data(), res_cols.data());
    if (like != nullptr && like->res_.size() == res_.size() &&
        like->pattern_->res_rows == res_rows && like->pattern_->res_cols == res_cols) {
      pattern_ = like->pattern_;
      reused_ = true;
    } else {
      pattern_ = make_pattern(std::move(res_rows), std::move(res_cols), m);
    }
    // The Jacobian is inner's: an id of its own only when inner has one to pair it with.
    id_ = inner_id_ != 0 ? Nlp::new_structure_id() : 0;
  }
  block_.resize(pattern_->block_size);
  gram_.resize(pattern_->gram_size);
}

std::shared_ptr<const GaussNewtonNlp::Pattern> GaussNewtonNlp::make_pattern(
    std::vector<int> res_rows, std::vector<int> res_cols, int m) {
  auto p = std::make_shared<Pattern>();
  p->res_rows = std::move(res_rows);
  p->res_cols = std::move(res_cols);
  const std::vector<int>& r = p->res_rows;
  const std::vector<int>& c = p->res_cols;
  const int nnz = static_cast<int>(r.size());
  // The entries of each residual row, in their order (a counting sort by row).
  p->row_start.assign(m + 1, 0);
  for (int k = 0; k < nnz; ++k) ++p->row_start[r[k] + 1];
  for (int row = 0; row < m; ++row) p->row_start[row + 1] += p->row_start[row];
  p->row_entries.resize(nnz);
  std::vector<int> fill(p->row_start.begin(), p->row_start.end() - 1);
  for (int k = 0; k < nnz; ++k) p->row_entries[fill[r[k]]++] = k;
  const auto column = [&](int row, int i) { return c[p->row_entries[p->row_start[row] + i]]; };
  const auto width = [&](int row) { return p->row_start[row + 1] - p->row_start[row]; };
  // Each pair (lower triangle) of a run's columns is looked up once.
  std::unordered_map<long long, int> index;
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
    Run run{row, end, w, static_cast<int>(p->pairs.size()), 0};
    for (int i = 0; i < w; ++i) {
      for (int j = 0; j < w; ++j) {
        const int ci = column(row, i), cj = column(row, j);
        if (ci < cj) continue;
        const long long key = (static_cast<long long>(ci) << 32) | static_cast<unsigned>(cj);
        auto it = index.find(key);
        if (it == index.end()) {
          it = index.emplace(key, static_cast<int>(p->rows.size())).first;
          p->rows.push_back(ci);
          p->cols.push_back(cj);
        }
        p->pairs.push_back({i, j, it->second});
      }
    }
    run.end_pair = static_cast<int>(p->pairs.size());
    p->runs.push_back(run);
    p->block_size = std::max(p->block_size, static_cast<std::size_t>(end - row) * w);
    p->gram_size = std::max(p->gram_size, static_cast<std::size_t>(w) * w);
    row = end;
  }
  return p;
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
  std::copy(pattern_->rows.begin(), pattern_->rows.end(), rows);
  std::copy(pattern_->cols.begin(), pattern_->cols.end(), cols);
}

bool GaussNewtonNlp::hessian(const double* x, double objective_factor, const double*,
                             double* values) {
  const Pattern& pat = *pattern_;
  std::fill(values, values + pat.rows.size(), 0.0);
  if (jac_.empty()) return true;
  if (!inner().residual_jacobian(x, jac_.data())) return false;
  // Per run, the Gram matrix G = J^T J of its dense block J (rows x width, BLAS-3), then
  // one scatter of its lower triangle: on the Go1's MPC (8 runs of 48 rows by 48 columns)
  // the products row by row through the pair indices took 0.45 ms of each cycle.
  for (const Run& run : pat.runs) {
    const int rows = run.end_row - run.first_row, w = run.width;
    Eigen::Map<Eigen::MatrixXd> J(block_.data(), rows, w), G(gram_.data(), w, w);
    for (int r = 0; r < rows; ++r) {
      const int* e = pat.row_entries.data() + pat.row_start[run.first_row + r];
      for (int i = 0; i < w; ++i) J(r, i) = jac_[e[i]];
    }
    G.setZero();
    G.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
    for (int k = run.first_pair; k < run.end_pair; ++k) {
      const Pair& p = pat.pairs[k];
      values[p.hessian] += objective_factor * (p.i >= p.j ? G(p.i, p.j) : G(p.j, p.i));
    }
  }
  return true;
}

}  // namespace galileo
