#pragma once

// Cost and constraint terms of a multi-phase Bolza problem. Every term
// is evaluated on ambient states x (nx entries of the phase manifold) and controls u (nu),
// for the four scalar types of galileo/core/autodiff.hpp. The *T helpers below implement
// the four overloads from one template, so a term is written once.

#include <string>
#include <vector>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/export.hpp"

namespace galileo {

class Manifold;
class Dynamics;

/// What a term factory knows about the phase it is built for.
struct TermContext {
  std::string phase_name;
  int nx = 0;
  int ndx = 0;
  int nu = 0;
  const Manifold* manifold = nullptr;
  const Dynamics* dynamics = nullptr;
  /// The problem's static parameters, by name (Problem::parameters). The transcription
  /// passes their values behind every state buffer a term sees: x[nx + i] is parameter i
  /// (for a boundary constraint, points[num_points()] holds them, followed by each point's
  /// phase duration). A term that does not use parameters reads only x[0..nx) and need not
  /// know.
  std::vector<std::string> parameters;
  /// Whether the caller also passes the time t behind the parameters, as the call's scalar:
  /// x[nx + parameters.size()] (the transcription and the outputs do, for the running costs
  /// and path and integral constraints of a problem file; terminal costs get the duration,
  /// jump maps and boundary constraints no time). Its derivatives are those of t in free
  /// phase durations, so a time-varying term that reads t there (and says so,
  /// time_differentiable()) may be used where durations are free.
  bool active_time = false;
};

/// L(t, x, u), integrated over the phase by the Radau quadrature.
///
/// A cost that is a sum of squares may say so: with num_residuals() = k > 0 it promises
/// L = 1/2 |r|^2 for the k residuals r(t, x, u) of residuals(), which least-squares backends
/// (ceres) then use directly.
class GALILEO_API RunningCost {
 public:
  virtual ~RunningCost() = default;
  virtual bool time_varying() const { return false; }
  /// Whether the term reads t from its state buffer (TermContext::active_time), so that its
  /// derivatives in free durations follow; else a time-varying term needs fixed durations.
  virtual bool time_differentiable() const { return false; }
  virtual double evaluate(double t, const double* x, const double* u) const = 0;
  virtual Jet1 evaluate(double t, const Jet1* x, const Jet1* u) const = 0;
  virtual Jet2 evaluate(double t, const Jet2* x, const Jet2* u) const = 0;
  virtual Taped evaluate(double t, const Taped* x, const Taped* u) const = 0;
  virtual int num_residuals() const { return 0; }
  virtual void residuals(double t, const double* x, const double* u, double* r) const {}
  virtual void residuals(double t, const Jet1* x, const Jet1* u, Jet1* r) const {}
  virtual void residuals(double t, const Jet2* x, const Jet2* u, Jet2* r) const {}
  virtual void residuals(double t, const Taped* x, const Taped* u, Taped* r) const {}
};

/// Phi(x(tf), T) at the end of a phase, where T is the phase duration (a decision variable
/// when the duration is free: minimum-time problems use Phi = T). Sums of squares may say so
/// as for RunningCost: Phi = 1/2 |r(x(tf), T)|^2.
class GALILEO_API TerminalCost {
 public:
  virtual ~TerminalCost() = default;
  virtual double evaluate(const double* x, const double& duration) const = 0;
  virtual Jet1 evaluate(const Jet1* x, const Jet1& duration) const = 0;
  virtual Jet2 evaluate(const Jet2* x, const Jet2& duration) const = 0;
  virtual Taped evaluate(const Taped* x, const Taped& duration) const = 0;
  virtual int num_residuals() const { return 0; }
  virtual void residuals(const double* x, const double& duration, double* r) const {}
  virtual void residuals(const Jet1* x, const Jet1& duration, Jet1* r) const {}
  virtual void residuals(const Jet2* x, const Jet2& duration, Jet2* r) const {}
  virtual void residuals(const Taped* x, const Taped& duration, Taped* r) const {}
};

/// lower <= c(t, x, u) <= upper at the collocation points (and, if asked, the phase start).
/// Bounds of +-infinity mean one-sided; lower == upper an equality.
class GALILEO_API PathConstraint {
 public:
  virtual ~PathConstraint() = default;
  virtual int size() const = 0;
  virtual std::vector<double> lower() const = 0;
  virtual std::vector<double> upper() const = 0;
  virtual bool time_varying() const { return false; }
  /// As RunningCost::time_differentiable().
  virtual bool time_differentiable() const { return false; }
  /// What each row constrains, with its unit ("FR_foot velocity x (m/s)"), for outputs and
  /// plots; size() entries. Default: "row 0", "row 1", ...
  virtual std::vector<std::string> row_names() const;
  virtual void evaluate(double t, const double* x, const double* u, double* c) const = 0;
  virtual void evaluate(double t, const Jet1* x, const Jet1* u, Jet1* c) const = 0;
  virtual void evaluate(double t, const Jet2* x, const Jet2* u, Jet2* c) const = 0;
  virtual void evaluate(double t, const Taped* x, const Taped* u, Taped* c) const = 0;
};

/// lower <= b(x_1, ..., x_K) <= upper on the states at K event points (phase starts or
/// ends). points[k] has the nx of the phase that point belongs to; points[K] holds the
/// problem's parameters (TermContext::parameters) and then the K points' phase durations.
class GALILEO_API BoundaryConstraint {
 public:
  virtual ~BoundaryConstraint() = default;
  virtual int size() const = 0;
  virtual int num_points() const = 0;
  virtual std::vector<double> lower() const = 0;
  virtual std::vector<double> upper() const = 0;
  virtual void evaluate(const double* const* points, double* b) const = 0;
  virtual void evaluate(const Jet1* const* points, Jet1* b) const = 0;
  virtual void evaluate(const Jet2* const* points, Jet2* b) const = 0;
  virtual void evaluate(const Taped* const* points, Taped* b) const = 0;
};

/// x(t0 of phase p+1) = S(x(tf of phase p)), between manifolds of possibly different size.
class GALILEO_API JumpMap {
 public:
  virtual ~JumpMap() = default;
  virtual int nx_in() const = 0;
  virtual int nx_out() const = 0;
  virtual void evaluate(const double* x_minus, double* x_plus) const = 0;
  virtual void evaluate(const Jet1* x_minus, Jet1* x_plus) const = 0;
  virtual void evaluate(const Jet2* x_minus, Jet2* x_plus) const = 0;
  virtual void evaluate(const Taped* x_minus, Taped* x_plus) const = 0;
};

/// Derived provides `template <class T> T eval(double t, const T* x, const T* u) const`.
template <class Derived>
class RunningCostT : public RunningCost {
 public:
  double evaluate(double t, const double* x, const double* u) const override {
    return self().eval(t, x, u);
  }
  Jet1 evaluate(double t, const Jet1* x, const Jet1* u) const override {
    return self().eval(t, x, u);
  }
  Jet2 evaluate(double t, const Jet2* x, const Jet2* u) const override {
    return self().eval(t, x, u);
  }
  Taped evaluate(double t, const Taped* x, const Taped* u) const override {
    return self().eval(t, x, u);
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

/// Derived provides `template <class T> T eval(const T* x, const T& duration) const`.
template <class Derived>
class TerminalCostT : public TerminalCost {
 public:
  double evaluate(const double* x, const double& T) const override { return self().eval(x, T); }
  Jet1 evaluate(const Jet1* x, const Jet1& T) const override { return self().eval(x, T); }
  Jet2 evaluate(const Jet2* x, const Jet2& T) const override { return self().eval(x, T); }
  Taped evaluate(const Taped* x, const Taped& T) const override { return self().eval(x, T); }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

/// A running cost that is a sum of squares: Derived provides `int num_residuals() const` and
/// `template <class T> void residuals_t(double t, const T* x, const T* u, T* r) const`;
/// L = 1/2 |r|^2 follows.
template <class Derived>
class LeastSquaresRunningCostT : public RunningCost {
 public:
  double evaluate(double t, const double* x, const double* u) const override {
    return half_sq(t, x, u);
  }
  Jet1 evaluate(double t, const Jet1* x, const Jet1* u) const override { return half_sq(t, x, u); }
  Jet2 evaluate(double t, const Jet2* x, const Jet2* u) const override { return half_sq(t, x, u); }
  Taped evaluate(double t, const Taped* x, const Taped* u) const override {
    return half_sq(t, x, u);
  }
  void residuals(double t, const double* x, const double* u, double* r) const override {
    self().residuals_t(t, x, u, r);
  }
  void residuals(double t, const Jet1* x, const Jet1* u, Jet1* r) const override {
    self().residuals_t(t, x, u, r);
  }
  void residuals(double t, const Jet2* x, const Jet2* u, Jet2* r) const override {
    self().residuals_t(t, x, u, r);
  }
  void residuals(double t, const Taped* x, const Taped* u, Taped* r) const override {
    self().residuals_t(t, x, u, r);
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
  template <class T>
  T half_sq(double t, const T* x, const T* u) const {
    T* r = thread_scratch<T, 10>(self().num_residuals());
    self().residuals_t(t, x, u, r);
    T s(0.0);
    for (int i = 0; i < self().num_residuals(); ++i) s += r[i] * r[i];
    return 0.5 * s;
  }
};

/// The terminal counterpart: Derived provides `num_residuals()` and
/// `template <class T> void residuals_t(const T* x, const T& duration, T* r) const`.
template <class Derived>
class LeastSquaresTerminalCostT : public TerminalCost {
 public:
  double evaluate(const double* x, const double& T) const override { return half_sq(x, T); }
  Jet1 evaluate(const Jet1* x, const Jet1& T) const override { return half_sq(x, T); }
  Jet2 evaluate(const Jet2* x, const Jet2& T) const override { return half_sq(x, T); }
  Taped evaluate(const Taped* x, const Taped& T) const override { return half_sq(x, T); }
  void residuals(const double* x, const double& T, double* r) const override {
    self().residuals_t(x, T, r);
  }
  void residuals(const Jet1* x, const Jet1& T, Jet1* r) const override {
    self().residuals_t(x, T, r);
  }
  void residuals(const Jet2* x, const Jet2& T, Jet2* r) const override {
    self().residuals_t(x, T, r);
  }
  void residuals(const Taped* x, const Taped& T, Taped* r) const override {
    self().residuals_t(x, T, r);
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
  template <class S>
  S half_sq(const S* x, const S& T) const {
    S* r = thread_scratch<S, 11>(self().num_residuals());
    self().residuals_t(x, T, r);
    S s(0.0);
    for (int i = 0; i < self().num_residuals(); ++i) s += r[i] * r[i];
    return 0.5 * s;
  }
};

/// Derived provides `template <class T> void eval(double t, const T* x, const T* u, T* c) const`.
template <class Derived>
class PathConstraintT : public PathConstraint {
 public:
  void evaluate(double t, const double* x, const double* u, double* c) const override {
    self().eval(t, x, u, c);
  }
  void evaluate(double t, const Jet1* x, const Jet1* u, Jet1* c) const override {
    self().eval(t, x, u, c);
  }
  void evaluate(double t, const Jet2* x, const Jet2* u, Jet2* c) const override {
    self().eval(t, x, u, c);
  }
  void evaluate(double t, const Taped* x, const Taped* u, Taped* c) const override {
    self().eval(t, x, u, c);
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

/// Derived provides `template <class T> void eval(const T* const* points, T* b) const`.
template <class Derived>
class BoundaryConstraintT : public BoundaryConstraint {
 public:
  void evaluate(const double* const* p, double* b) const override { self().eval(p, b); }
  void evaluate(const Jet1* const* p, Jet1* b) const override { self().eval(p, b); }
  void evaluate(const Jet2* const* p, Jet2* b) const override { self().eval(p, b); }
  void evaluate(const Taped* const* p, Taped* b) const override { self().eval(p, b); }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

/// Derived provides `template <class T> void eval(const T* x_minus, T* x_plus) const`.
template <class Derived>
class JumpMapT : public JumpMap {
 public:
  void evaluate(const double* x, double* y) const override { self().eval(x, y); }
  void evaluate(const Jet1* x, Jet1* y) const override { self().eval(x, y); }
  void evaluate(const Jet2* x, Jet2* y) const override { self().eval(x, y); }
  void evaluate(const Taped* x, Taped* y) const override { self().eval(x, y); }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace galileo
