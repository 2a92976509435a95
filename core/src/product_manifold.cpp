#include "galileo/core/product_manifold.hpp"

#include <algorithm>

#include "galileo/core/error.hpp"

namespace galileo {

ProductManifold::ProductManifold(std::vector<std::shared_ptr<const Manifold>> factors)
    : factors_(std::move(factors)) {
  if (factors_.empty()) throw Error("a product manifold needs at least one factor");
  for (const auto& m : factors_) {
    ax_.push_back(nx_);
    at_.push_back(ndx_);
    ac_.push_back(nc_);
    nx_ += m->nx();
    ndx_ += m->ndx();
    nc_ += m->num_ambient_constraints();
  }
}

template <class F>
void ProductManifold::each(const F& f) const {
  for (std::size_t k = 0; k < factors_.size(); ++k) f(*factors_[k], ax_[k], at_[k], ac_[k]);
}

template <class F>
void ProductManifold::block_diagonal(double* J, const F& f) const {
  if (J == nullptr) return;
  std::fill(J, J + ndx_ * ndx_, 0.0);
  std::vector<double> block;
  each([&](const Manifold& m, int a, int t, int) {
    const int n = m.ndx();
    block.assign(n * n, 0.0);
    f(m, a, t, block.data());
    for (int c = 0; c < n; ++c)
      for (int r = 0; r < n; ++r) J[(t + r) + (t + c) * ndx_] = block[r + c * n];
  });
}

std::string ProductManifold::name() const {
  std::string out;
  for (const auto& m : factors_) out += (out.empty() ? "" : " x ") + m->name();
  return out;
}

void ProductManifold::identity(double* x) const {
  each([&](const Manifold& m, int a, int, int) { m.identity(x + a); });
}

void ProductManifold::plus(const double* x, const double* dx, double* out, double* J_out_x,
                           double* J_out_dx) const {
  each([&](const Manifold& m, int a, int t, int) { m.plus(x + a, dx + t, out + a); });
  if (J_out_x == nullptr && J_out_dx == nullptr) return;  // the hot path: no allocation
  std::vector<double> tmp(nx_);
  block_diagonal(J_out_x, [&](const Manifold& m, int a, int t, double* B) {
    m.plus(x + a, dx + t, tmp.data(), B, nullptr);
  });
  block_diagonal(J_out_dx, [&](const Manifold& m, int a, int t, double* B) {
    m.plus(x + a, dx + t, tmp.data(), nullptr, B);
  });
}

void ProductManifold::minus(const double* y, const double* x, double* out, double* J_out_y,
                            double* J_out_x) const {
  each([&](const Manifold& m, int a, int t, int) { m.minus(y + a, x + a, out + t); });
  if (J_out_y == nullptr && J_out_x == nullptr) return;
  std::vector<double> tmp(ndx_);
  block_diagonal(J_out_y, [&](const Manifold& m, int a, int, double* B) {
    m.minus(y + a, x + a, tmp.data(), B, nullptr);
  });
  block_diagonal(J_out_x, [&](const Manifold& m, int a, int, double* B) {
    m.minus(y + a, x + a, tmp.data(), nullptr, B);
  });
}

void ProductManifold::exp(const double* dx, double* out, double* J_out_dx) const {
  each([&](const Manifold& m, int a, int t, int) { m.exp(dx + t, out + a); });
  std::vector<double> tmp(nx_);
  block_diagonal(J_out_dx,
                 [&](const Manifold& m, int, int t, double* B) { m.exp(dx + t, tmp.data(), B); });
}

void ProductManifold::log(const double* x, double* out, double* J_out_x) const {
  each([&](const Manifold& m, int a, int t, int) { m.log(x + a, out + t); });
  std::vector<double> tmp(ndx_);
  block_diagonal(J_out_x,
                 [&](const Manifold& m, int a, int, double* B) { m.log(x + a, tmp.data(), B); });
}

bool ProductManifold::is_group() const {
  return std::all_of(factors_.begin(), factors_.end(), [](const auto& m) { return m->is_group(); });
}

void ProductManifold::compose(const double* a, const double* b, double* out, double* J_out_a,
                              double* J_out_b) const {
  each([&](const Manifold& m, int o, int, int) { m.compose(a + o, b + o, out + o); });
  std::vector<double> tmp(nx_);
  block_diagonal(J_out_a, [&](const Manifold& m, int o, int, double* B) {
    m.compose(a + o, b + o, tmp.data(), B, nullptr);
  });
  block_diagonal(J_out_b, [&](const Manifold& m, int o, int, double* B) {
    m.compose(a + o, b + o, tmp.data(), nullptr, B);
  });
}

void ProductManifold::inverse(const double* x, double* out, double* J_out_x) const {
  each([&](const Manifold& m, int a, int, int) { m.inverse(x + a, out + a); });
  std::vector<double> tmp(nx_);
  block_diagonal(
      J_out_x, [&](const Manifold& m, int a, int, double* B) { m.inverse(x + a, tmp.data(), B); });
}

void ProductManifold::right_jacobian(const double* dx, double* J) const {
  block_diagonal(J, [&](const Manifold& m, int, int t, double* B) { m.right_jacobian(dx + t, B); });
}

void ProductManifold::right_jacobian_inverse(const double* dx, double* J) const {
  block_diagonal(
      J, [&](const Manifold& m, int, int t, double* B) { m.right_jacobian_inverse(dx + t, B); });
}

template <class T>
void ProductManifold::plus_t(const double* x0, const T* dx, T* out) const {
  each([&](const Manifold& m, int a, int t, int) { m.plus(x0 + a, dx + t, out + a); });
}
template <class T>
void ProductManifold::minus_t(const T* y, const double* x0, T* out) const {
  each([&](const Manifold& m, int a, int t, int) { m.minus(y + a, x0 + a, out + t); });
}
template <class T>
void ProductManifold::rate_t(const double* x0, const T* dx, const T* xi, T* out) const {
  each([&](const Manifold& m, int a, int t, int) {
    m.tangent_rate(x0 + a, dx + t, xi + t, out + t);
  });
}
template <class T>
void ProductManifold::ambient_velocity_t(const T* x, const T* xi, T* xdot) const {
  each([&](const Manifold& m, int a, int t, int) { m.ambient_velocity(x + a, xi + t, xdot + a); });
}
template <class T>
void ProductManifold::ambient_constraints_t(const T* x, T* c) const {
  each([&](const Manifold& m, int a, int, int k) { m.ambient_constraints(x + a, c + k); });
}

template <class T>
void ProductManifold::normals_times_t(const T* x, const T* mu, T* out) const {
  each([&](const Manifold& m, int a, int, int k) {
    m.ambient_normals_times(x + a, mu + k, out + a);
  });
}

void ProductManifold::plus(const double* x0, const Jet1* dx, Jet1* out) const {
  plus_t(x0, dx, out);
}
void ProductManifold::plus(const double* x0, const Jet2* dx, Jet2* out) const {
  plus_t(x0, dx, out);
}
void ProductManifold::minus(const Jet1* y, const double* x0, Jet1* out) const {
  minus_t(y, x0, out);
}
void ProductManifold::minus(const Jet2* y, const double* x0, Jet2* out) const {
  minus_t(y, x0, out);
}
void ProductManifold::plus(const double* x0, const Taped* dx, Taped* out) const {
  plus_t(x0, dx, out);
}
void ProductManifold::minus(const Taped* y, const double* x0, Taped* out) const {
  minus_t(y, x0, out);
}
void ProductManifold::tangent_rate(const double* x0, const double* dx, const double* xi,
                                   double* out) const {
  rate_t(x0, dx, xi, out);
}
void ProductManifold::tangent_rate(const double* x0, const Jet1* dx, const Jet1* xi,
                                   Jet1* out) const {
  rate_t(x0, dx, xi, out);
}
void ProductManifold::tangent_rate(const double* x0, const Jet2* dx, const Jet2* xi,
                                   Jet2* out) const {
  rate_t(x0, dx, xi, out);
}
void ProductManifold::tangent_rate(const double* x0, const Taped* dx, const Taped* xi,
                                   Taped* out) const {
  rate_t(x0, dx, xi, out);
}
void ProductManifold::ambient_velocity(const double* x, const double* xi, double* xdot) const {
  ambient_velocity_t(x, xi, xdot);
}
void ProductManifold::ambient_velocity(const Jet1* x, const Jet1* xi, Jet1* xdot) const {
  ambient_velocity_t(x, xi, xdot);
}
void ProductManifold::ambient_velocity(const Jet2* x, const Jet2* xi, Jet2* xdot) const {
  ambient_velocity_t(x, xi, xdot);
}
void ProductManifold::ambient_velocity(const Taped* x, const Taped* xi, Taped* xdot) const {
  ambient_velocity_t(x, xi, xdot);
}
void ProductManifold::ambient_constraints(const double* x, double* c) const {
  ambient_constraints_t(x, c);
}
void ProductManifold::ambient_constraints(const Jet1* x, Jet1* c) const {
  ambient_constraints_t(x, c);
}
void ProductManifold::ambient_constraints(const Jet2* x, Jet2* c) const {
  ambient_constraints_t(x, c);
}
void ProductManifold::ambient_constraints(const Taped* x, Taped* c) const {
  ambient_constraints_t(x, c);
}

void ProductManifold::ambient_normals_times(const double* x, const double* mu, double* out) const {
  normals_times_t(x, mu, out);
}
void ProductManifold::ambient_normals_times(const Jet1* x, const Jet1* mu, Jet1* out) const {
  normals_times_t(x, mu, out);
}
void ProductManifold::ambient_normals_times(const Jet2* x, const Jet2* mu, Jet2* out) const {
  normals_times_t(x, mu, out);
}
void ProductManifold::ambient_normals_times(const Taped* x, const Taped* mu, Taped* out) const {
  normals_times_t(x, mu, out);
}

int ProductManifold::euclidean_coordinate(int i) const {
  for (std::size_t k = 0; k < factors_.size(); ++k) {
    const int n = factors_[k]->ndx();
    if (i >= at_[k] && i < at_[k] + n) {
      const int a = factors_[k]->euclidean_coordinate(i - at_[k]);
      return a < 0 ? -1 : ax_[k] + a;
    }
  }
  return -1;
}

}  // namespace galileo
