#pragma once

// Reverse-mode automatic differentiation on a tape (operator overloading).
//
// Taped is the fourth scalar type a templated model is evaluated on (after double, Jet1 and
// Jet2, galileo/core/autodiff.hpp). Each arithmetic operation on active values appends one
// node to the Tape of its operands: the operand indices and the operation's first and second
// partial derivatives at the recorded point. The sweeps over a tape
// (galileo/core/tape_derivatives.hpp) then give Jacobians by forward tangent sweeps and
// Hessians of a weighted sum of the outputs by one forward-over-reverse sweep, over only the
// seed directions the sparsity of the recording needs. A recording holds for the values it
// was made at; it is remade at every point, so branches on values are followed as the double
// evaluation follows them.
//
// Constants (a Taped made from a double) are passive: operations on them alone record
// nothing, and a product with the constant 0 is the constant 0 (so a robot model's zero
// offsets and axis components cost no nodes). Products and sums with constants record
// nothing either: the value carries its scale to the next operation that records. Math
// functions are found by argument-dependent lookup, as for Dual: `using std::sin; sin(x)`.
// fmax and fmin record both operands, so a sparsity pattern from one recording covers both
// sides of the choice.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "galileo/core/export.hpp"

namespace galileo {

/// One elementary operation out = phi(a, b) (b = -1 for a unary one; a = b = -1 for an input),
/// with its partials at the recorded point. `kind` says which second partials exist
/// structurally (whatever their value here: sin''(0) = 0 is still a second derivative); the
/// h fields of the others are not written.
struct TapeNode {
  enum : std::uint32_t { kAA = 1, kAB = 2, kBB = 4 };
  int a, b;
  std::uint32_t kind;
  double da, db, haa, hab, hbb;
};

struct Taped;

#if defined(__GNUC__)
#define GALILEO_TAPE_INLINE inline __attribute__((always_inline))
#else
#define GALILEO_TAPE_INLINE inline
#endif

/// A recording. clear() starts a new one: values recorded before it must not be used after.
/// Its storage grows on demand and is kept: recording does not allocate once warm.
class GALILEO_API Tape {
 public:
  Tape() = default;
  Tape(const Tape&) = delete;
  Tape& operator=(const Tape&) = delete;

  void clear() {
    size_ = 0;
    ++epoch_;
  }
  int size() const { return size_; }
  const TapeNode* nodes() const { return nodes_; }
  const TapeNode& node(int k) const { return nodes_[k]; }
  /// Counts recordings, so that Taped values of different recordings never compare equal
  /// byte for byte (models cache work keyed on their inputs' bytes).
  std::uint32_t epoch() const { return epoch_; }
  /// A new independent variable with value v.
  inline Taped input(double v);

  /// Storage for n nodes without growing.
  void reserve(int n) {
    while (capacity_ < n) grow();
  }
  /// Room for one more node; its index.
  GALILEO_TAPE_INLINE int append() {
    if (size_ == capacity_) grow();
    return size_++;
  }
  TapeNode& at(int k) { return nodes_[k]; }

 private:
  void grow();
  std::vector<TapeNode> storage_;
  TapeNode* nodes_ = nullptr;
  int size_ = 0, capacity_ = 0;
  std::uint32_t epoch_ = 1;
};

/// A value on a tape, or a constant (tape == nullptr): v = c * (node i's value) + an offset,
/// where the scale c is carried here and not recorded (a product with a constant, a sum
/// with one, a negation, abs: no node), and the offset is only in v (derivatives do not see
/// it). 32 bytes without padding, so that comparing bytes compares value, tape, node, scale
/// and recording.
struct Taped {
  double v = 0.0;
  Tape* tape = nullptr;
  int i = -1;
  std::uint32_t epoch = 0;
  double c = 1.0;  // d v / d (node i)

  Taped() = default;
  template <class U, std::enable_if_t<std::is_arithmetic_v<U>, int> = 0>
  Taped(U value) : v(static_cast<double>(value)) {}  // NOLINT(google-explicit-constructor)

  bool active() const { return tape != nullptr; }

