// Dynamics, costs, constraints and jump maps written as expressions in the problem file
// (docs/problem-file.md, "Expressions"). Each compiles its text once and runs it on the scalar
// type it is called with.
#include <algorithm>
#include <cmath>
#include <set>

#include "galileo/core/constants.hpp"
#include "galileo/core/dynamics.hpp"
#include "galileo/core/expression.hpp"
#include "galileo/core/plugin_registry.hpp"
#include "galileo/core/version.hpp"
#include "terms.hpp"

namespace galileo {
namespace {

// A term's names: states (and their positions x[i]), controls (u[i]), the time t and the
// problem's static parameters.
std::vector<std::string> phase_inputs(const std::vector<std::string>& states,
                                      const std::vector<std::string>& controls,
                                      const std::vector<std::string>& parameters) {
  std::vector<std::string> in = states;
  in.insert(in.end(), controls.begin(), controls.end());
  in.push_back("t");
  in.insert(in.end(), parameters.begin(), parameters.end());
  return in;
}

// Names followed by the parameters'.
std::vector<std::string> with_parameters(std::vector<std::string> in,
                                         const std::vector<std::string>& parameters) {
  in.insert(in.end(), parameters.begin(), parameters.end());
  return in;
}

void add_positions(ExpressionCompiler& c, const std::string& prefix, int first, int n) {
  for (int i = 0; i < n; ++i) c.alias(prefix + "[" + std::to_string(i) + "]", first + i);
}

std::vector<std::string> names_of(const TermContext& ctx, bool controls) {
  std::vector<std::string> n;
  if (ctx.dynamics != nullptr)
    n = controls ? ctx.dynamics->control_names() : ctx.dynamics->state_names();
  n.resize(controls ? ctx.nu : ctx.nx);
  return n;
}

// The program with the phase's inputs: states, controls and t.
ExpressionCompiler phase_compiler(const TermContext& ctx, const Config& params) {
  ExpressionCompiler c(phase_inputs(names_of(ctx, false), names_of(ctx, true), ctx.parameters));
  add_positions(c, "x", 0, ctx.nx);
  add_positions(c, "u", ctx.nx, ctx.nu);
  c.read_definitions(params);
  return c;
}

// `expression` (one text) or `expressions` (a list): the outputs, in order.
void read_outputs(ExpressionCompiler& c, const Config& params, const char* one, const char* many) {
  const Config* a = params.find(one);
  const Config* b = params.find(many);
  if ((a == nullptr) == (b == nullptr))
    params.fail(std::string("give either '") + one + "' (one expression) or '" + many +
                "' (a list)");
  if (a != nullptr) {
    c.output(*a);
    return;
  }
  if (!b->is_sequence() || b->size() == 0) b->fail("expected a non-empty list of expressions");
  for (std::size_t i = 0; i < b->size(); ++i) c.output((*b)[i]);
}

template <class T>
void load(T* w, int first, const T* v, int n) {
  for (int i = 0; i < n; ++i) w[first + i] = v[i];
}

// What a phase term reads behind its states: np parameters, then (when the caller passes it,
// TermContext::active_time) the time as the call's scalar.
struct Behind {
  int np = 0;
  bool active_time = false;
};

// Runs a phase term's program (inputs x, u, t, then the parameters, as phase_compiler lays
// them out) and returns its workspace, which holds the outputs.
template <class T>
const T* run_phase(const ExpressionProgram& program, int nx, int nu, Behind behind, double t,
                   const T* x, const T* u) {
  T* w = program.workspace<T>();
  load(w, 0, x, nx);
  load(w, nx, u, nu);
  w[nx + nu] = behind.active_time ? x[nx + behind.np] : T(t);
  load(w, nx + nu + 1, x + nx, behind.np);
  program.run(w);
  return w;
}

// The first n outputs of a run into out.
template <class T>
void copy_outputs(const ExpressionProgram& program, const T* w, int n, T* out) {
  for (int i = 0; i < n; ++i) out[i] = w[program.output_slot(i)];
}

// ---- Dynamics ------------------------------------------------------------------------------

class ExpressionModel {
 public:
  ExpressionModel(const Config& p, const DynamicsContext& ctx)
      : behind_{static_cast<int>(ctx.parameters.size()), ctx.active_time} {
    states_ = p.at("states").as_strings();
    if (const Config* c = p.find("controls")) controls_ = c->as_strings();
    check_names(p, ctx.parameters);
    nx_ = static_cast<int>(states_.size());
    nu_ = static_cast<int>(controls_.size());
    ExpressionCompiler c(phase_inputs(states_, controls_, ctx.parameters));
    add_positions(c, "x", 0, nx_);
    add_positions(c, "u", nx_, nu_);
    c.read_definitions(p);
    const Config& rates = p.at("rates");
    if (rates.is_map()) {
      for (const std::string& key : rates.keys())
        if (std::find(states_.begin(), states_.end(), key) == states_.end())
          rates.at(key).fail("'" + key + "' is not a state" + did_you_mean(key, states_));
      for (const std::string& s : states_) {
        if (!rates.has(s)) rates.fail("no rate for state '" + s + "'");
        c.output(rates.at(s));
      }
    } else if (rates.is_sequence() && rates.size() > 0) {
      for (std::size_t i = 0; i < rates.size(); ++i) c.output(rates[i]);
    } else {
      rates.fail("expected a map from state names to rates, or a list of the tangent rates");
    }
    program_ = c.finish();
    ndx_ = program_.num_outputs();
    if (rates.is_sequence() && ndx_ > nx_)
      rates.fail(std::to_string(ndx_) + " rates for " + std::to_string(nx_) +
                 " states: a manifold's tangent space is never larger than its coordinates");
  }

