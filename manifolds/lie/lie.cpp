// Lie-group manifold plugins: so3 (unit quaternion), se3 (position + unit quaternion with the
// SE(3) exponential), r3xso3 (position + unit quaternion, position offsets in the body frame).
// Conventions in so3_math.hpp: quaternions (w, x, y, z), Hamilton; tangents translation first.
#include <galileo/plugin/plugin.hpp>

#include "so3_math.hpp"

namespace {

using galileo::PromotedScalar;
namespace lie = galileo::lie;

// SO(3): x = q (4), dx = theta (3). q (+) theta = q Exp(theta); Log the short way.
class So3 final : public galileo::ManifoldT<So3> {
 public:
  std::string name() const override { return "so3"; }
  int nx() const override { return 4; }
  int ndx() const override { return 3; }
  void identity(double* x) const override {
    x[0] = 1.0;
    x[1] = x[2] = x[3] = 0.0;
  }
  int euclidean_coordinate(int) const override { return -1; }
  int num_ambient_constraints() const override { return 1; }

  template <class X, class D>
  void plus_t(const X* q, const D* theta, PromotedScalar<X, D>* out) const {
    D e[4];
    lie::quat_exp(theta, e);
    lie::quat_mul(q, e, out);
  }
  template <class Y, class X>
  void minus_t(const Y* y, const X* x, PromotedScalar<Y, X>* out) const {
    using R = PromotedScalar<Y, X>;
    X xc[4];
    lie::quat_conj(x, xc);
    R rel[4];
    lie::quat_mul(xc, y, rel);
    lie::quat_log(rel, out);
  }
  template <class T>
  void compose_t(const T* a, const T* b, T* out) const {
    lie::quat_mul(a, b, out);
  }
  template <class T>
  void inverse_t(const T* x, T* out) const {
    lie::quat_conj(x, out);
  }
  template <class T>
  void jr_inv_times_t(const T* theta, const T* v, T* out) const {
    lie::so3_jr_inv_times(theta, v, out);
  }
  template <class T>
  void ambient_velocity_t(const T* q, const T* w, T* qdot) const {
    // q' = 1/2 q (0, w)
    const T pure[4] = {T(0.0), w[0], w[1], w[2]};
    lie::quat_mul(q, pure, qdot);
    for (int i = 0; i < 4; ++i) qdot[i] *= 0.5;
  }
  template <class T>
  void ambient_constraints_t(const T* q, T* c) const {
    c[0] = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] - 1.0;
  }
};

// Shared by se3 and r3xso3: x = (p (3), q (4)) with the SE(3) group law
// (p_a, q_a)(p_b, q_b) = (p_a + R_a p_b, q_a q_b).
template <class Derived>
class PoseBase : public galileo::ManifoldT<Derived> {
 public:
  int nx() const override { return 7; }
  int ndx() const override { return 6; }
  void identity(double* x) const override {
    x[0] = x[1] = x[2] = 0.0;
    x[3] = 1.0;
    x[4] = x[5] = x[6] = 0.0;
  }
  int euclidean_coordinate(int) const override { return -1; }
  int num_ambient_constraints() const override { return 1; }

