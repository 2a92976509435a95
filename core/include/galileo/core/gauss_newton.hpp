#pragma once

#include <memory>
#include <vector>

#include "galileo/core/export.hpp"
#include "galileo/core/nlp.hpp"

namespace galileo {

/// An Nlp whose Hessian of the Lagrangian is the Gauss-Newton matrix of its least-squares
/// objective, sigma J_r^T J_r, with J_r the residual Jacobian (f = 1/2 |r|^2): the curvature
/// of the residuals and of the constraints is dropped. It is positive semidefinite and needs
/// only first derivatives, which pays off when the costs are tracking terms and the
/// constraints nearly linear near the solution. Everything else passes through.
///
/// The structure (the pairs of variables sharing a residual, lower triangle) is built once;
/// evaluation does not allocate.
class GALILEO_API GaussNewtonNlp final : public ForwardingNlp {
 public:
  explicit GaussNewtonNlp(Nlp& inner);
  /// The same, reusing the structure of `like` when its residual Jacobian has the same
  /// structure as inner's (an MPC's next cycle); otherwise building it. `like` may be null
  /// and need not outlive this object.
  GaussNewtonNlp(Nlp& inner, const GaussNewtonNlp* like);
  /// Whether the structure came from `like`.
  bool reused_structure() const { return reused_; }
  /// Its own: the Hessian's structure is not inner's. Shared with `like` when inner's id
  /// is like's inner's (then the residual Jacobian is not compared either).
  std::uint64_t structure_id() const override { return id_; }

  /// |f(x) - 1/2 |r(x)|^2| / max(1, |f(x)|): zero when the objective is all least squares.
  /// False if an evaluation fails.
  bool objective_mismatch(const double* x, double* mismatch);

  int hessian_nonzeros() const override { return static_cast<int>(pattern_->rows.size()); }
  void hessian_structure(int* rows, int* cols) const override;
  bool hessian(const double* x, double objective_factor, const double* multipliers,
               double* values) override;

 private:
  // One product J_r(row, i) J_r(row, j) of a row's i-th and j-th entries into a Hessian value.
  struct Pair {
    int i, j;
    int hessian;
  };
  // Consecutive residual rows with the same columns (the rows of one collocation point) share
  // their pairs: the structure is O(nnz + pairs per run), not O(rows x width^2).
  struct Run {
    int first_row, end_row, width;
    int first_pair, end_pair;
  };
  // The Hessian's structure from the residual Jacobian's: made once, then shared by the
  // wrappers of later NLPs of the same structure (an MPC's cycles), not copied.
  struct Pattern {
    std::vector<int> res_rows, res_cols;  // the residual Jacobian's structure it was built for
    std::vector<int> rows, cols;
    std::vector<int> row_start, row_entries;  // CSR: each residual row's Jacobian value indices
    std::vector<Run> runs;
    std::vector<Pair> pairs;
    std::size_t block_size = 0, gram_size = 0;
  };
  static std::shared_ptr<const Pattern> make_pattern(std::vector<int> res_rows,
                                                     std::vector<int> res_cols, int m);
  std::shared_ptr<const Pattern> pattern_;
  std::vector<double> jac_, res_;
  std::vector<double> block_, gram_;  // hessian()'s workspace: a run's Jacobian block, J^T J
  bool reused_ = false;
  std::uint64_t inner_id_ = 0, id_ = 0;
};

}  // namespace galileo
