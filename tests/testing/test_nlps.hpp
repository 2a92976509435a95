#pragma once

// Small NLPs with known optima for the backend conformance suite. Each is written once as a
// templated function; exact derivatives come from Galileo's dual numbers (no differences).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "galileo/core/nlp.hpp"

namespace galileo::testing {

/// An NLP from templated callables: objective f(x), constraints g(x) (m entries), and, when
/// num_residuals > 0, residuals r(x) with f = 1/2 |r|^2 + f_rest. Dense derivative structures.
class SmallNlp : public Nlp {
 public:
  struct Functions {
    std::function<double(const double*)> f;
    std::function<void(const double*, double* grad)> grad;
    std::function<void(const double*, double* g)> g;
    std::function<void(const double*, double* jac)> jac;                      // m x n, row-major
    std::function<void(const double*, double, const double*, double*)> hess;  // n x n
    int num_residuals = 0;
    std::function<void(const double*, double* r)> r;
    std::function<void(const double*, double* jac)> rjac;  // nr x n, row-major
  };
  SmallNlp(int n, int m, std::vector<double> xl, std::vector<double> xu, std::vector<double> gl,
           std::vector<double> gu, std::vector<double> x0, Functions fns);

  int num_variables() const override { return n_; }
  int num_constraints() const override { return m_; }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override;
  void initial_point(double* x) const override;
  bool objective(const double* x, double* f) override;
  bool gradient(const double* x, double* g) override;
  bool constraints(const double* x, double* g) override;
  int jacobian_nonzeros() const override { return n_ * m_; }
  void jacobian_structure(int* rows, int* cols) const override;
  bool jacobian(const double* x, double* values) override;
  int hessian_nonzeros() const override { return n_ * (n_ + 1) / 2; }
  void hessian_structure(int* rows, int* cols) const override;
  bool hessian(const double* x, double sigma, const double* lambda, double* values) override;
  int num_residuals() const override { return fns_.num_residuals; }
  bool residuals(const double* x, double* r) override;
  int residual_jacobian_nonzeros() const override { return fns_.num_residuals * n_; }
  void residual_jacobian_structure(int* rows, int* cols) const override;
  bool residual_jacobian(const double* x, double* values) override;

 private:
  int n_, m_;
  std::vector<double> xl_, xu_, gl_, gu_, x0_;
  Functions fns_;
};

/// A problem with its known answer.
struct KnownProblem {
  std::string name;
  std::unique_ptr<Nlp> nlp;
  double objective = 0;  ///< f* (NaN when there is none: infeasible, unbounded)
  std::string source;    ///< where the value comes from
};

KnownProblem LinearProgram();        ///< min -x1 - 2 x2, two inequalities, x >= 0: f* = -5
KnownProblem ConvexQp();             ///< equality and an active bound: f* = -2/3
KnownProblem Hs071();                ///< Hock-Schittkowski 71: f* = 17.0140172891518
KnownProblem BoundedLeastSquares();  ///< a Rosenbrock pair of residuals with x1 <= 0.5: f* = 1/8
KnownProblem InfeasibleProblem();    ///< inside the unit disc and x1 + x2 >= 3
KnownProblem UnboundedProblem();     ///< min -x1 with x1 = x2 free

}  // namespace galileo::testing
