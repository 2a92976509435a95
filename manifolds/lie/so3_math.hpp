#pragma once

// Unit-quaternion and SO(3) primitives shared by the so3, se3 and r3xso3 plugins, templated
// on the scalar (double or Galileo dual numbers, mixed where one argument is constant).
//
// Quaternions are Hamilton, stored (w, x, y, z) like MuJoCo; q represents the rotation
// v -> q v q*. A rotation vector theta (axis * angle) maps to q = (cos(|theta|/2),
// sin(|theta|/2) theta / |theta|).
//
// Small angles: every coefficient below is a function of t = |theta|^2 with a removable
// singularity at 0; below |theta| = 0.1 it is evaluated by its Taylor series in t (truncation
// < 1e-19), so that values, first and second derivatives stay exact at and near zero. Above,
// the closed forms lose at most ~eps / |theta|^4 ~ 1e-12 in their second derivatives.

#include <cmath>
#include <cstddef>

#include "galileo/core/manifold.hpp"

namespace galileo::lie {

inline constexpr double kTaylorBelow = 0.01;  // t = |theta|^2 below which series are used

template <class A, class B>
using P = PromotedScalar<A, B>;

/// sum_k c[k] t^k by Horner's rule.
template <class T, std::size_t K>
T series(const T& t, const double (&c)[K]) {
  T r(c[K - 1]);
  for (int k = static_cast<int>(K) - 2; k >= 0; --k) r = c[k] + t * r;
  return r;
}

template <class A, class B>
void quat_mul(const A* a, const B* b, P<A, B>* out) {
  using R = P<A, B>;
  const R w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  const R x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  const R y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  const R z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  out[0] = w;
  out[1] = x;
  out[2] = y;
  out[3] = z;
}

template <class T>
void quat_conj(const T* q, T* out) {
  out[0] = q[0];
  out[1] = -q[1];
  out[2] = -q[2];
  out[3] = -q[3];
}

/// out = R(q) v for a unit quaternion: v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z).
template <class A, class B>
void rotate(const A* q, const B* v, P<A, B>* out) {
  using R = P<A, B>;
  const R c0 = q[2] * v[2] - q[3] * v[1];
  const R c1 = q[3] * v[0] - q[1] * v[2];
  const R c2 = q[1] * v[1] - q[2] * v[0];
  const R d0 = q[2] * c2 - q[3] * c1;
  const R d1 = q[3] * c0 - q[1] * c2;
  const R d2 = q[1] * c1 - q[2] * c0;
  out[0] = v[0] + 2.0 * (q[0] * c0 + d0);
  out[1] = v[1] + 2.0 * (q[0] * c1 + d1);
  out[2] = v[2] + 2.0 * (q[0] * c2 + d2);
}

/// out = R(q)^T v.
template <class A, class B>
void rotate_inverse(const A* q, const B* v, P<A, B>* out) {
  const A qc[4] = {q[0], -q[1], -q[2], -q[3]};
  rotate(qc, v, out);
}

template <class A, class B>
void cross(const A* a, const B* b, P<A, B>* out) {
  using R = P<A, B>;
  const R x = a[1] * b[2] - a[2] * b[1];
  const R y = a[2] * b[0] - a[0] * b[2];
  const R z = a[0] * b[1] - a[1] * b[0];
  out[0] = x;
  out[1] = y;
  out[2] = z;
}

/// q = Exp(theta).
template <class T>
void quat_exp(const T* theta, T* q) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T t = theta[0] * theta[0] + theta[1] * theta[1] + theta[2] * theta[2];
  T w, s;  // cos(n/2), sin(n/2) / n
  if (value_of(t) < kTaylorBelow) {
    static constexpr double kCos[] = {1.0, -1.0 / 8, 1.0 / 384, -1.0 / 46080, 1.0 / 10321920};
    static constexpr double kSinc[] = {0.5, -1.0 / 48, 1.0 / 3840, -1.0 / 645120, 1.0 / 185794560};
    w = series(t, kCos);
    s = series(t, kSinc);
  } else {
    const T n = sqrt(t);
    w = cos(0.5 * n);
    s = sin(0.5 * n) / n;
  }
  q[0] = w;
  q[1] = s * theta[0];
  q[2] = s * theta[1];
  q[3] = s * theta[2];
}

