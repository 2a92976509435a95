#pragma once

#include <string>
#include <type_traits>
#include <vector>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/export.hpp"

namespace galileo {

/// A state manifold with ambient dimension nx and tangent dimension ndx (docs/manifolds.md):
/// a Lie group, a product of them, or any manifold with a retraction plus and its inverse
/// minus (the unit sphere S^2).
///
/// Right-plus convention:  x (+) dx moves x along the tangent vector dx given in x's own
/// tangent coordinates; y (-) x is its inverse, the dx with x (+) dx = y. On a Lie group
/// x (+) dx = x * Exp(dx) and y (-) x = Log(x^-1 * y). Buffers: points have nx doubles,
/// tangent vectors ndx doubles; Jacobians are ndx x ndx, column-major. A Jacobian argument
/// that is nullptr is not computed. Jacobian names follow manif: J_out_in = d(out)/d(in), in
/// tangent coordinates with right perturbations (x (+) e for a point, v + e for a tangent
/// vector).
///
/// A dynamics model returns the velocity xi of its state x in x's tangent coordinates:
/// x(t + e) = x (+) e xi to first order. The tangent transcription never optimizes points:
/// its variables are deviations dx from a fixed reference x0, so on AD scalars it needs
/// x0 (+) dx with x0 constant, y (-) x0 and the rate of dx for the velocity xi (tangent_rate).
/// The `normalized` baseline optimizes ambient points instead and needs the ambient velocity
/// of xi and the equalities that keep a point on the manifold.
class GALILEO_API Manifold {
 public:
  virtual ~Manifold() = default;

  /// e.g. "euclidean(3)", "so3".
  virtual std::string name() const = 0;
  virtual int nx() const = 0;
  virtual int ndx() const = 0;

  /// The identity element (the origin for vector spaces).
  virtual void identity(double* x) const = 0;

  /// out = x (+) dx.
  virtual void plus(const double* x, const double* dx, double* out, double* J_out_x = nullptr,
                    double* J_out_dx = nullptr) const = 0;
  /// out = y (-) x.
  virtual void minus(const double* y, const double* x, double* out, double* J_out_y = nullptr,
                     double* J_out_x = nullptr) const = 0;
  /// out = Exp(dx), a point.
  virtual void exp(const double* dx, double* out, double* J_out_dx = nullptr) const = 0;
  /// out = Log(x), a tangent vector.
  virtual void log(const double* x, double* out, double* J_out_x = nullptr) const = 0;
  /// Whether compose and inverse exist (a Lie group, or a product of Lie groups).
  virtual bool is_group() const = 0;
  /// out = a * b; throws galileo::Error when !is_group().
  virtual void compose(const double* a, const double* b, double* out, double* J_out_a = nullptr,
                       double* J_out_b = nullptr) const = 0;
  /// out = x^-1; throws galileo::Error when !is_group().
  virtual void inverse(const double* x, double* out, double* J_out_x = nullptr) const = 0;
  /// Right Jacobian of Exp: Exp(dx + e) ~= Exp(dx) (+) J_r(dx) e, and its inverse (at the
  /// identity; a deviation from another reference moves by tangent_rate).
  virtual void right_jacobian(const double* dx, double* J) const = 0;
  virtual void right_jacobian_inverse(const double* dx, double* J) const = 0;

