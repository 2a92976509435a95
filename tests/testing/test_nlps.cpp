#include "testing/test_nlps.hpp"

#include <cmath>
#include <limits>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::testing {

namespace {

// Builds the derivative callables of SmallNlp from templated objective, constraints and
// (optional) residuals by forward-mode AD.
template <class F, class G>
SmallNlp::Functions functions(int n, int m, F f, G g) {
  SmallNlp::Functions fns;
  auto fv = [f](const auto* x, auto* out) { out[0] = f(x); };
  fns.f = [f](const double* x) { return f(x); };
  fns.grad = [fv, n](const double* x, double* grad) {
    AdScratch s;
    double val;
    ad_jacobian(fv, n, 1, x, &val, grad, s);
  };
  fns.g = [g](const double* x, double* c) { g(x, c); };
  fns.jac = [g, n, m](const double* x, double* jac) {
    AdScratch s;
    std::vector<double> val(m), J(m * n);
    ad_jacobian(g, n, m, x, val.data(), J.data(), s);
    for (int r = 0; r < m; ++r)
      for (int c = 0; c < n; ++c) jac[r * n + c] = J[r + c * m];
  };
  fns.hess = [fv, g, n, m](const double* x, double sigma, const double* lambda, double* H) {
    AdScratch s;
    std::vector<double> Hf(n * n), Hg(n * n);
    const double w = sigma;
    ad_hessian(fv, n, 1, x, &w, Hf.data(), s);
    if (m > 0) ad_hessian(g, n, m, x, lambda, Hg.data(), s);
    for (int i = 0; i < n * n; ++i) H[i] = Hf[i] + (m > 0 ? Hg[i] : 0.0);
  };
  return fns;
}

template <class R>
void add_residuals(SmallNlp::Functions& fns, int n, int nr, R r) {
  fns.num_residuals = nr;
  fns.r = [r](const double* x, double* out) { r(x, out); };
  fns.rjac = [r, n, nr](const double* x, double* jac) {
    AdScratch s;
    std::vector<double> val(nr), J(nr * n);
    ad_jacobian(r, n, nr, x, val.data(), J.data(), s);
    for (int i = 0; i < nr; ++i)
      for (int c = 0; c < n; ++c) jac[i * n + c] = J[i + c * nr];
  };
}

}  // namespace

SmallNlp::SmallNlp(int n, int m, std::vector<double> xl, std::vector<double> xu,
                   std::vector<double> gl, std::vector<double> gu, std::vector<double> x0,
                   Functions fns)
    : n_(n),
      m_(m),
      xl_(std::move(xl)),
      xu_(std::move(xu)),
      gl_(std::move(gl)),
      gu_(std::move(gu)),
      x0_(std::move(x0)),
      fns_(std::move(fns)) {}

void SmallNlp::bounds(double* xl, double* xu, double* gl, double* gu) const {
  std::copy(xl_.begin(), xl_.end(), xl);
  std::copy(xu_.begin(), xu_.end(), xu);
  std::copy(gl_.begin(), gl_.end(), gl);
  std::copy(gu_.begin(), gu_.end(), gu);
}
void SmallNlp::initial_point(double* x) const { std::copy(x0_.begin(), x0_.end(), x); }
bool SmallNlp::objective(const double* x, double* f) {
  *f = fns_.f(x);
  return std::isfinite(*f);
}
bool SmallNlp::gradient(const double* x, double* g) {
  fns_.grad(x, g);
  return true;
}
bool SmallNlp::constraints(const double* x, double* g) {
  if (m_ > 0) fns_.g(x, g);
  return true;
}
void SmallNlp::jacobian_structure(int* rows, int* cols) const {
  for (int r = 0; r < m_; ++r)
    for (int c = 0; c < n_; ++c) {
      rows[r * n_ + c] = r;
      cols[r * n_ + c] = c;
    }
}
bool SmallNlp::jacobian(const double* x, double* values) {
  if (m_ > 0) fns_.jac(x, values);
  return true;
}
void SmallNlp::hessian_structure(int* rows, int* cols) const {
  int k = 0;
  for (int r = 0; r < n_; ++r)
    for (int c = 0; c <= r; ++c) {
      rows[k] = r;
      cols[k++] = c;
    }
}
bool SmallNlp::hessian(const double* x, double sigma, const double* lambda, double* values) {
  std::vector<double> H(n_ * n_);
  fns_.hess(x, sigma, lambda, H.data());
  int k = 0;
  for (int r = 0; r < n_; ++r)
    for (int c = 0; c <= r; ++c) values[k++] = H[r + c * n_];
  return true;
}
bool SmallNlp::residuals(const double* x, double* r) {
  if (fns_.num_residuals == 0) return false;
  fns_.r(x, r);
  return true;
}
void SmallNlp::residual_jacobian_structure(int* rows, int* cols) const {
  for (int r = 0; r < fns_.num_residuals; ++r)
    for (int c = 0; c < n_; ++c) {
      rows[r * n_ + c] = r;
      cols[r * n_ + c] = c;
    }
}
bool SmallNlp::residual_jacobian(const double* x, double* values) {
  if (fns_.num_residuals == 0) return false;
  fns_.rjac(x, values);
  return true;
}

