#pragma once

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

  /// |f(x) - 1/2 |r(x)|^2| / max(1, |f(x)|): zero when the objective is all least squares.
  /// False if an evaluation fails.
  bool objective_mismatch(const double* x, double* mismatch);

  int hessian_nonzeros() const override { return static_cast<int>(rows_.size()); }
  void hessian_structure(int* rows, int* cols) const override;
  bool hessian(const double* x, double objective_factor, const double* multipliers,
               double* values) override;

 private:
  struct Product {
    int hessian;     // index into the Hessian's values
    int left, right;  // indices into the residual Jacobian's values
  };
  std::vector<int> rows_, cols_;
  std::vector<Product> products_;
  std::vector<double> jac_, res_;
};

}  // namespace galileo
