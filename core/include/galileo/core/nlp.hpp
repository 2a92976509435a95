#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "galileo/core/export.hpp"

namespace galileo {

/// The time structure of an Nlp, for backends that exploit it (ocp_sqp); others ignore it.
/// Stages come in time order. Stage k owns its `state` variables (a knot), its `controls` and
/// `interior` variables (a segment's collocation states); its `transition` rows, as many as
/// its interior variables plus stage k+1's state, determine both from the stage's state and
/// controls (a segment's collocation defects, or the linkage into the next phase). The last
/// stage has no transition. Every other row, objective term and Hessian entry involves the
/// variables of one stage and at most the next stage's state.
///
/// A stage's state may end with variables that are the previous stage's controls too
/// (carried: a control node that two segments share, when the control degree is below the
/// state degree). They are the only variables two stages list; the previous stage's
/// transition does not count or determine them.
///
/// A stage's `label` says which part of the problem it is, the same in every NLP of one
/// family (an MPC's cycles, whose horizons drop phases at the front and add them at the
/// back): a backend that carries a warm start to the next NLP matches stages by it. Empty
/// means unknown; stages then match by position.
struct StageStructure {
  struct Stage {
    std::vector<int> state, controls, interior, transition;
    std::string label;
  };
  std::vector<Stage> stages;
};

/// A backend-neutral sparse nonlinear program (what a transcription hands to a solver):
///
///   minimize f(x)  subject to  x_L <= x <= x_U,  g_L <= g(x) <= g_U,
///
/// with n variables and m constraints. Bounds of +-infinity mean unbounded; g_L == g_U is an
/// equality. Jacobian and Hessian are given as triplets with a fixed structure; the Hessian
/// of the Lagrangian  sigma f(x) + sum_j lambda_j g_j(x)  holds the lower triangle only
/// (rows[k] >= cols[k]). Structures may contain duplicates only where documented (none here).
///
/// Evaluations return false when the result is not finite or cannot be computed;
/// failure_message() then says where (which phase, segment and point for a transcription).
/// Evaluations are not const: implementations cache per x.
class GALILEO_API Nlp {
 public:
  virtual ~Nlp() = default;

  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  virtual void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) const = 0;
  virtual void initial_point(double* x) const = 0;

  virtual bool objective(const double* x, double* f) = 0;
  virtual bool gradient(const double* x, double* grad) = 0;
  virtual bool constraints(const double* x, double* g) = 0;

  virtual int jacobian_nonzeros() const = 0;
  virtual void jacobian_structure(int* rows, int* cols) const = 0;
  virtual bool jacobian(const double* x, double* values) = 0;

  virtual int hessian_nonzeros() const = 0;
  virtual void hessian_structure(int* rows, int* cols) const = 0;
  virtual bool hessian(const double* x, double objective_factor, const double* multipliers,
                       double* values) = 0;

  // ---- Optional least-squares structure of the objective ----
  // f(x) = 1/2 |r(x)|^2 + f_rest(x), where r has num_residuals() entries (0: none known).
  // f_rest = f - 1/2 |r|^2 and its gradient grad f - J_r^T r follow from the rest of the
  // interface. Backends built on Gauss-Newton or Levenberg-Marquardt (ceres) use r directly;
  // the others ignore it. The residual Jacobian is given as triplets with a fixed structure.
  virtual int num_residuals() const { return 0; }
  virtual bool residuals(const double* x, double* r) { return false; }
  virtual int residual_jacobian_nonzeros() const { return 0; }
  virtual void residual_jacobian_structure(int* rows, int* cols) const {}
  virtual bool residual_jacobian(const double* x, double* values) { return false; }

  /// The stage structure, if the NLP has one; else false and why not in *why_not.
  virtual bool stage_structure(StageStructure* out, std::string* why_not) const {
    *why_not = "this NLP does not describe its stages";
    return false;
  }

  /// Multipliers to start from (a warm start, e.g. the last MPC cycle's), in NlpSolution's
  /// layout: lambda (m) of the Lagrangian f + lambda^T g, and the bound multipliers (n
  /// each, >= 0). False (the default): none, and a backend starts them its own way.
  virtual bool initial_multipliers(double* lambda, double* z_lower, double* z_upper) const {
    return false;
  }