KnownProblem LinearProgram() {
  // min -x1 - 2 x2  s.t.  x1 + x2 <= 4,  x1 + 3 x2 <= 6,  x >= 0: the vertex (3, 1).
  auto f = [](const auto* x) { return -x[0] - 2.0 * x[1]; };
  auto g = [](const auto* x, auto* c) {
    c[0] = x[0] + x[1];
    c[1] = x[0] + 3.0 * x[1];
  };
  return {"linear_program",
          std::make_unique<SmallNlp>(
              2, 2, std::vector<double>{0, 0}, std::vector<double>{kInfinity, kInfinity},
              std::vector<double>{-kInfinity, -kInfinity}, std::vector<double>{4, 6},
              std::vector<double>{0.5, 0.5}, functions(2, 2, f, g)),
          -5.0, "vertex (3, 1), by hand"};
}

KnownProblem ConvexQp() {
  // min 1/2 x1^2 + x2^2 + 1/2 x3^2 - x1 - x2  s.t.  x1 + x2 + x3 = 1,  x3 >= 0.
  // KKT: x3 = 0 active, x = (2/3, 1/3, 0), multiplier 1/3 on both.
  auto f = [](const auto* x) {
    return 0.5 * x[0] * x[0] + x[1] * x[1] + 0.5 * x[2] * x[2] - x[0] - x[1];
  };
  auto g = [](const auto* x, auto* c) { c[0] = x[0] + x[1] + x[2]; };
  return {"convex_qp",
          std::make_unique<SmallNlp>(3, 1, std::vector<double>{-kInfinity, -kInfinity, 0},
                                     std::vector<double>{kInfinity, kInfinity, kInfinity},
                                     std::vector<double>{1}, std::vector<double>{1},
                                     std::vector<double>{0, 0, 1}, functions(3, 1, f, g)),
          -2.0 / 3.0, "KKT conditions, by hand"};
}

KnownProblem Hs071() {
  // Hock and Schittkowski problem 71 (the Ipopt tutorial problem).
  auto f = [](const auto* x) { return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]; };
  auto g = [](const auto* x, auto* c) {
    c[0] = x[0] * x[1] * x[2] * x[3];
    c[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
  };
  return {
      "hs071",
      std::make_unique<SmallNlp>(4, 2, std::vector<double>(4, 1.0), std::vector<double>(4, 5.0),
                                 std::vector<double>{25, 40}, std::vector<double>{kInfinity, 40},
                                 std::vector<double>{1, 5, 5, 1}, functions(4, 2, f, g)),
      17.0140172891518, "Hock and Schittkowski 1981, problem 71"};
}

KnownProblem BoundedLeastSquares() {
  // r = (10 (x2 - x1^2), 1 - x1) with x1 <= 0.5: the bound is active, x* = (0.5, 0.25),
  // f* = 1/2 (0 + 0.25) = 1/8.
  auto r = [](const auto* x, auto* out) {
    out[0] = 10.0 * (x[1] - x[0] * x[0]);
    out[1] = 1.0 - x[0];
  };
  auto f = [r](const auto* x) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(*x)>>;
    T res[2];
    r(x, res);
    return 0.5 * (res[0] * res[0] + res[1] * res[1]);
  };
  auto g = [](const auto*, auto*) {};
  SmallNlp::Functions fns = functions(2, 0, f, g);
  add_residuals(fns, 2, 2, r);
  return {"bounded_least_squares",
          std::make_unique<SmallNlp>(2, 0, std::vector<double>{-2, -kInfinity},
                                     std::vector<double>{0.5, kInfinity}, std::vector<double>{},
                                     std::vector<double>{}, std::vector<double>{-1.2, 1.0}, fns),
          0.125, "active bound, by hand"};
}

KnownProblem InfeasibleProblem() {
  // x1^2 + x2^2 <= 1 and x1 + x2 >= 3 have no common point.
  auto f = [](const auto* x) { return x[0] * x[0] + x[1]; };
  auto g = [](const auto* x, auto* c) {
    c[0] = x[0] * x[0] + x[1] * x[1];
    c[1] = x[0] + x[1];
  };
  return {"infeasible",
          std::make_unique<SmallNlp>(2, 2, std::vector<double>{-kInfinity, -kInfinity},
                                     std::vector<double>{kInfinity, kInfinity},
                                     std::vector<double>{-kInfinity, 3},
                                     std::vector<double>{1, kInfinity},
                                     std::vector<double>{0.2, 0.3}, functions(2, 2, f, g)),
          kNaN, "no feasible point"};
}

KnownProblem UnboundedProblem() {
  // min -x1 - x2 with x1 = x2 and no bounds.
  auto f = [](const auto* x) { return -x[0] - x[1]; };
  auto g = [](const auto* x, auto* c) { c[0] = x[0] - x[1]; };
  return {"unbounded",
          std::make_unique<SmallNlp>(2, 1, std::vector<double>{-kInfinity, -kInfinity},
                                     std::vector<double>{kInfinity, kInfinity},
                                     std::vector<double>{0}, std::vector<double>{0},
                                     std::vector<double>{0, 0}, functions(2, 1, f, g)),
          kNaN, "f -> -infinity along x1 = x2"};
}

}  // namespace galileo::testing