/// theta = Log(q), the short way: q and -q are the same rotation (the double cover), and
/// the one with w >= 0 is used, so |theta| <= pi. At exactly pi (w = 0) either sign of the
/// axis may come back. Scale-invariant: a quaternion off the unit sphere gives the angle of
/// its direction.
template <class T>
void quat_log(const T* q_in, T* theta) {
  using std::atan2;
  using std::sqrt;
  const double sign = value_of(q_in[0]) < 0.0 ? -1.0 : 1.0;
  const T w = sign * q_in[0];
  const T v[3] = {sign * q_in[1], sign * q_in[2], sign * q_in[3]};
  const T n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  T f;  // 2 atan2(n, w) / n
  if (value_of(n2) < kTaylorBelow * value_of(w) * value_of(w)) {
    // atan(z) / z = sum (-1)^k z^2k / (2k + 1) with z = n / w; its terms decay slowly, so
    // ten of them (truncation < 5e-22 for z^2 < 0.01).
    static constexpr double kAtan[] = {1.0,       -1.0 / 3, 1.0 / 5,   -1.0 / 7, 1.0 / 9,
                                       -1.0 / 11, 1.0 / 13, -1.0 / 15, 1.0 / 17, -1.0 / 19};
    const T z2 = n2 / (w * w);
    f = (2.0 / w) * series(z2, kAtan);
  } else {
    const T n = sqrt(n2);
    f = 2.0 * atan2(n, w) / n;
  }
  theta[0] = f * v[0];
  theta[1] = f * v[1];
  theta[2] = f * v[2];
}

/// c(t) = (1 - (n/2) cot(n/2)) / n^2: the [theta]x^2 coefficient of J_r^-1 and of V^-1.
/// Singular at n = 2 pi, where J_r loses rank: one chart serves rotations below a full turn.
template <class T>
T cot_coefficient(const T& t) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  static constexpr double kCot[] = {1.0 / 12, 1.0 / 720, 1.0 / 30240, 1.0 / 1209600,
                                    1.0 / 47900160};
  if (value_of(t) < kTaylorBelow) return series(t, kCot);
  const T n = sqrt(t);
  return 1.0 / t - cos(0.5 * n) / (2.0 * n * sin(0.5 * n));
}

/// out = J_r(theta)^-1 v = v + 1/2 theta x v + c(t) theta x (theta x v).
template <class T>
void so3_jr_inv_times(const T* theta, const T* v, T* out) {
  const T t = theta[0] * theta[0] + theta[1] * theta[1] + theta[2] * theta[2];
  const T c = cot_coefficient(t);
  T a[3], b[3];
  cross(theta, v, a);
  cross(theta, a, b);
  for (int i = 0; i < 3; ++i) out[i] = v[i] + 0.5 * a[i] + c * b[i];
}

/// out = V(theta) rho = rho + a theta x rho + b theta x (theta x rho), the translation part
/// of the SE(3) exponential (V is the left Jacobian of SO(3)); a = (1 - cos n) / n^2,
/// b = (n - sin n) / n^3.
template <class T>
void se3_v_times(const T* theta, const T* rho, T* out) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T t = theta[0] * theta[0] + theta[1] * theta[1] + theta[2] * theta[2];
  T a, b;
  if (value_of(t) < kTaylorBelow) {
    static constexpr double kA[] = {0.5, -1.0 / 24, 1.0 / 720, -1.0 / 40320, 1.0 / 3628800};
    static constexpr double kB[] = {1.0 / 6, -1.0 / 120, 1.0 / 5040, -1.0 / 362880, 1.0 / 39916800};
    a = series(t, kA);
    b = series(t, kB);
  } else {
    const T n = sqrt(t);
    a = (1.0 - cos(n)) / t;
    b = (n - sin(n)) / (n * t);
  }
  T c1[3], c2[3];
  cross(theta, rho, c1);
  cross(theta, c1, c2);
  for (int i = 0; i < 3; ++i) out[i] = rho[i] + a * c1[i] + b * c2[i];
}