  int nx() const { return nx_; }
  int ndx() const { return ndx_; }
  int nu() const { return nu_; }
  std::vector<std::string> state_names() const { return states_; }
  std::vector<std::string> control_names() const { return controls_; }
  bool time_varying() const { return program_.uses(nx_ + nu_); }
  bool time_differentiable() const { return behind_.active_time; }

  template <class T>
  void operator()(double t, const T* x, const T* u, T* xi) const {
    copy_outputs(program_, run_phase(program_, nx_, nu_, behind_, t, x, u), ndx_, xi);
  }

 private:
  void check_names(const Config& p, const std::vector<std::string>& parameters) const {
    std::set<std::string> seen(parameters.begin(), parameters.end());
    for (const auto* list : {&states_, &controls_}) {
      for (const std::string& n : *list) {
        const Config& where = p.at(list == &states_ ? "states" : "controls");
        if (!ExpressionCompiler::usable_name(n) || n == "t")
          where.fail("'" + n +
                     "' cannot name a state or control (names are letters, digits, "
                     "'_' and inner dots, and not t, pi, e or a function)");
        if (std::find(parameters.begin(), parameters.end(), n) != parameters.end())
          where.fail("'" + n +
                     "' names a static parameter too: expressions could not tell them "
                     "apart");
        if (!seen.insert(n).second) where.fail("'" + n + "' is named twice");
      }
    }
    if (states_.empty()) p.at("states").fail("a model needs at least one state");
  }

  std::vector<std::string> states_, controls_;
  Behind behind_;
  int nx_ = 0, nu_ = 0, ndx_ = 0;
  ExpressionProgram program_;
};

// ---- Costs and constraints -----------------------------------------------------------------

class ExpressionRunningCost final : public RunningCostT<ExpressionRunningCost> {
 public:
  ExpressionRunningCost(const Config& p, const TermContext& ctx)
      : nx_(ctx.nx),
        nu_(ctx.nu),
        behind_{static_cast<int>(ctx.parameters.size()), ctx.active_time} {
    ExpressionCompiler c = phase_compiler(ctx, p);
    if (const Config* r = p.find("residuals")) {
      if (p.has("expression")) p.fail("give either 'expression' or 'residuals'");
      if (!r->is_sequence() || r->size() == 0) r->fail("expected a non-empty list of expressions");
      for (std::size_t i = 0; i < r->size(); ++i) c.output((*r)[i]);
      residuals_ = static_cast<int>(r->size());
    } else {
      c.output(p.at("expression"));
    }
    program_ = c.finish();
  }
  bool time_varying() const override { return program_.uses(nx_ + nu_); }
  bool time_differentiable() const override { return behind_.active_time; }
  int num_residuals() const override { return residuals_; }

  template <class T>
  T eval(double t, const T* x, const T* u) const {
    const T* w = run_phase(program_, nx_, nu_, behind_, t, x, u);
    if (residuals_ == 0) return w[program_.output_slot(0)];
    T s(0.0);
    for (int i = 0; i < residuals_; ++i)
      s += w[program_.output_slot(i)] * w[program_.output_slot(i)];
    return 0.5 * s;
  }
  void residuals(double t, const double* x, const double* u, double* r) const override {
    res(t, x, u, r);
  }
  void residuals(double t, const Jet1* x, const Jet1* u, Jet1* r) const override {
    res(t, x, u, r);
  }
  void residuals(double t, const Jet2* x, const Jet2* u, Jet2* r) const override {
    res(t, x, u, r);
  }
  void residuals(double t, const Taped* x, const Taped* u, Taped* r) const override {
    res(t, x, u, r);
  }

