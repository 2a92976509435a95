#include "galileo/core/problem_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>

#include "galileo/core/error.hpp"
#include "galileo/core/expression.hpp"
#include "galileo/core/memory.hpp"

namespace galileo {
namespace {

namespace fs = std::filesystem;

std::string resolve(const std::string& base_dir, const std::string& p) {
  const fs::path path(p);
  return path.is_absolute() || base_dir.empty() ? p : (fs::path(base_dir) / path).string();
}

// A plugin reference: "name" or {type: name, ...parameters}.
struct Spec {
  std::string type;
  Config params;
};

Spec read_spec(const Config& c) {
  if (c.is_scalar()) return {c.as_string(), Config::map(c.location())};
  if (!c.is_map()) c.fail("expected a name or a map with 'type', got " + c.kind_name());
  return {c.at("type").as_string(), c};
}

// A single spec or a list of them.
std::vector<Config> spec_list(const Config* c) {
  std::vector<Config> out;
  if (c == nullptr || c->is_null()) return out;
  if (c->is_sequence()) {
    for (std::size_t i = 0; i < c->size(); ++i) out.push_back((*c)[i]);
  } else {
    out.push_back(*c);
  }
  return out;
}

std::string term_name(const Spec& s) { return s.type + " at " + s.params.where(); }

void read_bounds(const Config* c, int n, std::vector<double>* lo, std::vector<double>* hi) {
  if (c == nullptr) return;
  if (!c->is_map()) c->fail("expected a map with 'lower' and/or 'upper'");
  if (const Config* l = c->find("lower")) *lo = l->as_bounds(n, -kInfinity);
  if (const Config* u = c->find("upper")) *hi = u->as_bounds(n, kInfinity);
  if (lo->empty() && !hi->empty()) lo->assign(n, -kInfinity);
  if (hi->empty() && !lo->empty()) hi->assign(n, kInfinity);
  for (int i = 0; i < static_cast<int>(lo->size()); ++i)
    if ((*lo)[i] > (*hi)[i])
      c->fail("lower bound " + std::to_string((*lo)[i]) + " exceeds upper bound " +
              std::to_string((*hi)[i]) + " at index " + std::to_string(i));
}

PhaseDuration read_duration(const Config* c) {
  PhaseDuration d;
  if (c == nullptr) return d;
  if (c->is_scalar()) {
    d.value = c->as_double();
    if (d.value <= 0) c->fail("a phase duration must be positive");
    return d;
  }
  if (!c->is_map())
    c->fail("duration must be a number (fixed) or a map {lower, upper, guess} (free)");
  d.free = true;
  d.lower = c->get("lower", 0.0);
  d.upper = c->find("upper") ? c->at("upper").as_bound(kInfinity) : kInfinity;
  if (d.lower < 0 || d.lower > d.upper) c->fail("duration bounds must satisfy 0 <= lower <= upper");
  const double mid = std::isfinite(d.upper) ? 0.5 * (d.lower + d.upper) : std::max(1.0, d.lower);
  d.value = c->get("guess", mid);
  if (d.value < d.lower || d.value > d.upper || d.value <= 0)
    c->fail("the duration guess must be positive and within [lower, upper]");
  return d;
}

// `parameters: {name: {lower, upper, guess}}`, in the file's order; guess defaults to the
// midpoint of finite bounds, else the finite bound, else 0.
void read_parameters(const Config* c, Problem& prob) {
  if (c == nullptr || c->is_null()) return;
  if (!c->is_map()) c->fail("parameters must be a map from names to {lower, upper, guess}");
  for (const std::string& name : c->keys()) {
    const Config& pc = c->at(name);
    if (!ExpressionCompiler::usable_name(name) || name == "t" || name == "duration")
      pc.fail("'" + name +
              "' cannot name a parameter (names are letters, digits, '_' and inner dots, and "
              "not t, duration, pi, e or a function)");
    StaticParameter sp;
    sp.name = name;
    if (pc.is_scalar()) {
      sp.lower = sp.upper = sp.guess = pc.as_double();
    } else {
      if (!pc.is_map()) pc.fail("a parameter is a map {lower, upper, guess} (or a number: fixed)");
      sp.lower = pc.find("lower") ? pc.at("lower").as_bound(-kInfinity) : -kInfinity;
      sp.upper = pc.find("upper") ? pc.at("upper").as_bound(kInfinity) : kInfinity;
      if (sp.lower > sp.upper) pc.fail("parameter bounds must satisfy lower <= upper");
      const bool lo = std::isfinite(sp.lower), hi = std::isfinite(sp.upper);
      const double dflt = lo && hi ? 0.5 * (sp.lower + sp.upper)
                          : lo     ? sp.lower
                          : hi     ? sp.upper
                                   : 0;
      sp.guess = pc.get("guess", dflt);
      if (!std::isfinite(sp.guess) || sp.guess < sp.lower || sp.guess > sp.upper)
        pc.fail("the parameter's guess must be finite and within [lower, upper]");
    }
    prob.parameters.push_back(sp);
  }
}

// Expressions name parameters, states and controls alike: a parameter may not take the name
// of a phase's state or control.
void check_parameter_names(const Config& root, const Problem& prob) {
  for (const StaticParameter& sp : prob.parameters)
    for (const Phase& ph : prob.phases)
      for (const auto& names : {ph.dynamics->state_names(), ph.dynamics->control_names()})
        if (std::find(names.begin(), names.end(), sp.name) != names.end())
          root.at("parameters")
              .at(sp.name)
              .fail("parameter '" + sp.name + "' has the name of a state or control of phase '" +
                    ph.name + "': expressions could not tell them apart");
}

// Rows of a guess: one vector (constant) or one per guess time.
std::vector<std::vector<double>> read_rows(const Config& c, int width, std::size_t count) {
  std::vector<std::vector<double>> rows;
  if (!c.is_sequence()) c.fail("expected a vector or a list of vectors");
  if (c.size() > 0 && c[0].is_sequence()) {
    if (c.size() != count)
      c.fail("expected " + std::to_string(count) + " rows (one per guess time), got " +
             std::to_string(c.size()));
    for (std::size_t i = 0; i < c.size(); ++i) rows.push_back(c[i].as_vector(width));
  } else {
    const std::vector<double> v = c.as_vector(width);
    rows.assign(count, v);
  }
  return rows;
}

void read_guess(const Config* c, Phase& ph) {
  if (c == nullptr) return;
  if (!c->is_map()) c->fail("guess must be a map with 'time', 'state', 'control'");
  const int nx = ph.dynamics->nx(), nu = ph.dynamics->nu();
  PhaseGuess& g = ph.guess;
  if (const Config* t = c->find("time"))
    g.s = t->as_vector();
  else
    g.s = {0.0, 1.0};
  for (std::size_t i = 0; i < g.s.size(); ++i)
    if (g.s[i] < 0 || g.s[i] > 1 || (i > 0 && g.s[i] <= g.s[i - 1]))
      c->at("time").fail("guess times are increasing fractions of the phase in [0, 1]");
  if (const Config* x = c->find("state")) g.x = read_rows(*x, nx, g.s.size());
  if (const Config* u = c->find("control")) g.u = read_rows(*u, nu, g.s.size());
}

// A phase by name, or by index when the text is a number.
int phase_index(const Config& c, const std::vector<Phase>& phases) {
  if (!c.is_scalar()) c.fail("expected a phase name or index");
  const std::string& text = c.as_string();
  std::vector<std::string> names;
  for (std::size_t p = 0; p < phases.size(); ++p) {
    if (phases[p].name == text) return static_cast<int>(p);
    names.push_back(phases[p].name);
  }
  const bool numeric = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
  if (!numeric) c.fail("no phase named '" + text + "'" + did_you_mean(text, names));
  const int idx = c.as_int();
  if (idx >= static_cast<int>(phases.size())) c.fail("phase index out of range");
  return idx;
}

EventPoint read_point(const Config& c, const std::vector<Phase>& phases) {
  EventPoint pt;
  pt.phase = phase_index(c.at("phase"), phases);
  const std::string at = c.at("at").as_string();
  if (at == "start")
    pt.side = EventSide::kStart;
  else if (at == "end")
    pt.side = EventSide::kEnd;
  else
    c.at("at").fail("expected 'start' or 'end', got '" + at + "'");
  return pt;
}

std::vector<std::string> parameter_names(const Problem& prob) {
  std::vector<std::string> names;
  for (const StaticParameter& sp : prob.parameters) names.push_back(sp.name);
  return names;
}

TermContext context_of(const Phase& ph, const Problem& prob) {
  TermContext ctx;
  ctx.parameters = parameter_names(prob);
  ctx.active_time = true;
  ctx.phase_name = ph.name;
  ctx.nx = ph.dynamics->nx();
  ctx.ndx = ph.dynamics->ndx();
  ctx.nu = ph.dynamics->nu();
  ctx.manifold = ph.manifold.get();
  ctx.dynamics = ph.dynamics.get();
  return ctx;
}

void read_fixed(const Config* c, int phase, EventSide side, bool tangent, const Phase& ph,
                Problem& prob) {
  if (c == nullptr || c->is_null()) return;
  FixedState f;
  f.name = ph.name + (side == EventSide::kStart ? ".initial_" : ".final_") +
           (tangent ? "tangent" : "state");
  f.point = {phase, side};
  f.tangent = tangent;
  f.value = c->as_optional_vector(tangent ? ph.dynamics->ndx() : ph.dynamics->nx());
  prob.fixed_states.push_back(f);
}

// A fixed state that no deviation from the phase's reference reaches (on s2 its antipode)
// fails at its key; the transcription checks again for problems built in code.
void check_reach(const Config& pc, const Phase& ph) {
  const int nx = ph.manifold->nx();
  for (const char* key : {"initial_state", "final_state"}) {
    const Config* c = pc.find(key);
    if (c == nullptr || c->is_null()) continue;
    std::vector<double> x = c->as_optional_vector(nx), d(ph.manifold->ndx());
    for (int a = 0; a < nx; ++a)
      if (std::isnan(x[a])) x[a] = ph.reference[a];
    ph.manifold->minus(x.data(), ph.reference.data(), d.data());
    for (double v : d)
      if (!std::isfinite(v))
        c->fail(std::string(key) + " is out of the reach of the phase's reference on " +
                ph.manifold->name() +
                ": its deviation (-) reference is not finite (on s2: the reference's "
                "antipode); set the phase's 'reference' nearer the motion");
  }
}

TangentOde read_tangent_ode(const Config& c) {
  const std::string v = c.as_string();
  if (v == "exact") return TangentOde::kExact;
  if (v == "first_order") return TangentOde::kFirstOrder;
  if (v == "normalized") return TangentOde::kNormalized;
  c.fail("tangent_ode must be exact, first_order or normalized, got '" + v + "'");
}

// A dynamics' default manifold, parsed once per text: an MPC loads a problem of several
// phases every cycle, and parsing the YAML was a sixth of loading it. Each caller gets a
// clone, whose reads mark its own nodes.
Config default_manifold(const std::string& text, const std::string& dynamics_type) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, std::string>, Config> parsed;
  const std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_pair(dynamics_type, text);
  auto it = parsed.find(key);
  if (it == parsed.end())
    it = parsed.emplace(key, Config::from_yaml_string(text, "default manifold of " + dynamics_type))
             .first;
  return it->second.clone();
}

// The plugin folders and libraries the file names, relative to its folder.
void load_plugins(const Config& root, PluginHost& host, const std::string& base_dir) {
  if (const Config* c = root.find("plugin_paths")) {
    // Prepended last first: searched in the order listed.
    const std::vector<std::string> dirs = c->as_strings();
    for (auto d = dirs.rbegin(); d != dirs.rend(); ++d)
      host.prepend_search_path(resolve(base_dir, *d));
  }
  if (const Config* c = root.find("plugins")) {
    const std::vector<std::string> files = c->as_strings();
    for (std::size_t i = 0; i < files.size(); ++i) {
      try {
        host.load_library(resolve(base_dir, files[i]));
      } catch (const Error& e) {
        (c->is_sequence() ? (*c)[i] : *c).fail(e.what());
      }
    }
  }
}

// What a top-level and a phase's mesh_refinement share, over the defaults in *o.
void read_refinement_keys(const Config& m, PhaseMeshRefinement* o) {
  o->tolerance = m.get("tolerance", o->tolerance);
  if (!(o->tolerance > 0)) m.at("tolerance").fail("tolerance must be positive");
  o->max_degree = m.get("max_degree", o->max_degree);
  if (o->max_degree < 1 || o->max_degree > 40)
    m.at("max_degree").fail("max_degree must be in [1, 40]");
}

void read_mesh_refinement(const Config& root, ProblemFile& pf) {
  const Config* m = root.find("mesh_refinement");
  if (m == nullptr) return;
  if (!m->is_map()) m->fail("mesh_refinement is a map {tolerance, max_passes, max_degree}");
  MeshRefinementOptions o;
  read_refinement_keys(*m, &o);
  o.max_passes = m->get("max_passes", o.max_passes);
  if (o.max_passes < 1 || o.max_passes > 50)
    m->at("max_passes").fail("max_passes must be in [1, 50]");
  pf.mesh_refinement = o;
}

// phases[i].mesh_refinement: that phase's own tolerance and degrees (refinement on, with the
// top level's other settings or the defaults).
void read_phase_mesh_refinement(const Config& phases, ProblemFile& pf) {
  for (std::size_t p = 0; p < phases.size(); ++p) {
    const Config* m = phases[p].find("mesh_refinement");
    if (m == nullptr) continue;
    if (!m->is_map()) m->fail("a phase's mesh_refinement is a map {tolerance, max_degree}");
    if (m->has("max_passes"))
      m->at("max_passes").fail("max_passes is the whole refinement's: set it at the top level");
    if (!pf.mesh_refinement) pf.mesh_refinement = MeshRefinementOptions();
    MeshRefinementOptions& o = *pf.mesh_refinement;
    PhaseMeshRefinement own = o.for_phase(p);
    read_refinement_keys(*m, &own);
    o.phases.resize(phases.size());
    o.phases[p] = own;
  }
}

// solver.scaling: auto, none, or {variables, constraints: auto | none, objective: auto |
// none | a factor}.
ScalingOptions read_scaling(const Config& c) {
  auto is = [](const Config& v, const char* word) {
    return v.is_scalar() && v.as_string() == word;
  };
  ScalingOptions o;
  if (is(c, "auto")) {
    o.variables = o.constraints = o.objective = true;
    return o;
  }
  if (is(c, "none")) return o;
  if (!c.is_map()) c.fail("scaling is auto, none or a map {variables, constraints, objective}");
  auto on = [&](const char* key) {
    const Config* v = c.find(key);
    if (v == nullptr || is(*v, "none")) return false;
    if (is(*v, "auto")) return true;
    v->fail(std::string(key) + " is auto or none");
  };
  o.variables = on("variables");
  o.constraints = on("constraints");
  if (const Config* f = c.find("objective")) {
    if (is(*f, "auto")) {
      o.objective = true;
    } else if (!is(*f, "none")) {
      o.objective = true;
      o.objective_factor = f->as_double();
      if (!(o.objective_factor > 0)) f->fail("objective is auto, none or a positive factor");
    }
  }
  return o;
}

// backend, solver, backend_options and output.
void read_solver(const Config& root, ProblemFile& pf) {
  if (const Config* b = root.find("backend")) {
    const Spec s = read_spec(*b);
    pf.backend = s.type;
    pf.backend_params = s.params;
    s.params.mark_used();  // the backend checks its parameters when it is made
  }
  if (const Config* s = root.find("solver")) {
    SolverOptions& o = pf.solver;
    o.max_iterations = s->get("max_iterations", o.max_iterations);
    o.tolerance = s->get("tolerance", o.tolerance);
    o.constraint_tolerance = s->get("constraint_tolerance", o.constraint_tolerance);
    if (const Config* t = s->find("time_limit")) o.time_limit_s = t->as_bound(kInfinity);
    if (const Config* h = s->find("hessian")) {
      try {
        o.hessian = hessian_strategy_from_string(h->as_string());
      } catch (const Error& e) {
        h->fail(e.what());
      }
    }
    if (const Config* d = s->find("derivatives")) {
      try {
        o.derivatives = derivative_strategy_from_string(d->as_string());
      } catch (const Error& e) {
        d->fail(e.what());
      }
    }
    if (const Config* sc = s->find("scaling")) o.scaling = read_scaling(*sc);
    std::string why;
    if (!o.is_valid(&why)) s->fail(why);
  }
  if (const Config* b = root.find("backend_options")) {
    if (!b->is_map() && !b->is_null()) b->fail("backend_options must be a map of option: value");
    // The backend validates these itself (an unknown option is its error to report).
    b->mark_used();
    if (b->is_map()) pf.solver.backend_options = *b;
  }
  if (const Config* o = root.find("output")) {
    pf.dense_samples = o->get("dense_samples", pf.dense_samples);
    if (pf.dense_samples < 1) o->at("dense_samples").fail("must be at least 1");
  }
}

// Pass 1: dynamics and manifolds (jump maps need both neighbours). Phases given the same
// dynamics node (a schedule writes one spec into every phase: an MPC's, every cycle)
// share the objects made for the first of them, unless a phase names its own manifold.
void make_phase_models(const Config& phases, PluginHost& host, const ProblemFile* reuse,
                       ProblemFile& pf) {
  Problem& prob = pf.problem;
  std::vector<const Config*> made_from;  // per phase: its dynamics node, if it may be shared
  for (std::size_t p = 0; p < phases.size(); ++p) {
    const Config& pc = phases[p];
    if (!pc.is_map()) pc.fail("a phase must be a map, got " + pc.kind_name());
    Phase ph;
    ph.name = pc.get("name", "phase" + std::to_string(p));
    for (const auto& other : prob.phases)
      if (other.name == ph.name) pc.at("name").fail("duplicate phase name '" + ph.name + "'");
    const Config& dyn_node = pc.at("dynamics");
    const bool own_manifold = pc.has("manifold");
    made_from.push_back(own_manifold ? nullptr : &dyn_node);
    const Phase* share = nullptr;
    if (!own_manifold) {
      const auto earlier = made_from.end() - 1;
      const auto same = std::find_if(made_from.begin(), earlier, [&](const Config* c) {
        return c != nullptr && c->same_node(dyn_node);
      });
      if (same != earlier) {
        share = &prob.phases[same - made_from.begin()];
        pf.dynamics_specs.push_back(pf.dynamics_specs[same - made_from.begin()]);
      } else if (reuse != nullptr && parameter_names(reuse->problem) == parameter_names(prob)) {
        const auto& specs = reuse->dynamics_specs;
        for (std::size_t q = 0;
             q < specs.size() && q < reuse->problem.phases.size() && share == nullptr; ++q)
          if (!specs[q].is_null() && specs[q].same_content(dyn_node)) {
            share = &reuse->problem.phases[q];
            pf.dynamics_specs.push_back(specs[q]);
            dyn_node.mark_used();  // read when its objects were made
          }
      }
    }
    if (share != nullptr) {
      ph.dynamics_name = share->dynamics_name;
      ph.dynamics = share->dynamics;
      ph.manifold = share->manifold;
      prob.phases.push_back(std::move(ph));
      continue;
    }
    pf.dynamics_specs.push_back(own_manifold ? Config() : dyn_node.clone());
    const Spec dyn = read_spec(dyn_node);
    ph.dynamics_name = dyn.type;
    ph.dynamics = host.make_dynamics(dyn.type, dyn.params, {parameter_names(prob), true});
    const ManifoldContext mctx{ph.dynamics->nx(), ph.dynamics->ndx()};
    if (const Config* m = pc.find("manifold")) {
      ph.manifold = host.make_manifold(*m, mctx);
    } else {
      const Config dflt = default_manifold(ph.dynamics->default_manifold(), dyn.type);
      ph.manifold = host.make_manifold(dflt, mctx);
    }
    if (ph.manifold->nx() != ph.dynamics->nx() || ph.manifold->ndx() != ph.dynamics->ndx())
      pc.fail("manifold " + ph.manifold->name() + " (nx " + std::to_string(ph.manifold->nx()) +
              ", ndx " + std::to_string(ph.manifold->ndx()) + ") does not fit dynamics '" +
              dyn.type + "' (nx " + std::to_string(ph.dynamics->nx()) + ", ndx " +
              std::to_string(ph.dynamics->ndx()) + ")");
    prob.phases.push_back(std::move(ph));
  }
}

// The terms of phase p, made through the host.
void make_phase_terms(const Config& pc, std::size_t p, PluginHost& host, Problem& prob) {
  Phase& ph = prob.phases[p];
  const TermContext ctx = context_of(ph, prob);
  for (const Config& c : spec_list(pc.find("running_cost"))) {
    const Spec s = read_spec(c);
    ph.running_costs.push_back({term_name(s), host.make_running_cost(s.type, s.params, ctx)});
  }
  for (const Config& c : spec_list(pc.find("terminal_cost"))) {
    const Spec s = read_spec(c);
    ph.terminal_costs.push_back({term_name(s), host.make_terminal_cost(s.type, s.params, ctx)});
  }
  for (const Config& c : spec_list(pc.find("path_constraints"))) {
    const Spec s = read_spec(c);
    PathConstraintEntry e;
    e.name = term_name(s);
    e.include_start = s.params.get("at_start", false);
    e.term = host.make_path_constraint(s.type, s.params, ctx);
    ph.path_constraints.push_back(std::move(e));
  }
  // Any path constraint's type; its bounds bound the integrals.
  for (const Config& c : spec_list(pc.find("integral_constraints"))) {
    const Spec s = read_spec(c);
    ph.integral_constraints.push_back(
        {term_name(s), host.make_path_constraint(s.type, s.params, ctx)});
  }
  if (const Config* j = pc.find("jump")) {
    if (p + 1 == prob.phases.size()) j->fail("the last phase has no next phase to jump to");
    const Spec s = read_spec(*j);
    ph.jump = host.make_jump_map(s.type, s.params, ctx, context_of(prob.phases[p + 1], prob));
  }
}

// Pass 2 for phase p: discretization, duration, bounds, fixed states, formulation.
void read_phase(const Config& pc, std::size_t p, TangentOde default_ode, Problem& prob) {
  Phase& ph = prob.phases[p];
  const int nx = ph.dynamics->nx(), nu = ph.dynamics->nu();
  ph.segments = pc.get("segments", ph.segments);
  if (ph.segments < 1) pc.at("segments").fail("segments must be at least 1");
  ph.state_degree = pc.get("degree", ph.state_degree);
  if (ph.state_degree < 1 || ph.state_degree > 40)
    pc.at("degree").fail("degree must be in [1, 40]");
  ph.control_degree = pc.get("control_degree", ph.state_degree);
  if (ph.control_degree < 1 || ph.control_degree > ph.state_degree)
    pc.at("control_degree").fail("control_degree must be in [1, degree]");
  if (const Config* f = pc.find("segment_fractions")) {
    ph.segment_fractions = f->as_vector(ph.segments);
    for (double v : ph.segment_fractions)
      if (v <= 0) f->fail("segment fractions must be positive");
  }
  ph.duration = read_duration(pc.find("duration"));
  read_bounds(pc.find("state_bounds"), nx, &ph.state_lower, &ph.state_upper);
  read_bounds(pc.find("control_bounds"), nu, &ph.control_lower, &ph.control_upper);
  const int pi = static_cast<int>(p);
  read_fixed(pc.find("initial_state"), pi, EventSide::kStart, false, ph, prob);
  read_fixed(pc.find("final_state"), pi, EventSide::kEnd, false, ph, prob);
  read_fixed(pc.find("initial_tangent"), pi, EventSide::kStart, true, ph, prob);
  read_fixed(pc.find("final_tangent"), pi, EventSide::kEnd, true, ph, prob);
  ph.tangent_ode = default_ode;
  if (const Config* t = pc.find("tangent_ode")) ph.tangent_ode = read_tangent_ode(*t);
  if (const Config* r = pc.find("reference")) {
    ph.reference = r->as_vector(nx);
    check_reach(pc, ph);
  }
}

// The boundary constraints, the file's and a schedule's.
void read_boundary(const Config& root, const Config& generated, PluginHost& host, Problem& prob) {
  std::vector<Config> boundary = spec_list(root.find("boundary"));
  if (generated.is_map())
    for (const Config& c : spec_list(generated.find("boundary"))) boundary.push_back(c);
  for (const Config& c : boundary) {
    const Spec s = read_spec(c);
    BoundaryEntry e;
    e.name = term_name(s);
    const Config& pts = s.params.at("points");
    if (!pts.is_sequence()) pts.fail("points must be a list of {phase, at}");
    if (pts.size() == 0)
      pts.fail(
          "a boundary constraint has no event points: give at least one (one on "
          "parameters alone may name any phase's start)");
    std::vector<TermContext> ctxs;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      e.points.push_back(read_point(pts[i], prob.phases));
      ctxs.push_back(context_of(prob.phases[e.points.back().phase], prob));
    }
    e.term = host.make_boundary_constraint(s.type, s.params, ctxs);
    prob.boundary.push_back(std::move(e));
  }
}

