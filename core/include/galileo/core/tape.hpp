#pragma once

// Reverse-mode automatic differentiation on a tape (operator overloading).
//
// Taped is the fourth scalar type a templated model is evaluated on (after double, Jet1 and
// Jet2, galileo/core/autodiff.hpp). Each arithmetic operation on active values appends one
// node to the Tape of its operands: the operand indices and the operation's first and second
// partial derivatives at the recorded point. The sweeps over a tape (galileo/core/tape_sweeps.hpp)
// then give Jacobians by forward tangent sweeps and Hessians of a weighted sum of the
// outputs by one forward-over-reverse sweep, over only the seed directions the sparsity of
// the recording needs. A recording holds for the values it was made at; it is remade at
// every point, so branches on values are followed as the double evaluation follows them.
//
// Constants (a Taped made from a double) are passive: operations on them alone record
// nothing, and a product with the constant 0 is the constant 0 (so a robot model's zero
// offsets and axis components cost no nodes). Math functions are found by argument-dependent
// lookup, as for Dual: `using std::sin; sin(x)`. fmax and fmin record both operands, so a
// sparsity pattern from one recording covers both sides of the choice.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

namespace galileo {

/// One elementary operation out = phi(a, b) (b = -1 for a unary one; a = b = -1 for an input),
/// with its partials at the recorded point. `kind` says which second partials exist
/// structurally (whatever their value here: sin''(0) = 0 is still a second derivative).
struct TapeNode {
  enum : std::uint32_t { kAA = 1, kAB = 2, kBB = 4 };
  int a = -1, b = -1;
  std::uint32_t kind = 0;
  double da = 0.0, db = 0.0, haa = 0.0, hab = 0.0, hbb = 0.0;
};

struct Taped;

/// A recording. clear() starts a new one: values recorded before it must not be used after.
class Tape {
 public:
  std::vector<TapeNode> nodes;
  /// Counts recordings, so that Taped values of different recordings never compare equal
  /// byte for byte (models cache work keyed on their inputs' bytes).
  std::uint32_t epoch = 1;

  void clear() {
    nodes.clear();
    ++epoch;
  }
  int size() const { return static_cast<int>(nodes.size()); }
  /// A new independent variable with value v.
  inline Taped input(double v);
};

/// A value on a tape, or a constant (tape == nullptr). 24 bytes without padding, so that
/// comparing bytes compares value, tape, node and recording.
struct Taped {
  double v = 0.0;
  Tape* tape = nullptr;
  int i = -1;
  std::uint32_t epoch = 0;

  Taped() = default;
  template <class U, std::enable_if_t<std::is_arithmetic_v<U>, int> = 0>
  Taped(U value) : v(static_cast<double>(value)) {}  // NOLINT(google-explicit-constructor)

  bool active() const { return tape != nullptr; }

