// S^2, the unit vectors of R^3 (a pendulum's direction, a thrust direction): nx 3, ndx 2.
// Not a Lie group: plus is the sphere's exponential map in the tangent basis B(n) of
// galileo/plugin/s2.hpp, minus its inverse, the logarithm at n:
//
//   n (+) v = cos|v| n + sin|v| / |v| B(n) v
//   m (-) n = theta / sin(theta) B(n)^T m,  theta = atan2(|B(n)^T m|, n . m)
//
// Defined for m != -n: a phase's states must stay less than half a turn from its reference.
#include <galileo/plugin/plugin.hpp>
#include <galileo/plugin/s2.hpp>

#include <cmath>

namespace {

using galileo::PromotedScalar;

class S2 final : public galileo::ManifoldT<S2> {
 public:
  std::string name() const override { return "s2"; }
  int nx() const override { return 3; }
  int ndx() const override { return 2; }
  void identity(double* n) const override {
    n[0] = n[1] = 0.0;
    n[2] = 1.0;
  }
  int euclidean_coordinate(int) const override { return -1; }
  // |n|^2 = 1, for the `normalized` formulation that optimizes n itself.
  int num_ambient_constraints() const override { return 1; }

  template <class X, class D>
  void plus_t(const X* n, const D* v, PromotedScalar<X, D>* out) const {
    using R = PromotedScalar<X, D>;
    using std::cos;  // unqualified calls: the scalars may be dual numbers
    using std::sin;
    using std::sqrt;
    const D t = v[0] * v[0] + v[1] * v[1];  // |v|^2 (B(n) is orthonormal)
    D c, sinc;
    if (t < kSeries) {  // Taylor series: exact derivatives at v = 0, where sqrt(t) has none
      c = 1.0 - t / 2.0 * (1.0 - t / 12.0 * (1.0 - t / 30.0 * (1.0 - t / 56.0)));
      sinc = 1.0 - t / 6.0 * (1.0 - t / 20.0 * (1.0 - t / 42.0 * (1.0 - t / 72.0)));
    } else {
      const D a = sqrt(t);
      c = cos(a);
      sinc = sin(a) / a;
    }
    R w[3];
    galileo::s2::ambient(n, v, w);
    for (int i = 0; i < 3; ++i) out[i] = c * n[i] + sinc * w[i];
  }

  template <class Y, class X>
  void minus_t(const Y* m, const X* n, PromotedScalar<Y, X>* out) const {
    using R = PromotedScalar<Y, X>;
    using std::atan2;
    using std::sqrt;
    R p[2];
    galileo::s2::coordinates(n, m, p);
    const R s2 = p[0] * p[0] + p[1] * p[1];  // sin^2(theta)
    const R c = n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
    R f;                               // theta / sin(theta)
    if (s2 < kSeriesLog && c > 0.0) {  // asin(s) / s, exact derivatives at m = n
      f = 1.0 + s2 * (1.0 / 6 + s2 * (3.0 / 40 + s2 * (5.0 / 112 + s2 * (35.0 / 1152))));
    } else {
      const R s = sqrt(s2);
      f = atan2(s, c) / s;
    }
    out[0] = f * p[0];
    out[1] = f * p[1];
  }

  template <class T>
  void ambient_constraints_t(const T* n, T* c) const {
    c[0] = n[0] * n[0] + n[1] * n[1] + n[2] * n[2] - 1.0;
  }

 private:
  // Below these |v|^2 and sin^2(theta) the series' next terms are under 1e-17.
  static constexpr double kSeries = 1e-2;
  static constexpr double kSeriesLog = 1e-4;
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_manifold(
      "s2", GALILEO_VERSION,
      "unit vectors of R^3 (not a group); tangent: 2 coordinates in galileo/plugin/s2.hpp's basis",
      [](const galileo::Config&, const galileo::ManifoldContext&) {
        return std::make_shared<S2>();
      });
}
