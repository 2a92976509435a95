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
class GALILEO_API GaussNewtonNlp final : public Nlp {
 public:
  explicit GaussNewtonNlp(Nlp& inner);

  /// |f(x) - 1/2 |r(x)|^2| / max(1, |f(x)|): zero when the objective is all least squares.
  /// False if an evaluation fails.
  bool objective_mismatch(const double* x, double* mismatch);

  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    inner_.bounds(xl, xu, gl, gu);
  }
  void initial_point(double* x) const override { inner_.initial_point(x); }
  bool objective(const double* x, double* f) override { return inner_.objective(x, f); }
  bool gradient(const double* x, double* g) override { return inner_.gradient(x, g); }
  bool constraints(const double* x, double* g) override { return inner_.constraints(x, g); }
  int jacobian_nonzeros() const override { return inner_.jacobian_nonzeros(); }
  void jacobian_structure(int* r, int* c) const override { inner_.jacobian_structure(r, c); }
  bool jacobian(const double* x, double* v) override { return inner_.jacobian(x, v); }
  int hessian_nonzeros() const override { return static_cast<int>(rows_.size()); }
  void hessian_structure(int* rows, int* cols) const override;
  bool hessian(const double* x, double objective_factor, const double* multipliers,
               double* values) override;
  int num_residuals() const override { return inner_.num_residuals(); }
  bool residuals(const double* x, double* r) override { return inner_.residuals(x, r); }
  int residual_jacobian_nonzeros() const override { return inner_.residual_jacobian_nonzeros(); }
  void residual_jacobian_structure(int* r, int* c) const override {
    inner_.residual_jacobian_structure(r, c);
  }
  bool residual_jacobian(const double* x, double* v) override { return inner_.residual_jacobian(x, v); }
  std::string failure_message() const override { return inner_.failure_message(); }
  std::string variable_name(int i) const override { return inner_.variable_name(i); }
  std::string constraint_name(int j) const override { return inner_.constraint_name(j); }

 private:
  struct Product {
    int hessian;     // index into the Hessian's values
    int left, right;  // indices into the residual Jacobian's values
  };
  Nlp& inner_;
  std::vector<int> rows_, cols_;
  std::vector<Product> products_;
  std::vector<double> jac_, res_;
};

}  // namespace galileo