// The transcription's estimated memory, per collocation point its blocks' variable map and
// first and second derivatives (estimated 28 kB a point for the brachistochrone at degree 8,
// 70 kB measured with Ipopt's; 0.8 MB and 0.4 MB for a Go1 trot), and the dense trajectory's
// (a double and its CSV text per entry), against what the process may use: refused before
// anything is allocated, at the key that makes it large.
void check_size(const Config& phases, const Config& root, const ProblemFile& pf) {
  const double limit = memory_limit_bytes();
  double total = 0, largest = -1, points = 0, dense = 0;
  std::size_t worst = 0;
  for (std::size_t p = 0; p < pf.problem.phases.size(); ++p) {
    const Phase& ph = pf.problem.phases[p];
    const double nv = ph.manifold->ndx(), nu = ph.dynamics->nu(), d = ph.state_degree;
    const double du = ph.effective_control_degree(), n = static_cast<double>(ph.segments) * d;
    const double nz = (d + 1) * nv + (du + 1) * nu + 1, nout = nv + 1 + nu;
    const double bytes = n * (8 * nz * (2 * nz + 3 * nout) + 2048);
    total += bytes;
    points += n;
    if (bytes > largest) largest = bytes, worst = p;
    dense += (static_cast<double>(ph.segments) * pf.dense_samples + 1) *
             (ph.dynamics->nx() + nu + 2) * (8 + 25);
  }
  const std::string room = "more than the " + format_bytes(limit) +
                           " this process may use (the machine's memory or its cgroup's limit; "
                           "GALILEO_MEMORY_LIMIT_GB sets it)";
  if (total > limit) {
    const Config& at = phases[worst].has("segments") ? phases[worst].at("segments") : phases[worst];
    char what[200];
    std::snprintf(what, sizeof what,
                  "the problem would have %.0f collocation points (segments x degree over its "
                  "phases), an estimated %s of memory (%s a point), ",
                  points, format_bytes(total).c_str(), format_bytes(total / points).c_str());
    at.fail(what + room + "; use fewer segments or a lower degree");
  }
  if (dense > limit) {
    const Config* output = root.find("output");
    const Config& at = output != nullptr && output->has("dense_samples")
                           ? output->at("dense_samples")
                           : (output != nullptr ? *output : root);
    at.fail("the dense trajectory (dense_samples per segment) would take an estimated " +
            format_bytes(dense) + ", " + room);
  }
}

}  // namespace