  // AD entry points used by the transcription.
  virtual void plus(const double* x0, const Jet1* dx, Jet1* out) const = 0;
  virtual void plus(const double* x0, const Jet2* dx, Jet2* out) const = 0;
  virtual void plus(const double* x0, const Taped* dx, Taped* out) const = 0;
  virtual void minus(const Jet1* y, const double* x0, Jet1* out) const = 0;
  virtual void minus(const Jet2* y, const double* x0, Jet2* out) const = 0;
  virtual void minus(const Taped* y, const double* x0, Taped* out) const = 0;
  /// out = d(dx)/dt, the rate of the deviation dx from the reference x0 while
  /// x = x0 (+) dx moves with velocity xi (in x's tangent coordinates):
  ///   out = d/de [((x0 (+) dx) (+) e xi) (-) x0] at e = 0,
  /// the exact tangent-space ODE. On a Lie group it is J_r(dx)^-1 xi whatever x0 is; on
  /// other manifolds it depends on x0.
  virtual void tangent_rate(const double* x0, const double* dx, const double* xi,
                            double* out) const = 0;
  virtual void tangent_rate(const double* x0, const Jet1* dx, const Jet1* xi, Jet1* out) const = 0;
  virtual void tangent_rate(const double* x0, const Jet2* dx, const Jet2* xi, Jet2* out) const = 0;
  virtual void tangent_rate(const double* x0, const Taped* dx, const Taped* xi,
                            Taped* out) const = 0;
  /// xdot = d/dt x for the body velocity xi: d/de (x (+) e xi) at e = 0 (nx entries).
  virtual void ambient_velocity(const double* x, const double* xi, double* xdot) const = 0;
  virtual void ambient_velocity(const Jet1* x, const Jet1* xi, Jet1* xdot) const = 0;
  virtual void ambient_velocity(const Jet2* x, const Jet2* xi, Jet2* xdot) const = 0;
  virtual void ambient_velocity(const Taped* x, const Taped* xi, Taped* xdot) const = 0;
  /// Equalities c(x) = 0 that hold exactly on the manifold in ambient coordinates (unit norm
  /// of each quaternion): what a normalization-based transcription must add.
  virtual int num_ambient_constraints() const = 0;
  virtual void ambient_constraints(const double* x, double* c) const = 0;
  virtual void ambient_constraints(const Jet1* x, Jet1* c) const = 0;
  virtual void ambient_constraints(const Jet2* x, Jet2* c) const = 0;
  virtual void ambient_constraints(const Taped* x, Taped* c) const = 0;
  /// out = G(x)^T mu with G = dc/dx (num_ambient_constraints() x nx): the normal directions
  /// of the manifold in ambient space, weighted. The normalized baseline lets its ambient
  /// defects move along them (q' = 1/2 q (0, w) + 2 mu q for a quaternion), which makes unit
  /// norms at the collocation points consistent with Radau collocation (which does not
  /// conserve |q|).
  virtual void ambient_normals_times(const double* x, const double* mu, double* out) const = 0;
  virtual void ambient_normals_times(const Jet1* x, const Jet1* mu, Jet1* out) const = 0;
  virtual void ambient_normals_times(const Jet2* x, const Jet2* mu, Jet2* out) const = 0;
  virtual void ambient_normals_times(const Taped* x, const Taped* mu, Taped* out) const = 0;

  /// The ambient index k of tangent coordinate i when that coordinate is Euclidean
  /// (x_k = x0_k + dx_i exactly), else -1. Lets the transcription turn bounds on such
  /// coordinates into simple variable bounds.
  virtual int euclidean_coordinate(int i) const = 0;
};

/// The scalar of a result that mixes a constant (double) with a variable (T) argument.
template <class A, class B>
using PromotedScalar = std::conditional_t<std::is_same_v<A, double>, B, A>;

namespace detail {
template <class M, class T, class = void>
struct HasCompose : std::false_type {};
template <class M, class T>
struct HasCompose<
    M, T,
    std::void_t<decltype(std::declval<const M&>().compose_t(
                    std::declval<const T*>(), std::declval<const T*>(), std::declval<T*>())),
                decltype(std::declval<const M&>().inverse_t(
                    std::declval<const T*>(), std::declval<T*>()))>> : std::true_type {};
template <class M, class T, class = void>
struct HasJrInvTimes : std::false_type {};
template <class M, class T>
struct HasJrInvTimes<M, T,
                     std::void_t<decltype(std::declval<const M&>().jr_inv_times_t(
                         std::declval<const T*>(), std::declval<const T*>(), std::declval<T*>()))>>
    : std::true_type {};
}  // namespace detail

/// Implements Manifold from a short list of templated primitives (the manif recipe). Each
/// primitive accepts double or AD scalars; plus and minus accept them mixed:
///
///   void identity(double* x) const;
///   int euclidean_coordinate(int i) const;
///   template <class X, class D>
///   void plus_t(const X* x, const D* dx, PromotedScalar<X, D>* out) const;
///   template <class Y, class X>
///   void minus_t(const Y* y, const X* x, PromotedScalar<Y, X>* out) const;
///
/// For a Lie group, also the group law (without it, is_group() is false and compose and
/// inverse throw):
///
///   template <class T> void compose_t(const T* a, const T* b, T* out) const;
///   template <class T> void inverse_t(const T* x, T* out) const;
///
/// and optionally, when a closed form is cheaper than the generic one below:
///
///   template <class T> void jr_inv_times_t(const T* dx, const T* v, T* out) const;
///     J_r(dx)^-1 v, the tangent rate of a Lie group at every reference (groups only);
///   int num_ambient_constraints() const;
///   template <class T> void ambient_constraints_t(const T* x, T* c) const;
///
/// Exp(dx) = e (+) dx and Log(x) = x (-) e. All Jacobians come from forward-mode AD of the
/// primitives; the tangent rate and the ambient velocity by default too, as the directional
/// derivatives d/de [((x0 (+) dx) (+) e xi) (-) x0] and d/de (x (+) e xi) at e = 0.
template <class Derived>
class ManifoldT : public Manifold {
 public:
  void plus(const double* x, const double* dx, double* out, double* J_out_x,
            double* J_out_dx) const override {
    self().plus_t(x, dx, out);
    if (J_out_x != nullptr) {
      // J_out_x = d/de [((x (+) e) (+) dx) (-) out] at e = 0.
      jacobian_at_zero(
          [&](const auto* e, auto* r) {
            using T = std::remove_cv_t<std::remove_reference_t<decltype(*e)>>;
            std::vector<T> xp(nx()), xq(nx());
            self().plus_t(x, e, xp.data());
            self().plus_t(xp.data(), dx, xq.data());
            self().minus_t(xq.data(), out, r);
          },
          J_out_x);
    }
    if (J_out_dx != nullptr) jacobian_of_plus_dx(x, dx, out, J_out_dx);
  }

