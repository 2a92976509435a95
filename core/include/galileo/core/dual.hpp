#pragma once

// Forward-mode dual numbers of fixed width, nestable for second derivatives.
//
// Dual<S, N> holds a value a and N directional derivatives v[0..N), all of scalar type S
// (double, or itself a Dual for forward-over-forward second derivatives). Arithmetic mixes
// freely with lower scalars (double, int, S), so templated models can write T(0.0),
// 0.5 * x or x - 1.0 at any nesting level. Math functions are found by argument-dependent
// lookup: write `using std::sin; sin(x)` (the Ceres Jet convention), not `std::sin(x)`.
// NumTraits make Dual usable as an Eigen scalar.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

namespace galileo {

template <class S, int N>
struct Dual;

namespace detail {
template <class T>
struct is_dual : std::false_type {};
template <class S, int N>
struct is_dual<Dual<S, N>> : std::true_type {};

// U is a "lower" operand of Dual<S, N>: an arithmetic type or (recursively) S.
template <class U, class S>
struct is_lower : std::bool_constant<std::is_arithmetic_v<U> || std::is_same_v<U, S>> {};
template <class U, class S2, int N2>
struct is_lower<U, Dual<S2, N2>>
    : std::bool_constant<std::is_arithmetic_v<U> || std::is_same_v<U, Dual<S2, N2>> ||
                         is_lower<U, S2>::value> {};
}  // namespace detail

template <class S, int N>
struct Dual {
  using Scalar = S;
  static constexpr int kWidth = N;

  S a;
  std::array<S, N> v;

  Dual() : a(0.0) { v.fill(S(0.0)); }
  // Implicit from lower scalars: a constant.
  template <class U, std::enable_if_t<detail::is_lower<U, S>::value, int> = 0>
  Dual(const U& value) : a(value) {  // NOLINT(google-explicit-constructor)
    v.fill(S(0.0));
  }

  Dual& operator+=(const Dual& y) { return *this = *this + y; }
  Dual& operator-=(const Dual& y) { return *this = *this - y; }
  Dual& operator*=(const Dual& y) { return *this = *this * y; }
  Dual& operator/=(const Dual& y) { return *this = *this / y; }
  template <class U, std::enable_if_t<detail::is_lower<U, S>::value, int> = 0>
  Dual& operator+=(const U& y) {
    a += y;
    return *this;
  }
  template <class U, std::enable_if_t<detail::is_lower<U, S>::value, int> = 0>
  Dual& operator-=(const U& y) {
    a -= y;
    return *this;
  }
  template <class U, std::enable_if_t<detail::is_lower<U, S>::value, int> = 0>
  Dual& operator*=(const U& y) {
    a *= y;
    for (auto& d : v) d *= y;
    return *this;
  }
  template <class U, std::enable_if_t<detail::is_lower<U, S>::value, int> = 0>
  Dual& operator/=(const U& y) {
    return *this *= S(1.0) / S(y);
  }
};

template <class U, class S, int N>
using EnableLower = std::enable_if_t<detail::is_lower<U, S>::value, int>;

// ---- Arithmetic -------------------------------------------------------------------------

template <class S, int N>
Dual<S, N> operator+(const Dual<S, N>& x) {
  return x;
}
template <class S, int N>
Dual<S, N> operator-(const Dual<S, N>& x) {
  Dual<S, N> r;
  r.a = -x.a;
  for (int i = 0; i < N; ++i) r.v[i] = -x.v[i];
  return r;
}
template <class S, int N>
Dual<S, N> operator+(const Dual<S, N>& x, const Dual<S, N>& y) {
  Dual<S, N> r;
  r.a = x.a + y.a;
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] + y.v[i];
  return r;
}
template <class S, int N>
Dual<S, N> operator-(const Dual<S, N>& x, const Dual<S, N>& y) {
  Dual<S, N> r;
  r.a = x.a - y.a;
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] - y.v[i];
  return r;
}
template <class S, int N>
Dual<S, N> operator*(const Dual<S, N>& x, const Dual<S, N>& y) {
  Dual<S, N> r;
  r.a = x.a * y.a;
  for (int i = 0; i < N; ++i) r.v[i] = x.a * y.v[i] + x.v[i] * y.a;
  return r;
}
template <class S, int N>
Dual<S, N> operator/(const Dual<S, N>& x, const Dual<S, N>& y) {
  const S inv = S(1.0) / y.a;
  Dual<S, N> r;
  r.a = x.a * inv;
  for (int i = 0; i < N; ++i) r.v[i] = (x.v[i] - r.a * y.v[i]) * inv;
  return r;
}