  template <class T>
  void compose_t(const T* a, const T* b, T* out) const {
    T rb[3];
    lie::rotate(a + 3, b, rb);
    for (int i = 0; i < 3; ++i) out[i] = a[i] + rb[i];
    lie::quat_mul(a + 3, b + 3, out + 3);
  }
  template <class T>
  void inverse_t(const T* x, T* out) const {
    T qc[4], p[3];
    lie::quat_conj(x + 3, qc);
    lie::rotate(qc, x, p);
    for (int i = 0; i < 3; ++i) out[i] = -p[i];
    for (int i = 0; i < 4; ++i) out[3 + i] = qc[i];
  }
  template <class T>
  void ambient_constraints_t(const T* x, T* c) const {
    c[0] = x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6] - 1.0;
  }

 protected:
  // x (+) (t, theta) = (p + R(q) t, q Exp(theta)) for a translation offset t already mapped
  // from the tangent by the derived class.
  template <class X, class D>
  static void plus_offset(const X* x, const D* t, const D* theta, PromotedScalar<X, D>* out) {
    using R = PromotedScalar<X, D>;
    R rt[3];
    lie::rotate(x + 3, t, rt);
    for (int i = 0; i < 3; ++i) out[i] = x[i] + rt[i];
    D e[4];
    lie::quat_exp(theta, e);
    lie::quat_mul(x + 3, e, out + 3);
  }
  // x^-1 y = (R_x^T (p_y - p_x), q_x* q_y): its translation d (3) and Log of the rotation.
  template <class Y, class X>
  static void relative(const Y* y, const X* x, PromotedScalar<Y, X>* d,
                       PromotedScalar<Y, X>* theta) {
    using R = PromotedScalar<Y, X>;
    R dp[3];
    for (int i = 0; i < 3; ++i) dp[i] = y[i] - x[i];
    lie::rotate_inverse(x + 3, dp, d);
    X xc[4];
    lie::quat_conj(x + 3, xc);
    R rel[4];
    lie::quat_mul(xc, y + 3, rel);
    lie::quat_log(rel, theta);
  }
};

// SE(3): dx = (rho, theta), Exp(rho, theta) = (V(theta) rho, Exp(theta)); J_r^-1 in closed form
// (4x cheaper in the free-flyer solve than ManifoldT's generic directional derivative).
class Se3 final : public PoseBase<Se3> {
 public:
  std::string name() const override { return "se3"; }
  template <class X, class D>
  void plus_t(const X* x, const D* dx, PromotedScalar<X, D>* out) const {
    D t[3];
    lie::se3_v_times(dx + 3, dx, t);
    plus_offset(x, t, dx + 3, out);
  }
  template <class Y, class X>
  void minus_t(const Y* y, const X* x, PromotedScalar<Y, X>* out) const {
    using R = PromotedScalar<Y, X>;
    R d[3];
    relative(y, x, d, out + 3);
    lie::se3_v_inverse_times(out + 3, d, out);
  }
  template <class T>
  void jr_inv_times_t(const T* dx, const T* v, T* out) const {
    lie::se3_jr_inv_times(dx, v, out);
  }
};

// R^3 x SO(3) with the paper's F_exp: (p, q) (+) (rho, theta) = (p + R(q) rho, q Exp(theta)),
// the position offset expressed in the body frame. J_r = diag(R(theta)^T, J_r^SO3(theta)).
class R3xSo3 final : public PoseBase<R3xSo3> {
 public:
  std::string name() const override { return "r3xso3"; }
  template <class X, class D>
  void plus_t(const X* x, const D* dx, PromotedScalar<X, D>* out) const {
    plus_offset(x, dx, dx + 3, out);
  }
  template <class Y, class X>
  void minus_t(const Y* y, const X* x, PromotedScalar<Y, X>* out) const {
    relative(y, x, out, out + 3);
  }
  template <class T>
  void jr_inv_times_t(const T* dx, const T* v, T* out) const {
    T e[4];
    lie::quat_exp(dx + 3, e);
    lie::rotate(e, v, out);
    lie::so3_jr_inv_times(dx + 3, v + 3, out + 3);
  }
};

template <class M>
galileo::ManifoldFactory no_parameters() {
  return
      [](const galileo::Config&, const galileo::ManifoldContext&) { return std::make_shared<M>(); };
}

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_manifold("so3", GALILEO_VERSION,
                         "unit quaternion (w, x, y, z); tangent: rotation vector (3)",
                         no_parameters<So3>());
  registrar.add_manifold("se3", GALILEO_VERSION,
                         "position + unit quaternion; tangent (rho, theta) with the SE(3) Exp",
                         no_parameters<Se3>());
  registrar.add_manifold("r3xso3", GALILEO_VERSION,
                         "position + unit quaternion; position offsets in the body frame",
                         no_parameters<R3xSo3>());
}