ProblemFile load_problem(const Config& root, PluginHost& host, const std::string& base_dir,
                         const ProblemFile* reuse) {
  if (!root.is_map()) root.fail("a problem file must be a map of keys, got " + root.kind_name());
  ProblemFile pf;
  pf.path = root.location().file;
  Problem& prob = pf.problem;
  load_plugins(root, host, base_dir);
  prob.name = root.get("name", fs::path(pf.path).stem().string());
  prob.start_time = root.get("start_time", 0.0);
  read_solver(root, pf);
  read_mesh_refinement(root, pf);

  // A schedule plugin may write the phases (and boundary constraints) for the user.
  Config generated;
  if (const Config* sc = root.find("schedule")) {
    if (root.has("phases")) sc->fail("give either 'schedule' or 'phases', not both");
    const Spec s = read_spec(*sc);
    if (reuse != nullptr && reuse->schedule_type == s.type) pf.schedule = reuse->schedule;
    generated = host.run_schedule(s.type, s.params, &pf.schedule);
    pf.schedule_type = s.type;
  }
  read_parameters(root.find("parameters"), prob);
  const Config& source = generated.is_map() ? generated : root;
  const Config& phases = source.at("phases");
  if (!phases.is_sequence() || phases.size() == 0)
    phases.fail("'phases' must be a non-empty list of phases");
  make_phase_models(phases, host, reuse, pf);
  check_parameter_names(root, prob);

  TangentOde default_ode = TangentOde::kExact;
  if (const Config* t = root.find("tangent_ode")) default_ode = read_tangent_ode(*t);
  for (std::size_t p = 0; p < phases.size(); ++p) {
    read_phase(phases[p], p, default_ode, prob);
    make_phase_terms(phases[p], p, host, prob);
    read_guess(phases[p].find("guess"), prob.phases[p]);
  }
  check_size(phases, root, pf);
  read_phase_mesh_refinement(phases, pf);
  read_boundary(root, generated, host, prob);
  if (const Config* g = root.find("guess")) {
    if (!g->is_map()) g->fail("the top-level guess is a map {from: FOLDER}");
    fs::path from = g->at("from").as_string();
    if (from.is_relative()) from = fs::path(base_dir) / from;
    try {
      guess_from_run(prob, from.string());
    } catch (const Error& e) {
      g->at("from").fail(e.what());
    }
  }

  root.check_all_used();
  if (generated.is_map()) generated.check_all_used();
  prob.validate();
  return pf;
}

ProblemFile load_problem_file(const std::string& path, PluginHost& host) {
  return load_problem_file(path, host, std::vector<std::string>{});
}

}  // namespace galileo