  Taped& operator+=(const Taped& y);
  Taped& operator-=(const Taped& y);
  Taped& operator*=(const Taped& y);
  Taped& operator/=(const Taped& y);
};
static_assert(sizeof(Taped) == 24, "Taped has no padding bytes");

namespace tape_detail {

inline Taped make(Tape* t, double v) {
  Taped r;
  r.v = v;
  r.tape = t;
  r.i = t->size() - 1;
  r.epoch = t->epoch;
  return r;
}

inline Taped unary(const Taped& x, double v, double d, double h, bool second) {
  TapeNode n;
  n.a = x.i;
  n.da = d;
  n.haa = h;
  n.kind = second ? TapeNode::kAA : 0u;
  x.tape->nodes.push_back(n);
  return make(x.tape, v);
}

inline Taped binary(const Taped& x, const Taped& y, double v, double dx, double dy, double hxx,
                    double hxy, double hyy, std::uint32_t kind) {
  TapeNode n;
  n.a = x.i;
  n.b = y.i;
  n.da = dx;
  n.db = dy;
  n.haa = hxx;
  n.hab = hxy;
  n.hbb = hyy;
  n.kind = kind;
  x.tape->nodes.push_back(n);
  return make(x.tape, v);
}

}  // namespace tape_detail

inline Taped Tape::input(double v) {
  nodes.push_back(TapeNode{});
  return tape_detail::make(this, v);
}

// ---- Arithmetic -------------------------------------------------------------------------

inline Taped operator+(const Taped& x) { return x; }
inline Taped operator-(const Taped& x) {
  if (!x.active()) return Taped(-x.v);
  return tape_detail::unary(x, -x.v, -1.0, 0.0, false);
}

inline Taped operator+(const Taped& x, double c) {
  if (!x.active()) return Taped(x.v + c);
  if (c == 0.0) return x;
  return tape_detail::unary(x, x.v + c, 1.0, 0.0, false);
}
inline Taped operator+(double c, const Taped& x) { return x + c; }
inline Taped operator+(const Taped& x, const Taped& y) {
  if (!y.active()) return x + y.v;
  if (!x.active()) return y + x.v;
  return tape_detail::binary(x, y, x.v + y.v, 1.0, 1.0, 0.0, 0.0, 0.0, 0u);
}

inline Taped operator-(const Taped& x, double c) { return x + (-c); }
inline Taped operator-(double c, const Taped& x) {
  if (!x.active()) return Taped(c - x.v);
  return tape_detail::unary(x, c - x.v, -1.0, 0.0, false);
}
inline Taped operator-(const Taped& x, const Taped& y) {
  if (!y.active()) return x - y.v;
  if (!x.active()) return x.v - y;
  return tape_detail::binary(x, y, x.v - y.v, 1.0, -1.0, 0.0, 0.0, 0.0, 0u);
}

inline Taped operator*(const Taped& x, double c) {
  if (!x.active() || c == 0.0) return Taped(x.v * c);
  if (c == 1.0) return x;
  return tape_detail::unary(x, x.v * c, c, 0.0, false);
}
inline Taped operator*(double c, const Taped& x) { return x * c; }
inline Taped operator*(const Taped& x, const Taped& y) {
  if (!y.active()) return x * y.v;
  if (!x.active()) return y * x.v;
  return tape_detail::binary(x, y, x.v * y.v, y.v, x.v, 0.0, 1.0, 0.0, TapeNode::kAB);
}

inline Taped operator/(const Taped& x, double c) { return x * (1.0 / c); }
inline Taped operator/(double c, const Taped& y) {
  if (!y.active()) return Taped(c / y.v);
  const double inv = 1.0 / y.v, r = c * inv;
  return tape_detail::unary(y, r, -r * inv, 2.0 * r * inv * inv, true);
}
inline Taped operator/(const Taped& x, const Taped& y) {
  if (!y.active()) return x / y.v;
  if (!x.active()) return x.v / y;
  const double inv = 1.0 / y.v, r = x.v * inv;
  return tape_detail::binary(x, y, r, inv, -r * inv, 0.0, -inv * inv, 2.0 * r * inv * inv,
                             TapeNode::kAB | TapeNode::kBB);
}

inline Taped& Taped::operator+=(const Taped& y) { return *this = *this + y; }
inline Taped& Taped::operator-=(const Taped& y) { return *this = *this - y; }
inline Taped& Taped::operator*=(const Taped& y) { return *this = *this * y; }
inline Taped& Taped::operator/=(const Taped& y) { return *this = *this / y; }

// ---- Values and comparisons (on values) --------------------------------------------------

inline double value_of(const Taped& x) { return x.v; }
/// A constant: no derivative part (with `and_zero`, also the value 0).
inline bool carries_no_derivative(const Taped& x, bool and_zero = false) {
  return !x.active() && (!and_zero || x.v == 0.0);
}

#define GALILEO_TAPED_COMPARE(op)                                                    \
  inline bool operator op(const Taped& x, const Taped& y) { return x.v op y.v; }     \
  inline bool operator op(const Taped& x, double y) { return x.v op y; }             \
  inline bool operator op(double x, const Taped& y) { return x op y.v; }
GALILEO_TAPED_COMPARE(<)
GALILEO_TAPED_COMPARE(>)
GALILEO_TAPED_COMPARE(<=)
GALILEO_TAPED_COMPARE(>=)
GALILEO_TAPED_COMPARE(==)
GALILEO_TAPED_COMPARE(!=)
#undef GALILEO_TAPED_COMPARE

// ---- Functions: f(x) with f' and f'' at the value ------------------------------------------

namespace tape_detail {
inline Taped apply(const Taped& x, double f, double d1, double d2) {
  if (!x.active()) return Taped(f);
  return unary(x, f, d1, d2, true);
}
}  // namespace tape_detail

inline Taped sin(const Taped& x) {
  const double s = std::sin(x.v);
  return tape_detail::apply(x, s, std::cos(x.v), -s);
}
inline Taped cos(const Taped& x) {
  const double c = std::cos(x.v);
  return tape_detail::apply(x, c, -std::sin(x.v), -c);
}
inline Taped tan(const Taped& x) {
  const double t = std::tan(x.v), d = 1.0 + t * t;
  return tape_detail::apply(x, t, d, 2.0 * t * d);
}
inline Taped asin(const Taped& x) {
  const double r = 1.0 - x.v * x.v, d = 1.0 / std::sqrt(r);
  return tape_detail::apply(x, std::asin(x.v), d, x.v * d / r);
}
inline Taped acos(const Taped& x) {
  const double r = 1.0 - x.v * x.v, d = 1.0 / std::sqrt(r);
  return tape_detail::apply(x, std::acos(x.v), -d, -x.v * d / r);
}
inline Taped atan(const Taped& x) {
  const double d = 1.0 / (1.0 + x.v * x.v);
  return tape_detail::apply(x, std::atan(x.v), d, -2.0 * x.v * d * d);
}
inline Taped sinh(const Taped& x) {
  const double s = std::sinh(x.v);
  return tape_detail::apply(x, s, std::cosh(x.v), s);
}
inline Taped cosh(const Taped& x) {
  const double c = std::cosh(x.v);
  return tape_detail::apply(x, c, std::sinh(x.v), c);
}
inline Taped tanh(const Taped& x) {
  const double t = std::tanh(x.v), d = 1.0 - t * t;
  return tape_detail::apply(x, t, d, -2.0 * t * d);
}
inline Taped exp(const Taped& x) {
  const double e = std::exp(x.v);
  return tape_detail::apply(x, e, e, e);
}
inline Taped log(const Taped& x) {
  const double inv = 1.0 / x.v;
  return tape_detail::apply(x, std::log(x.v), inv, -inv * inv);
}
inline Taped sqrt(const Taped& x) {
  const double s = std::sqrt(x.v), d = 0.5 / s;
  return tape_detail::apply(x, s, d, -0.5 * d / x.v);
}
inline Taped pow(const Taped& x, double p) {
  const double f = std::pow(x.v, p);
  return tape_detail::apply(x, f, p * std::pow(x.v, p - 1.0), p * (p - 1.0) * std::pow(x.v, p - 2.0));
}
inline Taped pow(double b, const Taped& x) {
  const double f = std::pow(b, x.v), l = std::log(b);
  return tape_detail::apply(x, f, l * f, l * l * f);
}
inline Taped pow(const Taped& x, const Taped& y) {
  if (!y.active()) return pow(x, y.v);
  if (!x.active()) return pow(x.v, y);
  return exp(y * log(x));
}
/// Linear on either side of 0 (its second derivative vanishes on both).
inline Taped abs(const Taped& x) {
  if (!x.active()) return Taped(std::fabs(x.v));
  return tape_detail::unary(x, std::fabs(x.v), x.v < 0.0 ? -1.0 : 1.0, 0.0, false);
}
inline Taped fabs(const Taped& x) { return abs(x); }
/// Piecewise constant: a constant.
inline Taped floor(const Taped& x) { return Taped(std::floor(x.v)); }
inline Taped ceil(const Taped& x) { return Taped(std::ceil(x.v)); }

inline Taped atan2(const Taped& y, const Taped& x) {
  const double r2 = x.v * x.v + y.v * y.v, inv = 1.0 / r2, inv2 = inv * inv;
  const double f = std::atan2(y.v, x.v);
  const double dy = x.v * inv, dx = -y.v * inv;
  const double hyy = -2.0 * x.v * y.v * inv2, hxx = -hyy, hxy = (y.v * y.v - x.v * x.v) * inv2;
  if (!x.active() && !y.active()) return Taped(f);
  if (!x.active()) return tape_detail::unary(y, f, dy, hyy, true);
  if (!y.active()) return tape_detail::unary(x, f, dx, hxx, true);
  return tape_detail::binary(y, x, f, dy, dx, hyy, hxy, hxx,
                             TapeNode::kAA | TapeNode::kAB | TapeNode::kBB);
}
inline Taped atan2(const Taped& y, double x) { return atan2(y, Taped(x)); }
inline Taped atan2(double y, const Taped& x) { return atan2(Taped(y), x); }
inline Taped hypot(const Taped& x, const Taped& y) { return sqrt(x * x + y * y); }

namespace tape_detail {
// The chosen operand, recorded with the other one at derivative 0: a pattern from this
// recording then includes both.
inline Taped select(bool first, const Taped& x, const Taped& y) {
  const double v = first ? x.v : y.v;
  if (!x.active() && !y.active()) return Taped(v);
  if (!y.active()) return unary(x, v, first ? 1.0 : 0.0, 0.0, false);
  if (!x.active()) return unary(y, v, first ? 0.0 : 1.0, 0.0, false);
  return binary(x, y, v, first ? 1.0 : 0.0, first ? 0.0 : 1.0, 0.0, 0.0, 0.0, 0u);
}
}  // namespace tape_detail
inline Taped fmax(const Taped& x, const Taped& y) { return tape_detail::select(!(x < y), x, y); }
inline Taped fmin(const Taped& x, const Taped& y) { return tape_detail::select(!(y < x), x, y); }

inline bool isfinite(const Taped& x) { return std::isfinite(x.v); }
inline bool isnan(const Taped& x) { return std::isnan(x.v); }
inline bool isinf(const Taped& x) { return std::isinf(x.v); }

}  // namespace galileo

namespace Eigen {

template <>
struct NumTraits<galileo::Taped> : GenericNumTraits<galileo::Taped> {
  using Real = galileo::Taped;
  using NonInteger = galileo::Taped;
  using Nested = galileo::Taped;
  using Literal = galileo::Taped;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 3,
    AddCost = 8,
    MulCost = 8,
  };
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real dummy_precision() { return Real(1e-12); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static int digits10() { return std::numeric_limits<double>::digits10; }
};

template <typename BinaryOp>
struct ScalarBinaryOpTraits<galileo::Taped, double, BinaryOp> {
  using ReturnType = galileo::Taped;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, galileo::Taped, BinaryOp> {
  using ReturnType = galileo::Taped;
};

}  // namespace Eigen