  void minus(const double* y, const double* x, double* out, double* J_out_y,
             double* J_out_x) const override {
    self().minus_t(y, x, out);
    if (J_out_y != nullptr) {
      jacobian_at_zero(
          [&](const auto* e, auto* r) {
            using T = std::remove_cv_t<std::remove_reference_t<decltype(*e)>>;
            std::vector<T> yp(nx());
            self().plus_t(y, e, yp.data());
            self().minus_t(yp.data(), x, r);
          },
          J_out_y);
    }
    if (J_out_x != nullptr) {
      jacobian_at_zero(
          [&](const auto* e, auto* r) {
            using T = std::remove_cv_t<std::remove_reference_t<decltype(*e)>>;
            std::vector<T> xp(nx());
            self().plus_t(x, e, xp.data());
            self().minus_t(y, xp.data(), r);
          },
          J_out_x);
    }
  }

  void exp(const double* dx, double* out, double* J_out_dx) const override {
    std::vector<double> id(nx());
    self().identity(id.data());
    self().plus_t(id.data(), dx, out);
    if (J_out_dx != nullptr) jacobian_of_plus_dx(id.data(), dx, out, J_out_dx);
  }

  void log(const double* x, double* out, double* J_out_x) const override {
    std::vector<double> id(nx());
    self().identity(id.data());
    minus(x, id.data(), out, J_out_x, nullptr);
  }

  bool is_group() const override { return group(); }

  void compose(const double* a, const double* b, double* out, double* J_out_a,
               double* J_out_b) const override {
    if constexpr (!group()) {
      not_a_group("compose");
    } else {
      self().compose_t(a, b, out);
      // J_out_a = d/de [((a (+) e) * b) (-) out], J_out_b = d/de [(a * (b (+) e)) (-) out].
      auto jac = [&](bool wrt_a, double* J) {
        jacobian_at_zero(
            [&](const auto* e, auto* r) {
              using T = std::remove_cv_t<std::remove_reference_t<decltype(*e)>>;
              std::vector<T> p(nx()), at(a, a + nx()), bt(b, b + nx()), c(nx());
              self().plus_t(wrt_a ? a : b, e, p.data());
              self().compose_t(wrt_a ? p.data() : at.data(), wrt_a ? bt.data() : p.data(),
                               c.data());
              self().minus_t(c.data(), out, r);
            },
            J);
      };
      if (J_out_a != nullptr) jac(true, J_out_a);
      if (J_out_b != nullptr) jac(false, J_out_b);
    }
  }