/// out = V(theta)^-1 p = p - 1/2 theta x p + c(t) theta x (theta x p): V is the left
/// Jacobian of SO(3), J_l(theta) = J_r(-theta).
template <class T>
void se3_v_inverse_times(const T* theta, const T* p, T* out) {
  const T minus_theta[3] = {-theta[0], -theta[1], -theta[2]};
  so3_jr_inv_times(minus_theta, p, out);
}

/// out = Q_l(rho, theta) w, the translation-rotation block of the left Jacobian of SE(3)
/// (Barfoot, State Estimation for Robotics, eq. 7.86), as cross products:
///   1/2 r^ + a1 (t^r^ + r^t^ + t^r^t^) + a2 (t^t^r^ + r^t^t^ - 3 t^r^t^)
///   + a3 (t^r^t^t^ + t^t^r^t^),
/// a1 = (n - sin n) / n^3, a2 = (n^2 + 2 cos n - 2) / (2 n^4), a3 = (2n - 3 sin n + n cos n) / (2
/// n^5).
template <class T>
void se3_q_left_times(const T* rho, const T* theta, const T* w, T* out) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T t = theta[0] * theta[0] + theta[1] * theta[1] + theta[2] * theta[2];
  T a1, a2, a3;
  if (value_of(t) < kTaylorBelow) {
    static constexpr double kA1[] = {1.0 / 6, -1.0 / 120, 1.0 / 5040, -1.0 / 362880,
                                     1.0 / 39916800};
    static constexpr double kA2[] = {1.0 / 24, -1.0 / 720, 1.0 / 40320, -1.0 / 3628800,
                                     1.0 / 479001600};
    static constexpr double kA3[] = {1.0 / 120, -1.0 / 2520, 1.0 / 120960, -1.0 / 9979200,
                                     1.0 / 1245404160};
    a1 = series(t, kA1);
    a2 = series(t, kA2);
    a3 = series(t, kA3);
  } else {
    const T n = sqrt(t);
    const T s = sin(n), c = cos(n);
    a1 = (n - s) / (n * t);
    a2 = (t + 2.0 * c - 2.0) / (2.0 * t * t);
    a3 = (2.0 * n - 3.0 * s + n * c) / (2.0 * t * t * n);
  }
  // Products applied right to left: X^Y^w = X x (Y x w).
  T rw[3], tw[3], trw[3], rtw[3], ttw[3], trtw[3], ttrw[3], rttw[3], trttw[3], ttrtw[3];
  cross(rho, w, rw);          // r^ w
  cross(theta, w, tw);        // t^ w
  cross(theta, rw, trw);      // t^ r^ w
  cross(rho, tw, rtw);        // r^ t^ w
  cross(theta, tw, ttw);      // t^ t^ w
  cross(theta, rtw, trtw);    // t^ r^ t^ w
  cross(theta, trw, ttrw);    // t^ t^ r^ w
  cross(rho, ttw, rttw);      // r^ t^ t^ w
  cross(theta, rttw, trttw);  // t^ r^ t^ t^ w
  cross(theta, trtw, ttrtw);  // t^ t^ r^ t^ w
  for (int i = 0; i < 3; ++i)
    out[i] = 0.5 * rw[i] + a1 * (trw[i] + rtw[i] + trtw[i]) +
             a2 * (ttrw[i] + rttw[i] - 3.0 * trtw[i]) + a3 * (trttw[i] + ttrtw[i]);
}

/// out = J_r(rho, theta)^-1 v for SE(3): with J_r = [[J, Q_r], [0, J]], J = J_r^SO3(theta) and
/// Q_r(rho, theta) = Q_l(-rho, -theta), the inverse is [[J^-1, -J^-1 Q_r J^-1], [0, J^-1]].
template <class T>
void se3_jr_inv_times(const T* dx, const T* v, T* out) {
  so3_jr_inv_times(dx + 3, v + 3, out + 3);
  const T mr[3] = {-dx[0], -dx[1], -dx[2]}, mt[3] = {-dx[3], -dx[4], -dx[5]};
  T q[3], d[3];
  se3_q_left_times(mr, mt, out + 3, q);
  for (int i = 0; i < 3; ++i) d[i] = v[i] - q[i];
  so3_jr_inv_times(dx + 3, d, out);
}

}  // namespace galileo::lie