 private:
  template <class T>
  void res(double t, const T* x, const T* u, T* r) const {
    copy_outputs(program_, run_phase(program_, nx_, nu_, behind_, t, x, u), residuals_, r);
  }
  int nx_, nu_;
  Behind behind_;
  int residuals_ = 0;
  ExpressionProgram program_;
};

class ExpressionTerminalCost final : public TerminalCostT<ExpressionTerminalCost> {
 public:
  ExpressionTerminalCost(const Config& p, const TermContext& ctx)
      : nx_(ctx.nx), np_(static_cast<int>(ctx.parameters.size())) {
    std::vector<std::string> in = names_of(ctx, false);
    in.push_back("duration");
    ExpressionCompiler c(with_parameters(in, ctx.parameters));
    add_positions(c, "x", 0, nx_);
    c.read_definitions(p);
    c.output(p.at("expression"));
    program_ = c.finish();
  }
  template <class T>
  T eval(const T* x, const T& duration) const {
    T* w = program_.workspace<T>();
    load(w, 0, x, nx_);
    w[nx_] = duration;
    load(w, nx_ + 1, x + nx_, np_);
    program_.run(w);
    return w[program_.output_slot(0)];
  }

 private:
  int nx_, np_;
  ExpressionProgram program_;
};

// lower and upper: one bound for every row or one per row; at least one of them given.
void read_bounds(const Config& p, int rows, double fallback, std::vector<double>* lower,
                 std::vector<double>* upper) {
  const Config* lo = p.find("lower");
  const Config* up = p.find("upper");
  if (std::isnan(fallback) && lo == nullptr && up == nullptr)
    p.fail("give 'lower', 'upper' or both (null for an unbounded side)");
  const double d = std::isnan(fallback) ? 0.0 : fallback;
  *lower = lo ? lo->as_bounds(rows, -kInfinity)
              : std::vector<double>(rows, std::isnan(fallback) ? -kInfinity : d);
  *upper = up ? up->as_bounds(rows, kInfinity)
              : std::vector<double>(rows, std::isnan(fallback) ? kInfinity : d);
  for (int r = 0; r < rows; ++r)
    if ((*lower)[r] > (*upper)[r])
      p.fail("row " + std::to_string(r) + ": lower bound above upper bound");
}

class ExpressionPathConstraint final : public PathConstraintT<ExpressionPathConstraint> {
 public:
  ExpressionPathConstraint(const Config& p, const TermContext& ctx)
      : nx_(ctx.nx),
        nu_(ctx.nu),
        behind_{static_cast<int>(ctx.parameters.size()), ctx.active_time} {
    ExpressionCompiler c = phase_compiler(ctx, p);
    read_outputs(c, p, "expression", "expressions");
    program_ = c.finish();
    read_bounds(p, size(), kNaN, &lower_, &upper_);
  }
  int size() const override { return program_.num_outputs(); }
  std::vector<double> lower() const override { return lower_; }
  std::vector<double> upper() const override { return upper_; }
  bool time_varying() const override { return program_.uses(nx_ + nu_); }
  bool time_differentiable() const override { return behind_.active_time; }
  std::vector<std::string> row_names() const override {
    std::vector<std::string> out;
    for (int r = 0; r < size(); ++r) out.push_back(program_.text(r));
    return out;
  }
  template <class T>
  void eval(double t, const T* x, const T* u, T* out) const {
    copy_outputs(program_, run_phase(program_, nx_, nu_, behind_, t, x, u), size(), out);
  }

