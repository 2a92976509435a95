// R^n: plus and minus are addition and subtraction, J_r = I.
#include <galileo/plugin/plugin.hpp>

#include <string>

#include "galileo/core/error.hpp"

namespace {

class Euclidean final : public galileo::ManifoldT<Euclidean> {
 public:
  explicit Euclidean(int n) : n_(n) {}

  std::string name() const override { return "euclidean(" + std::to_string(n_) + ")"; }
  int nx() const override { return n_; }
  int ndx() const override { return n_; }
  void identity(double* x) const override {
    for (int i = 0; i < n_; ++i) x[i] = 0.0;
  }
  int euclidean_coordinate(int i) const override { return i; }

  template <class X, class D>
  void plus_t(const X* x, const D* dx, galileo::PromotedScalar<X, D>* out) const {
    for (int i = 0; i < n_; ++i) out[i] = x[i] + dx[i];
  }
  template <class Y, class X>
  void minus_t(const Y* y, const X* x, galileo::PromotedScalar<Y, X>* out) const {
    for (int i = 0; i < n_; ++i) out[i] = y[i] - x[i];
  }
  template <class T>
  void compose_t(const T* a, const T* b, T* out) const {
    for (int i = 0; i < n_; ++i) out[i] = a[i] + b[i];
  }
  template <class T>
  void inverse_t(const T* x, T* out) const {
    for (int i = 0; i < n_; ++i) out[i] = -x[i];
  }
  template <class T>
  void jr_inv_times_t(const T*, const T* v, T* out) const {
    for (int i = 0; i < n_; ++i) out[i] = v[i];
  }
  template <class T>
  void ambient_velocity_t(const T*, const T* v, T* out) const {
    for (int i = 0; i < n_; ++i) out[i] = v[i];
  }

 private:
  int n_;
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_manifold("euclidean", GALILEO_VERSION,
                         "R^n with x (+) dx = x + dx; parameter dim (default: the dynamics' nx)",
                         [](const galileo::Config& p, const galileo::ManifoldContext& ctx) {
                           const int dim = p.get("dim", ctx.nx);
                           if (dim < 1) {
                             if (p.has("dim")) p.at("dim").fail("dim must be at least 1");
                             p.fail("euclidean needs 'dim' (no dynamics to take it from)");
                           }
                           return std::make_shared<Euclidean>(dim);
                         });
}