  void inverse(const double* x, double* out, double* J_out_x) const override {
    if constexpr (!group()) {
      not_a_group("inverse");
    } else {
      self().inverse_t(x, out);
      if (J_out_x != nullptr) {
        jacobian_at_zero(
            [&](const auto* e, auto* r) {
              using T = std::remove_cv_t<std::remove_reference_t<decltype(*e)>>;
              std::vector<T> p(nx()), q(nx());
              self().plus_t(x, e, p.data());
              self().inverse_t(p.data(), q.data());
              self().minus_t(q.data(), out, r);
            },
            J_out_x);
      }
    }
  }

  void right_jacobian(const double* dx, double* J) const override {
    // J_r(dx) e = Log(Exp(dx)^-1 Exp(dx + e)) to first order.
    std::vector<double> id(nx()), base(nx());
    self().identity(id.data());
    self().plus_t(id.data(), dx, base.data());
    jacobian_of_plus_dx(id.data(), dx, base.data(), J);
  }

  void right_jacobian_inverse(const double* dx, double* J) const override {
    const int n = ndx();
    std::vector<double> id(nx()), e(n, 0.0);
    self().identity(id.data());
    for (int c = 0; c < n; ++c) {
      e[c] = 1.0;
      rate(id.data(), dx, e.data(), J + c * n);
      e[c] = 0.0;
    }
  }

  void plus(const double* x0, const Jet1* dx, Jet1* out) const override {
    self().plus_t(x0, dx, out);
  }
  void plus(const double* x0, const Jet2* dx, Jet2* out) const override {
    self().plus_t(x0, dx, out);
  }
  void minus(const Jet1* y, const double* x0, Jet1* out) const override {
    self().minus_t(y, x0, out);
  }
  void minus(const Jet2* y, const double* x0, Jet2* out) const override {
    self().minus_t(y, x0, out);
  }
  void plus(const double* x0, const Taped* dx, Taped* out) const override {
    self().plus_t(x0, dx, out);
  }
  void minus(const Taped* y, const double* x0, Taped* out) const override {
    self().minus_t(y, x0, out);
  }
  void tangent_rate(const double* x0, const double* dx, const double* xi,
                    double* out) const override {
    rate(x0, dx, xi, out);
  }
  void tangent_rate(const double* x0, const Jet1* dx, const Jet1* xi, Jet1* out) const override {
    rate(x0, dx, xi, out);
  }
  void tangent_rate(const double* x0, const Jet2* dx, const Jet2* xi, Jet2* out) const override {
    rate(x0, dx, xi, out);
  }
  void tangent_rate(const double* x0, const Taped* dx, const Taped* xi, Taped* out) const override {
    rate(x0, dx, xi, out);
  }
  void ambient_velocity(const double* x, const double* xi, double* xdot) const override {
    self().ambient_velocity_t(x, xi, xdot);
  }
  void ambient_velocity(const Jet1* x, const Jet1* xi, Jet1* xdot) const override {
    self().ambient_velocity_t(x, xi, xdot);
  }
  void ambient_velocity(const Jet2* x, const Jet2* xi, Jet2* xdot) const override {
    self().ambient_velocity_t(x, xi, xdot);
  }
  void ambient_velocity(const Taped* x, const Taped* xi, Taped* xdot) const override {
    self().ambient_velocity_t(x, xi, xdot);
  }
  int num_ambient_constraints() const override { return 0; }
  void ambient_constraints(const double* x, double* c) const override {
    self().ambient_constraints_t(x, c);
  }
  void ambient_constraints(const Jet1* x, Jet1* c) const override {
    self().ambient_constraints_t(x, c);
  }
  void ambient_constraints(const Jet2* x, Jet2* c) const override {
    self().ambient_constraints_t(x, c);
  }
  void ambient_constraints(const Taped* x, Taped* c) const override {
    self().ambient_constraints_t(x, c);
  }
  void ambient_normals_times(const double* x, const double* mu, double* out) const override {
    normals_times(x, mu, out);
  }
  void ambient_normals_times(const Jet1* x, const Jet1* mu, Jet1* out) const override {
    normals_times(x, mu, out);
  }
  void ambient_normals_times(const Jet2* x, const Jet2* mu, Jet2* out) const override {
    normals_times(x, mu, out);
  }
  void ambient_normals_times(const Taped* x, const Taped* mu, Taped* out) const override {
    normals_times(x, mu, out);
  }
  using Manifold::minus;
  using Manifold::plus;

  // ---- Generic defaults (Derived hides them by defining its own) ----

