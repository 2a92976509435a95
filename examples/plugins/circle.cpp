// The circle S^1 = SO(2) as a unit complex number z = (cos a, sin a); tangent: the angle.
//
//   z (+) da = z Exp(da),  Exp(da) = (cos da, sin da)
//   y (-) z  = Log(z^-1 y) = atan2(Im(conj(z) y), Re(conj(z) y)), in (-pi, pi]
//
// SO(2) is commutative, so the right Jacobian of Exp is 1 and d(da)/dt = omega exactly.
#include <galileo/plugin/plugin.hpp>

namespace {

using galileo::PromotedScalar;

class Circle final : public galileo::ManifoldT<Circle> {
 public:
  std::string name() const override { return "circle"; }
  int nx() const override { return 2; }
  int ndx() const override { return 1; }
  void identity(double* z) const override {
    z[0] = 1.0;
    z[1] = 0.0;
  }
  // Neither coordinate moves by da exactly: state bounds on them are refused.
  int euclidean_coordinate(int) const override { return -1; }
  // |z|^2 = 1, for the `normalized` formulation that optimizes z itself.
  int num_ambient_constraints() const override { return 1; }

  template <class X, class D>
  void plus_t(const X* z, const D* da, PromotedScalar<X, D>* out) const {
    using std::cos;  // unqualified calls: D may be a dual number
    using std::sin;
    const D c = cos(da[0]), s = sin(da[0]);
    out[0] = z[0] * c - z[1] * s;
    out[1] = z[0] * s + z[1] * c;
  }
  template <class Y, class X>
  void minus_t(const Y* y, const X* z, PromotedScalar<Y, X>* out) const {
    using std::atan2;
    out[0] = atan2(z[0] * y[1] - z[1] * y[0], z[0] * y[0] + z[1] * y[1]);
  }
  template <class T>
  void compose_t(const T* a, const T* b, T* out) const {
    out[0] = a[0] * b[0] - a[1] * b[1];
    out[1] = a[0] * b[1] + a[1] * b[0];
  }
  template <class T>
  void inverse_t(const T* z, T* out) const {
    out[0] = z[0];
    out[1] = -z[1];
  }
  // The closed form of J_r(da)^-1 v, the tangent rate of a group at every reference;
  // ManifoldT would otherwise differentiate ((z0 (+) da) (+) e v) (-) z0.
  template <class T>
  void jr_inv_times_t(const T*, const T* v, T* out) const {
    out[0] = v[0];
  }
  template <class T>
  void ambient_constraints_t(const T* z, T* c) const {
    c[0] = z[0] * z[0] + z[1] * z[1] - 1.0;
  }
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_manifold("circle", "1.0.0",
                         "example: S^1 as a unit complex number (cos a, sin a); tangent: the angle",
                         [](const galileo::Config&, const galileo::ManifoldContext&) {
                           return std::make_shared<Circle>();
                         });
}