  virtual std::string failure_message() const { return {}; }
  /// An identifier of the structures (Jacobian, Hessian, residual Jacobian, stages): NLPs
  /// with the same nonzero id have the same ones, so that a backend may keep its analysis
  /// without comparing them (an MPC's cycles). 0, the default: unknown. ForwardingNlp says
  /// 0 too; a wrapper that keeps its inner NLP's structures may forward it.
  virtual std::uint64_t structure_id() const { return 0; }
  /// A fresh id for structure_id(), never handed out before in this process.
  static std::uint64_t new_structure_id();
  /// Names for diagnostics, e.g. "descent.state[3].v".
  virtual std::string variable_name(int i) const { return "x[" + std::to_string(i) + "]"; }
  virtual std::string constraint_name(int j) const { return "g[" + std::to_string(j) + "]"; }
};

/// An Nlp that hands every call to another one: derive from it and override only what a
/// wrapper changes (timing, a Hessian approximation, a test's faults).
class GALILEO_API ForwardingNlp : public Nlp {
 public:
  explicit ForwardingNlp(Nlp& inner) : inner_(inner) {}

  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  void bounds(double* xl, double* xu, double* gl, double* gu) const override {
    inner_.bounds(xl, xu, gl, gu);
  }
  void initial_point(double* x) const override { inner_.initial_point(x); }
  bool objective(const double* x, double* f) override { return inner_.objective(x, f); }
  bool gradient(const double* x, double* g) override { return inner_.gradient(x, g); }
  bool constraints(const double* x, double* g) override { return inner_.constraints(x, g); }
  int jacobian_nonzeros() const override { return inner_.jacobian_nonzeros(); }
  void jacobian_structure(int* r, int* c) const override { inner_.jacobian_structure(r, c); }
  bool jacobian(const double* x, double* v) override { return inner_.jacobian(x, v); }
  int hessian_nonzeros() const override { return inner_.hessian_nonzeros(); }
  void hessian_structure(int* r, int* c) const override { inner_.hessian_structure(r, c); }
  bool hessian(const double* x, double s, const double* l, double* v) override {
    return inner_.hessian(x, s, l, v);
  }
  int num_residuals() const override { return inner_.num_residuals(); }
  bool residuals(const double* x, double* r) override { return inner_.residuals(x, r); }
  int residual_jacobian_nonzeros() const override { return inner_.residual_jacobian_nonzeros(); }
  void residual_jacobian_structure(int* r, int* c) const override {
    inner_.residual_jacobian_structure(r, c);
  }
  bool residual_jacobian(const double* x, double* v) override {
    return inner_.residual_jacobian(x, v);
  }
  bool stage_structure(StageStructure* out, std::string* why_not) const override {
    return inner_.stage_structure(out, why_not);
  }
  bool initial_multipliers(double* lambda, double* z_lower, double* z_upper) const override {
    return inner_.initial_multipliers(lambda, z_lower, z_upper);
  }
  std::string failure_message() const override { return inner_.failure_message(); }
  std::string variable_name(int i) const override { return inner_.variable_name(i); }
  std::string constraint_name(int j) const override { return inner_.constraint_name(j); }

 protected:
  Nlp& inner() const { return inner_; }

 private:
  Nlp& inner_;
};

/// Wraps an Nlp and accumulates the wall time spent in its evaluations, so that a backend
/// can report time in our evaluations vs. time in the solver.
class GALILEO_API TimedNlp final : public ForwardingNlp {
 public:
  explicit TimedNlp(Nlp& inner) : ForwardingNlp(inner) {}
  std::uint64_t structure_id() const override { return inner().structure_id(); }
  double evaluation_seconds() const { return seconds_; }
  int evaluations() const { return count_; }

  bool objective(const double* x, double* f) override {
    return timed([&] { return ForwardingNlp::objective(x, f); });
  }
  bool gradient(const double* x, double* g) override {
    return timed([&] { return ForwardingNlp::gradient(x, g); });
  }
  bool constraints(const double* x, double* g) override {
    return timed([&] { return ForwardingNlp::constraints(x, g); });
  }
  bool jacobian(const double* x, double* v) override {
    return timed([&] { return ForwardingNlp::jacobian(x, v); });
  }
  bool hessian(const double* x, double s, const double* l, double* v) override {
    return timed([&] { return ForwardingNlp::hessian(x, s, l, v); });
  }
  bool residuals(const double* x, double* r) override {
    return timed([&] { return ForwardingNlp::residuals(x, r); });
  }
  bool residual_jacobian(const double* x, double* v) override {
    return timed([&] { return ForwardingNlp::residual_jacobian(x, v); });
  }

 private:
  template <class F>
  bool timed(const F& f) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = f();
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++count_;
    return ok;
  }
  double seconds_ = 0.0;
  int count_ = 0;
};

/// Largest violation of the bounds and constraints at x (0 when feasible), in the units of
/// the NLP. Returns NaN when the constraints cannot be evaluated.
GALILEO_API double max_constraint_violation(Nlp& nlp, const double* x);

}  // namespace galileo