  /// d/de [((x0 (+) dx) (+) e xi) (-) x0] at e = 0, by one more dual direction.
  template <class T>
  void tangent_rate_t(const double* x0, const T* dx, const T* xi, T* out) const {
    using D = Dual<T, 1>;
    const int n = nx(), m = ndx();
    D* d = thread_scratch<D, 0>(3 * m + 2 * n);
    D *ev = d + m, *r = ev + m, *x1 = r + m, *x2 = x1 + n;
    for (int i = 0; i < m; ++i) {
      d[i] = D(dx[i]);
      ev[i] = D(T(0.0));
      ev[i].v[0] = xi[i];
    }
    self().plus_t(x0, d, x1);
    self().plus_t(x1, ev, x2);
    self().minus_t(x2, x0, r);
    for (int i = 0; i < m; ++i) out[i] = r[i].v[0];
  }

  /// xdot = d/de (x (+) e xi) at e = 0.
  template <class T>
  void ambient_velocity_t(const T* x, const T* xi, T* xdot) const {
    using D = Dual<T, 1>;
    const int n = nx(), m = ndx();
    D* xd = thread_scratch<D, 1>(2 * n + m);
    D *y = xd + n, *ev = y + n;
    for (int i = 0; i < n; ++i) xd[i] = D(x[i]);
    for (int i = 0; i < m; ++i) {
      ev[i] = D(T(0.0));
      ev[i].v[0] = xi[i];
    }
    self().plus_t(xd, ev, y);
    for (int i = 0; i < n; ++i) xdot[i] = y[i].v[0];
  }

  template <class T>
  void ambient_constraints_t(const T*, T*) const {}

 private:
  // Asked inside member functions only: Derived is complete there (CRTP).
  static constexpr bool group() { return detail::HasCompose<Derived, double>::value; }

  // The Lie group's closed form where there is one, else the generic default.
  template <class T>
  void rate(const double* x0, const T* dx, const T* xi, T* out) const {
    static_assert(group() || !detail::HasJrInvTimes<Derived, double>::value,
                  "jr_inv_times_t is a Lie group's tangent rate: a manifold without compose_t "
                  "and inverse_t must leave the rate to the generic, reference-aware default");
    if constexpr (detail::HasJrInvTimes<Derived, T>::value)
      self().jr_inv_times_t(dx, xi, out);
    else
      self().tangent_rate_t(x0, dx, xi, out);
  }

  [[noreturn]] void not_a_group(const char* what) const {
    throw Error("manifold " + name() + " is not a group: it has no " + what);
  }

  // out_i = sum_k mu_k dc_k/dx_i by one dual direction per ambient coordinate.
  template <class T>
  void normals_times(const T* x, const T* mu, T* out) const {
    using D = Dual<T, 1>;
    const int n = nx(), nc = num_ambient_constraints();
    if (nc == 0) {
      for (int i = 0; i < n; ++i) out[i] = T(0.0);
      return;
    }
    D* xd = thread_scratch<D, 2>(n + nc);
    D* c = xd + n;
    for (int i = 0; i < n; ++i) xd[i] = D(x[i]);
    for (int i = 0; i < n; ++i) {
      xd[i].v[0] = T(1.0);
      self().ambient_constraints_t(xd, c);
      T s(0.0);
      for (int k = 0; k < nc; ++k) s += mu[k] * c[k].v[0];
      out[i] = s;
      xd[i].v[0] = T(0.0);
    }
  }

  const Derived& self() const { return static_cast<const Derived&>(*this); }

  // J = d/de [(x (+) (dx + e)) (-) out] at e = 0.
  void jacobian_of_plus_dx(const double* x, const double* dx, const double* out, double* J) const {
    jacobian_at_zero(
        [&](const auto* e, auto* r) {
          using T = std::remove_cv_t<std::remove_reference_t<decltype(*e)>>;
          std::vector<T> d(ndx()), xq(nx());
          for (int i = 0; i < ndx(); ++i) d[i] = dx[i] + e[i];
          self().plus_t(x, d.data(), xq.data());
          self().minus_t(xq.data(), out, r);
        },
        J);
  }

  template <class F>
  void jacobian_at_zero(const F& f, double* J) const {
    const int n = ndx();
    std::vector<double> zero(n, 0.0), val(n);
    AdScratch s;
    ad_jacobian(f, n, n, zero.data(), val.data(), J, s);
  }
};

}  // namespace galileo