 private:
  int nx_, nu_;
  Behind behind_;
  ExpressionProgram program_;
  std::vector<double> lower_, upper_;
};

// Point k (from 1) of the list names its states p<k>.<state> and p<k>[i].
class ExpressionBoundaryConstraint final
    : public BoundaryConstraintT<ExpressionBoundaryConstraint> {
 public:
  ExpressionBoundaryConstraint(const Config& p, const std::vector<TermContext>& points) {
    std::vector<std::string> in;
    for (std::size_t k = 0; k < points.size(); ++k) {
      offsets_.push_back(static_cast<int>(in.size()));
      sizes_.push_back(points[k].nx);
      for (const std::string& s : names_of(points[k], false))
        in.push_back("p" + std::to_string(k + 1) + "." + s);
    }
    const std::vector<std::string> none;
    const std::vector<std::string>& parameters = points.empty() ? none : points[0].parameters;
    // Behind the points: the parameters, then each point's phase duration.
    behind_ = static_cast<int>(parameters.size() + points.size());
    behind_offset_ = static_cast<int>(in.size());
    in = with_parameters(in, parameters);
    for (std::size_t k = 0; k < points.size(); ++k)
      in.push_back("p" + std::to_string(k + 1) + ".duration");
    ExpressionCompiler c(in);
    for (std::size_t k = 0; k < points.size(); ++k)
      add_positions(c, "p" + std::to_string(k + 1), offsets_[k], sizes_[k]);
    c.read_definitions(p);
    read_outputs(c, p, "expression", "expressions");
    program_ = c.finish();
    read_bounds(p, size(), 0.0, &lower_, &upper_);
  }
  int size() const override { return program_.num_outputs(); }
  int num_points() const override { return static_cast<int>(sizes_.size()); }
  std::vector<double> lower() const override { return lower_; }
  std::vector<double> upper() const override { return upper_; }
  template <class T>
  void eval(const T* const* pts, T* out) const {
    T* w = program_.workspace<T>();
    for (std::size_t k = 0; k < sizes_.size(); ++k) load(w, offsets_[k], pts[k], sizes_[k]);
    load(w, behind_offset_, pts[sizes_.size()], behind_);
    program_.run(w);
    copy_outputs(program_, w, size(), out);
  }

 private:
  std::vector<int> offsets_, sizes_;
  int behind_ = 0, behind_offset_ = 0;
  ExpressionProgram program_;
  std::vector<double> lower_, upper_;
};

// `map`: the next phase's states, as a map keyed by its state names or a list of nx_out.
class ExpressionJump final : public JumpMapT<ExpressionJump> {
 public:
  ExpressionJump(const Config& p, const TermContext& from, const TermContext& to)
      : nx_in_(from.nx), nx_out_(to.nx), np_(static_cast<int>(from.parameters.size())) {
    ExpressionCompiler c(with_parameters(names_of(from, false), from.parameters));
    add_positions(c, "x", 0, nx_in_);
    c.read_definitions(p);
    const Config& m = p.at("map");
    const std::vector<std::string> out = names_of(to, false);
    if (m.is_map()) {
      for (const std::string& key : m.keys())
        if (std::find(out.begin(), out.end(), key) == out.end())
          m.at(key).fail("'" + key + "' is not a state of phase '" + to.phase_name + "'" +
                         did_you_mean(key, out));
      for (const std::string& s : out) {
        if (!m.has(s)) m.fail("no value for state '" + s + "' of phase '" + to.phase_name + "'");
        c.output(m.at(s));
      }
    } else if (m.is_sequence() && static_cast<int>(m.size()) == nx_out_) {
      for (std::size_t i = 0; i < m.size(); ++i) c.output(m[i]);
    } else {
      m.fail("expected a map from the next phase's state names to expressions, or a list of " +
             std::to_string(nx_out_));
    }
    program_ = c.finish();
  }
  int nx_in() const override { return nx_in_; }
  int nx_out() const override { return nx_out_; }
  template <class T>
  void eval(const T* x, T* y) const {
    T* w = program_.workspace<T>();
    load(w, 0, x, nx_in_);
    load(w, nx_in_, x + nx_in_, np_);
    program_.run(w);
    copy_outputs(program_, w, nx_out_, y);
  }

 private:
  int nx_in_, nx_out_, np_;
  ExpressionProgram program_;
};

}  // namespace

void register_expression_terms(PluginRegistrar& r) {
  const std::string v = GALILEO_VERSION;
  r.add_dynamics<ExpressionModel>("expression", v, "xi = rates(x, u, t), written as expressions");
  r.add_running_cost("expression", v, "L(x, u, t) as an expression (or 1/2 |residuals|^2)",
                     [](const Config& p, const TermContext& c) {
                       return std::make_shared<ExpressionRunningCost>(p, c);
                     });
  r.add_terminal_cost("expression", v, "Phi(x(tf), duration) as an expression",
                      [](const Config& p, const TermContext& c) {
                        return std::make_shared<ExpressionTerminalCost>(p, c);
                      });
  r.add_path_constraint("expression", v, "lower <= c(x, u, t) <= upper, as expressions",
                        [](const Config& p, const TermContext& c) {
                          return std::make_shared<ExpressionPathConstraint>(p, c);
                        });
  r.add_boundary_constraint("expression", v, "lower <= b(p1, ..., pK) <= upper, as expressions",
                            [](const Config& p, const std::vector<TermContext>& c) {
                              return std::make_shared<ExpressionBoundaryConstraint>(p, c);
                            });
  r.add_jump_map("expression", v, "x+ = S(x-), as expressions",
                 [](const Config& p, const TermContext& from, const TermContext& to) {
                   return std::make_shared<ExpressionJump>(p, from, to);
                 });
}

}  // namespace galileo