template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> operator+(const Dual<S, N>& x, const U& y) {
  Dual<S, N> r = x;
  r.a += y;
  return r;
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> operator+(const U& y, const Dual<S, N>& x) {
  return x + y;
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> operator-(const Dual<S, N>& x, const U& y) {
  Dual<S, N> r = x;
  r.a -= y;
  return r;
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> operator-(const U& y, const Dual<S, N>& x) {
  Dual<S, N> r = -x;
  r.a += y;
  return r;
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> operator*(const Dual<S, N>& x, const U& y) {
  Dual<S, N> r;
  r.a = x.a * y;
  for (int i = 0; i < N; ++i) r.v[i] = x.v[i] * y;
  return r;
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> operator*(const U& y, const Dual<S, N>& x) {
  return x * y;
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> operator/(const Dual<S, N>& x, const U& y) {
  return x * (S(1.0) / S(y));
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> operator/(const U& y, const Dual<S, N>& x) {
  return Dual<S, N>(y) / x;
}

// ---- Values -----------------------------------------------------------------------------

/// The double value at the bottom of any nesting (for branch decisions in templated code).
inline double value_of(double x) { return x; }
template <class S, int N>
double value_of(const Dual<S, N>& x) {
  return value_of(x.a);
}

/// Whether x has no derivative part at any nesting, i.e. is a constant (with `and_zero`, also
/// a zero value: what its derivative parts must be).
inline bool carries_no_derivative(double x, bool and_zero = false) { return !and_zero || x == 0.0; }
template <class S, int N>
bool carries_no_derivative(const Dual<S, N>& x, bool and_zero = false) {
  for (const S& d : x.v)
    if (!carries_no_derivative(d, true)) return false;
  return carries_no_derivative(x.a, and_zero);
}

// ---- Comparisons (on values) ------------------------------------------------------------

template <class S, int N>
const S& value_part(const Dual<S, N>& x) {
  return x.a;
}
template <class U, std::enable_if_t<std::is_arithmetic_v<U>, int> = 0>
const U& value_part(const U& x) {
  return x;
}

#define GALILEO_DUAL_COMPARE(op)                               \
  template <class S, int N>                                    \
  bool operator op(const Dual<S, N>& x, const Dual<S, N>& y) { \
    return x.a op y.a;                                         \
  }                                                            \
  template <class S, int N, class U, EnableLower<U, S, N> = 0> \
  bool operator op(const Dual<S, N>& x, const U& y) {          \
    return x.a op y;                                           \
  }                                                            \
  template <class S, int N, class U, EnableLower<U, S, N> = 0> \
  bool operator op(const U& y, const Dual<S, N>& x) {          \
    return y op x.a;                                           \
  }
GALILEO_DUAL_COMPARE(<)
GALILEO_DUAL_COMPARE(>)
GALILEO_DUAL_COMPARE(<=)
GALILEO_DUAL_COMPARE(>=)
GALILEO_DUAL_COMPARE(==)
GALILEO_DUAL_COMPARE(!=)
#undef GALILEO_DUAL_COMPARE

// ---- Functions (chain rule: f(x) with f'(x) evaluated on the value) ----------------------

template <class S, int N>
Dual<S, N> chain(const Dual<S, N>& x, const S& f, const S& df) {
  Dual<S, N> r;
  r.a = f;
  for (int i = 0; i < N; ++i) r.v[i] = df * x.v[i];
  return r;
}

template <class S, int N>
Dual<S, N> sin(const Dual<S, N>& x) {
  using std::cos;
  using std::sin;
  return chain(x, S(sin(x.a)), S(cos(x.a)));
}
template <class S, int N>
Dual<S, N> cos(const Dual<S, N>& x) {
  using std::cos;
  using std::sin;
  return chain(x, S(cos(x.a)), S(-sin(x.a)));
}
template <class S, int N>
Dual<S, N> tan(const Dual<S, N>& x) {
  using std::tan;
  const S t = tan(x.a);
  return chain(x, t, S(1.0 + t * t));
}
template <class S, int N>
Dual<S, N> asin(const Dual<S, N>& x) {
  using std::asin;
  using std::sqrt;
  return chain(x, S(asin(x.a)), S(1.0 / sqrt(1.0 - x.a * x.a)));
}
template <class S, int N>
Dual<S, N> acos(const Dual<S, N>& x) {
  using std::acos;
  using std::sqrt;
  return chain(x, S(acos(x.a)), S(-1.0 / sqrt(1.0 - x.a * x.a)));
}
template <class S, int N>
Dual<S, N> atan(const Dual<S, N>& x) {
  using std::atan;
  return chain(x, S(atan(x.a)), S(1.0 / (1.0 + x.a * x.a)));
}
template <class S, int N>
Dual<S, N> sinh(const Dual<S, N>& x) {
  using std::cosh;
  using std::sinh;
  return chain(x, S(sinh(x.a)), S(cosh(x.a)));
}
template <class S, int N>
Dual<S, N> cosh(const Dual<S, N>& x) {
  using std::cosh;
  using std::sinh;
  return chain(x, S(cosh(x.a)), S(sinh(x.a)));
}
template <class S, int N>
Dual<S, N> tanh(const Dual<S, N>& x) {
  using std::tanh;
  const S t = tanh(x.a);
  return chain(x, t, S(1.0 - t * t));
}
template <class S, int N>
Dual<S, N> exp(const Dual<S, N>& x) {
  using std::exp;
  const S e = exp(x.a);
  return chain(x, e, e);
}
template <class S, int N>
Dual<S, N> log(const Dual<S, N>& x) {
  using std::log;
  return chain(x, S(log(x.a)), S(1.0 / x.a));
}
template <class S, int N>
Dual<S, N> sqrt(const Dual<S, N>& x) {
  using std::sqrt;
  const S s = sqrt(x.a);
  return chain(x, s, S(0.5 / s));
}
template <class S, int N>
Dual<S, N> abs(const Dual<S, N>& x) {
  return x < 0.0 ? -x : x;
}
template <class S, int N>
Dual<S, N> fabs(const Dual<S, N>& x) {
  return abs(x);
}
template <class S, int N>
Dual<S, N> floor(const Dual<S, N>& x) {
  using std::floor;
  return chain(x, S(floor(x.a)), S(0.0));
}
template <class S, int N>
Dual<S, N> ceil(const Dual<S, N>& x) {
  using std::ceil;
  return chain(x, S(ceil(x.a)), S(0.0));
}
template <class S, int N>
Dual<S, N> pow(const Dual<S, N>& x, double p) {
  using std::pow;
  return chain(x, S(pow(x.a, p)), S(p * pow(x.a, p - 1.0)));
}
template <class S, int N>
Dual<S, N> pow(double b, const Dual<S, N>& x) {
  using std::log;
  using std::pow;
  const S f = pow(b, x.a);
  return chain(x, f, S(std::log(b) * f));
}
template <class S, int N>
Dual<S, N> pow(const Dual<S, N>& x, const Dual<S, N>& y) {
  return exp(y * log(x));
}
template <class S, int N>
Dual<S, N> atan2(const Dual<S, N>& y, const Dual<S, N>& x) {
  using std::atan2;
  Dual<S, N> r;
  r.a = atan2(y.a, x.a);
  const S inv = S(1.0) / (x.a * x.a + y.a * y.a);
  for (int i = 0; i < N; ++i) r.v[i] = (x.a * y.v[i] - y.a * x.v[i]) * inv;
  return r;
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> atan2(const Dual<S, N>& y, const U& x) {
  return atan2(y, Dual<S, N>(x));
}
template <class S, int N, class U, EnableLower<U, S, N> = 0>
Dual<S, N> atan2(const U& y, const Dual<S, N>& x) {
  return atan2(Dual<S, N>(y), x);
}
template <class S, int N>
Dual<S, N> hypot(const Dual<S, N>& x, const Dual<S, N>& y) {
  return sqrt(x * x + y * y);
}
template <class S, int N>
Dual<S, N> fmax(const Dual<S, N>& x, const Dual<S, N>& y) {
  return x < y ? y : x;
}
template <class S, int N>
Dual<S, N> fmin(const Dual<S, N>& x, const Dual<S, N>& y) {
  return y < x ? y : x;
}

template <class S, int N>
bool isfinite(const Dual<S, N>& x) {
  using std::isfinite;
  if (!isfinite(x.a)) return false;
  for (const auto& d : x.v)
    if (!isfinite(d)) return false;
  return true;
}
template <class S, int N>
bool isnan(const Dual<S, N>& x) {
  using std::isnan;
  return isnan(x.a);
}
template <class S, int N>
bool isinf(const Dual<S, N>& x) {
  using std::isinf;
  return isinf(x.a);
}

}  // namespace galileo

namespace Eigen {

template <class S, int N>
struct NumTraits<galileo::Dual<S, N>> : GenericNumTraits<galileo::Dual<S, N>> {
  using Real = galileo::Dual<S, N>;
  using NonInteger = galileo::Dual<S, N>;
  using Nested = galileo::Dual<S, N>;
  using Literal = galileo::Dual<S, N>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = (N + 1) * NumTraits<S>::ReadCost,
    AddCost = (N + 1) * NumTraits<S>::AddCost,
    MulCost = (2 * N + 1) * NumTraits<S>::MulCost,
  };
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real dummy_precision() { return Real(1e-12); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static int digits10() { return std::numeric_limits<double>::digits10; }
};

template <class S, int N, typename BinaryOp>
struct ScalarBinaryOpTraits<galileo::Dual<S, N>, double, BinaryOp> {
  using ReturnType = galileo::Dual<S, N>;
};
template <class S, int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, galileo::Dual<S, N>, BinaryOp> {
  using ReturnType = galileo::Dual<S, N>;
};

}  // namespace Eigen
