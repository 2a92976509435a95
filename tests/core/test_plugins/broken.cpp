// Deliberately broken plugins for galileo check-plugin's tests, each with one fault of the
// kind an author makes:
//
//   warped_line: R with the retraction x (+) v = x + (1 + x^2) v (not a group), correct;
//   blind_warped_line: the same with its tangent rate taken at the identity whatever the
//     phase's reference (the reference ignored);
//   bad_jacobian_line: the same with a hand-written J_out_dx that is wrong;
//   half_derivative: x' = x^2 + u whose dual-number evaluation drops one factor's derivative.
#include <galileo/plugin/plugin.hpp>

#include <type_traits>

namespace {

using galileo::PromotedScalar;

template <class Derived>
class WarpedLineT : public galileo::ManifoldT<Derived> {
 public:
  int nx() const override { return 1; }
  int ndx() const override { return 1; }
  void identity(double* x) const override { x[0] = 0.0; }
  int euclidean_coordinate(int) const override { return -1; }
  template <class X, class D>
  void plus_t(const X* x, const D* v, PromotedScalar<X, D>* out) const {
    out[0] = x[0] + (1.0 + x[0] * x[0]) * v[0];
  }
  template <class Y, class X>
  void minus_t(const Y* y, const X* x, PromotedScalar<Y, X>* out) const {
    out[0] = (y[0] - x[0]) / (1.0 + x[0] * x[0]);
  }
};

class WarpedLine final : public WarpedLineT<WarpedLine> {
 public:
  std::string name() const override { return "warped_line"; }
};

class BlindWarpedLine final : public WarpedLineT<BlindWarpedLine> {
 public:
  std::string name() const override { return "blind_warped_line"; }
  template <class T>
  void tangent_rate_t(const double*, const T* dx, const T* xi, T* out) const {
    const double origin = 0.0;
    WarpedLineT<BlindWarpedLine>::tangent_rate_t(&origin, dx, xi, out);
  }
};

class BadJacobianLine final : public WarpedLineT<BadJacobianLine> {
 public:
  std::string name() const override { return "bad_jacobian_line"; }
  using galileo::ManifoldT<BadJacobianLine>::plus;
  void plus(const double* x, const double* dx, double* out, double* J_out_x,
            double* J_out_dx) const override {
    galileo::ManifoldT<BadJacobianLine>::plus(x, dx, out, J_out_x, nullptr);
    if (J_out_dx != nullptr) J_out_dx[0] = 1.0 + x[0] * x[0];  // should be over 1 + out^2
  }
};

// x as a constant: its value without its derivatives.
template <class T>
T passive(const T& x) {
  if constexpr (std::is_same_v<T, galileo::Taped>)
    return T(x.v);
  else
    return T(x.a);
}

struct HalfDerivative {
  explicit HalfDerivative(const galileo::Config&) {}
  int nx() const { return 1; }
  int nu() const { return 1; }
  std::vector<std::string> state_names() const { return {"x"}; }
  std::vector<std::string> control_names() const { return {"u"}; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    if constexpr (std::is_same_v<T, double>)
      xdot[0] = x[0] * x[0] + u[0];
    else
      xdot[0] = x[0] * passive(x[0]) + u[0];
  }
};

template <class M>
galileo::ManifoldFactory make() {
  return
      [](const galileo::Config&, const galileo::ManifoldContext&) { return std::make_shared<M>(); };
}

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_manifold("warped_line", "1.0.0", "test: a correct non-group retraction on R",
                         make<WarpedLine>());
  registrar.add_manifold("blind_warped_line", "1.0.0", "test: its tangent rate ignores x0",
                         make<BlindWarpedLine>());
  registrar.add_manifold("bad_jacobian_line", "1.0.0", "test: a wrong J_out_dx",
                         make<BadJacobianLine>());
  registrar.add_dynamics<HalfDerivative>("half_derivative", "1.0.0",
                                         "test: AD drops half the derivative");
}