  Taped& operator+=(const Taped& y);
  Taped& operator-=(const Taped& y);
  Taped& operator*=(const Taped& y);
  Taped& operator/=(const Taped& y);
};
static_assert(sizeof(Taped) == 32, "Taped has no padding bytes");

namespace tape_detail {

GALILEO_TAPE_INLINE Taped make(Tape* t, int k, double v) {
  Taped r;
  r.v = v;
  r.tape = t;
  r.i = k;
  r.epoch = t->epoch();
  return r;
}

// A node of derivative d (x's scale included) and no second derivative.
GALILEO_TAPE_INLINE Taped linear1(const Taped& x, double v, double d) {
  const int k = x.tape->append();
  TapeNode& n = x.tape->at(k);
  n.a = x.i;
  n.b = -1;
  n.kind = 0;
  n.da = d * x.c;
  return make(x.tape, k, v);
}

// x with value v and its scale times s: no node.
GALILEO_TAPE_INLINE Taped scaled(const Taped& x, double v, double s) {
  Taped r = x;
  r.v = v;
  r.c = x.c * s;
  return r;
}

// The node's partials are with respect to the operands' nodes: the operands' scales enter
// them (d/du phi(c u) = c phi', d^2/du^2 = c^2 phi'').
GALILEO_TAPE_INLINE Taped unary(const Taped& x, double v, double d, double h) {
  const int k = x.tape->append();
  TapeNode& n = x.tape->at(k);
  n.a = x.i;
  n.b = -1;
  n.kind = TapeNode::kAA;
  n.da = d * x.c;
  n.haa = h * x.c * x.c;
  return make(x.tape, k, v);
}

GALILEO_TAPE_INLINE Taped linear2(const Taped& x, const Taped& y, double v, double dx, double dy) {
  const int k = x.tape->append();
  TapeNode& n = x.tape->at(k);
  n.a = x.i;
  n.b = y.i;
  n.kind = 0;
  n.da = dx * x.c;
  n.db = dy * y.c;
  return make(x.tape, k, v);
}

GALILEO_TAPE_INLINE Taped binary(const Taped& x, const Taped& y, double v, double dx, double dy,
                                 double hxx, double hxy, double hyy, std::uint32_t kind) {
  const int k = x.tape->append();
  TapeNode& n = x.tape->at(k);
  n.a = x.i;
  n.b = y.i;
  n.kind = kind;
  n.da = dx * x.c;
  n.db = dy * y.c;
  n.haa = hxx * x.c * x.c;
  n.hab = hxy * x.c * y.c;
  n.hbb = hyy * y.c * y.c;
  return make(x.tape, k, v);
}

}  // namespace tape_detail

inline Taped Tape::input(double v) {
  const int k = append();
  TapeNode& n = nodes_[k];
  n.a = n.b = -1;
  n.kind = 0;
  return tape_detail::make(this, k, v);
}

// ---- Arithmetic -------------------------------------------------------------------------

GALILEO_TAPE_INLINE Taped operator+(const Taped& x) { return x; }
GALILEO_TAPE_INLINE Taped operator-(const Taped& x) {
  if (!x.active()) return Taped(-x.v);
  return tape_detail::scaled(x, -x.v, -1.0);
}

GALILEO_TAPE_INLINE Taped operator+(const Taped& x, double c) {
  if (!x.active()) return Taped(x.v + c);
  return tape_detail::scaled(x, x.v + c, 1.0);
}
GALILEO_TAPE_INLINE Taped operator+(double c, const Taped& x) { return x + c; }
GALILEO_TAPE_INLINE Taped operator+(const Taped& x, const Taped& y) {
  if (!y.active()) return x + y.v;
  if (!x.active()) return y + x.v;
  return tape_detail::linear2(x, y, x.v + y.v, 1.0, 1.0);
}

GALILEO_TAPE_INLINE Taped operator-(const Taped& x, double c) { return x + (-c); }
GALILEO_TAPE_INLINE Taped operator-(double c, const Taped& x) {
  if (!x.active()) return Taped(c - x.v);
  return tape_detail::scaled(x, c - x.v, -1.0);
}
GALILEO_TAPE_INLINE Taped operator-(const Taped& x, const Taped& y) {
  if (!y.active()) return x - y.v;
  if (!x.active()) return x.v - y;
  return tape_detail::linear2(x, y, x.v - y.v, 1.0, -1.0);
}

GALILEO_TAPE_INLINE Taped operator*(const Taped& x, double c) {
  if (!x.active() || c == 0.0) return Taped(x.v * c);
  return tape_detail::scaled(x, x.v * c, c);
}
GALILEO_TAPE_INLINE Taped operator*(double c, const Taped& x) { return x * c; }
GALILEO_TAPE_INLINE Taped operator*(const Taped& x, const Taped& y) {
  if (!y.active()) return x * y.v;
  if (!x.active()) return y * x.v;
  return tape_detail::binary(x, y, x.v * y.v, y.v, x.v, 0.0, 1.0, 0.0, TapeNode::kAB);
}

GALILEO_TAPE_INLINE Taped operator/(const Taped& x, double c) { return x * (1.0 / c); }
GALILEO_TAPE_INLINE Taped operator/(double c, const Taped& y) {
  if (!y.active()) return Taped(c / y.v);
  const double inv = 1.0 / y.v, r = c * inv;
  return tape_detail::unary(y, r, -r * inv, 2.0 * r * inv * inv);
}
GALILEO_TAPE_INLINE Taped operator/(const Taped& x, const Taped& y) {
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

#define GALILEO_TAPED_COMPARE(op)                                                \
  inline bool operator op(const Taped& x, const Taped& y) { return x.v op y.v; } \
  inline bool operator op(const Taped& x, double y) { return x.v op y; }         \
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
  return unary(x, f, d1, d2);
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
  return tape_detail::apply(x, f, p * std::pow(x.v, p - 1.0),
                            p * (p - 1.0) * std::pow(x.v, p - 2.0));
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
  return tape_detail::scaled(x, std::fabs(x.v), x.v < 0.0 ? -1.0 : 1.0);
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
  if (!x.active()) return tape_detail::unary(y, f, dy, hyy);
  if (!y.active()) return tape_detail::unary(x, f, dx, hxx);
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
  if (!y.active()) return first ? scaled(x, v, 1.0) : linear1(x, v, 0.0);
  if (!x.active()) return first ? linear1(y, v, 0.0) : scaled(y, v, 1.0);
  return linear2(x, y, v, first ? 1.0 : 0.0, first ? 0.0 : 1.0);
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
