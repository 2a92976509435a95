#include "galileo/core/problem.hpp"

#include <cmath>
#include <set>

#include "galileo/core/error.hpp"

namespace galileo {
namespace {

std::string phase_label(const Phase& ph, std::size_t p) {
  return "phase '" + (ph.name.empty() ? std::to_string(p) : ph.name) + "'";
}

void check_bounds(const std::string& what, const std::vector<double>& lo,
                  const std::vector<double>& hi, int n) {
  if (!lo.empty() && static_cast<int>(lo.size()) != n)
    throw Error(what + ": lower bounds have " + std::to_string(lo.size()) + " entries, expected " +
                std::to_string(n));
  if (!hi.empty() && static_cast<int>(hi.size()) != n)
    throw Error(what + ": upper bounds have " + std::to_string(hi.size()) + " entries, expected " +
                std::to_string(n));
  for (std::size_t i = 0; i < lo.size() && i < hi.size(); ++i) {
    if (std::isnan(lo[i]) || std::isnan(hi[i]))
      throw Error(what + ": bound " + std::to_string(i) + " is NaN");
    if (lo[i] > hi[i])
      throw Error(what + ": lower bound " + std::to_string(lo[i]) + " > upper bound " +
                  std::to_string(hi[i]) + " at index " + std::to_string(i));
  }
}

// A constraint term's bounds (path, integral or boundary): one per row, ordered.
template <class Term>
void check_term_bounds(const std::string& what, const Term& term) {
  const int n = term.size();
  if (static_cast<int>(term.lower().size()) != n || static_cast<int>(term.upper().size()) != n)
    throw Error(what + " has bounds of the wrong size");
  check_bounds(what, term.lower(), term.upper(), n);
}

// The name of a time-varying model or term of the phase that does not differentiate through
// t (time_differentiable()); empty if none.
std::string time_bound_term(const Phase& ph) {
  auto bound = [](const auto& t) { return t.time_varying() && !t.time_differentiable(); };
  if (ph.dynamics && bound(*ph.dynamics)) return "dynamics '" + ph.dynamics_name + "'";
  for (const auto& c : ph.running_costs)
    if (bound(*c.term)) return "running cost '" + c.name + "'";
  for (const auto& c : ph.path_constraints)
    if (bound(*c.term)) return "path constraint '" + c.name + "'";
  for (const auto& c : ph.integral_constraints)
    if (bound(*c.term)) return "integral constraint '" + c.name + "'";
  return "";
}

}  // namespace

void Problem::validate() const {
  if (phases.empty()) throw Error("the problem has no phases");
  if (!std::isfinite(start_time)) throw Error("start_time must be finite");
  std::set<std::string> names;
  for (const StaticParameter& sp : parameters) {
    const std::string label = "parameter '" + sp.name + "'";
    if (sp.name.empty()) throw Error("a parameter has no name");
    if (!names.insert(sp.name).second) throw Error(label + " is declared twice");
    if (std::isnan(sp.lower) || std::isnan(sp.upper) || sp.lower > sp.upper)
      throw Error(label + ": bounds must satisfy lower <= upper");
    if (!std::isfinite(sp.guess) || sp.guess < sp.lower || sp.guess > sp.upper)
      throw Error(label + ": guess " + std::to_string(sp.guess) +
                  " must be finite and within its bounds [" + std::to_string(sp.lower) + ", " +
                  std::to_string(sp.upper) + "]");
  }
  bool free_so_far = false;
  for (std::size_t p = 0; p < phases.size(); ++p) {
    const Phase& ph = phases[p];
    const std::string label = phase_label(ph, p);
    if (!ph.dynamics) throw Error(label + ": no dynamics");
    if (!ph.manifold) throw Error(label + ": no state manifold");
    const int nx = ph.dynamics->nx(), ndx = ph.dynamics->ndx(), nu = ph.dynamics->nu();
    if (nx <= 0 || ndx <= 0 || nu < 0)
      throw Error(label + ": dynamics has invalid dimensions nx=" + std::to_string(nx) +
                  " ndx=" + std::to_string(ndx) + " nu=" + std::to_string(nu));
    if (ph.manifold->nx() != nx || ph.manifold->ndx() != ndx)
      throw Error(label + ": manifold " + ph.manifold->name() +
                  " has nx=" + std::to_string(ph.manifold->nx()) +
                  ", ndx=" + std::to_string(ph.manifold->ndx()) + " but the dynamics expects nx=" +
                  std::to_string(nx) + ", ndx=" + std::to_string(ndx));
    if (ph.segments < 1)
      throw Error(label + ": segments must be at least 1, got " + std::to_string(ph.segments));
    if (ph.state_degree < 1 || ph.state_degree > 40)
      throw Error(label + ": state degree must be in [1, 40], got " +
                  std::to_string(ph.state_degree));
    if (ph.control_degree < 0 || ph.control_degree > ph.state_degree)
      throw Error(label + ": control degree must be in [1, state degree " +
                  std::to_string(ph.state_degree) + "], got " + std::to_string(ph.control_degree));
    if (!ph.segment_fractions.empty()) {
      if (static_cast<int>(ph.segment_fractions.size()) != ph.segments)
        throw Error(label + ": segment_fractions has " +
                    std::to_string(ph.segment_fractions.size()) + " entries for " +
                    std::to_string(ph.segments) + " segments");
      for (double f : ph.segment_fractions)
        if (!(f > 0) || !std::isfinite(f))
          throw Error(label + ": segment fractions must be positive and finite");
    }
    const PhaseDuration& T = ph.duration;
    if (!std::isfinite(T.value) || T.value <= 0)
      throw Error(label + ": duration must be positive and finite, got " + std::to_string(T.value));
    if (T.free) {
      if (std::isnan(T.lower) || std::isnan(T.upper) || T.lower < 0 || T.lower > T.upper)
        throw Error(label + ": duration bounds must satisfy 0 <= lower <= upper");
      if (T.value < T.lower || T.value > T.upper)
        throw Error(label + ": duration guess " + std::to_string(T.value) +
                    " is outside its bounds [" + std::to_string(T.lower) + ", " +
                    std::to_string(T.upper) + "]");
      free_so_far = true;
    }
    if (free_so_far) {
      const std::string term = time_bound_term(ph);
      if (!term.empty())
        throw Error(label + ": " + term +
                    " is time-varying but not differentiable in t (it does not read t from "
                    "its state buffer: time_differentiable()), so this and all earlier phases "
                    "need fixed durations");
    }
    check_bounds(label + " state bounds", ph.state_lower, ph.state_upper, nx);
    check_bounds(label + " control bounds", ph.control_lower, ph.control_upper, nu);
    // Bounds on coordinates that are not Euclidean have no meaning on the manifold.
    std::set<int> euclidean;
    for (int i = 0; i < ndx; ++i)
      if (ph.manifold->euclidean_coordinate(i) >= 0)
        euclidean.insert(ph.manifold->euclidean_coordinate(i));
    for (int k = 0; k < nx; ++k) {
      const bool bounded = (!ph.state_lower.empty() && std::isfinite(ph.state_lower[k])) ||
                           (!ph.state_upper.empty() && std::isfinite(ph.state_upper[k]));
      if (bounded && !euclidean.count(k))
        throw Error(label + ": state coordinate " + std::to_string(k) + " is not Euclidean on " +
                    ph.manifold->name() + " and cannot be bounded");
    }
    for (const auto& pc : ph.path_constraints)
      check_term_bounds(label + ": path constraint '" + pc.name + "'", *pc.term);
    for (const auto& ic : ph.integral_constraints)
      check_term_bounds(label + ": integral constraint '" + ic.name + "'", *ic.term);
    if (p + 1 < phases.size()) {
      const Phase& next = phases[p + 1];
      if (ph.jump) {
        if (ph.jump->nx_in() != nx || (next.dynamics && ph.jump->nx_out() != next.dynamics->nx()))
          throw Error(label + ": jump map sizes (" + std::to_string(ph.jump->nx_in()) + " -> " +
                      std::to_string(ph.jump->nx_out()) + ") do not match the phases");
      } else if (next.dynamics && (next.dynamics->nx() != nx || next.dynamics->ndx() != ndx)) {
        throw Error(label + ": the next phase has a different state size; give a jump map");
      }
    } else if (ph.jump) {
      throw Error(label + ": the last phase cannot have a jump map");
    }
    const PhaseGuess& g = ph.guess;
    if (!g.x.empty() && g.x.size() != g.s.size())
      throw Error(label + ": guess has " + std::to_string(g.s.size()) + " times but " +
                  std::to_string(g.x.size()) + " states");
    if (!g.u.empty() && g.u.size() != g.s.size())
      throw Error(label + ": guess has " + std::to_string(g.s.size()) + " times but " +
                  std::to_string(g.u.size()) + " controls");
    for (std::size_t i = 0; i < g.s.size(); ++i) {
      if (!(g.s[i] >= 0 && g.s[i] <= 1) || (i > 0 && g.s[i] <= g.s[i - 1]))
        throw Error(label + ": guess times must increase within [0, 1] (fractions of the phase)");
    }
    for (const auto& x : g.x)
      if (static_cast<int>(x.size()) != nx)
        throw Error(label + ": guess state has " + std::to_string(x.size()) +
                    " entries, expected " + std::to_string(nx));
    for (const auto& u : g.u)
      if (static_cast<int>(u.size()) != nu)
        throw Error(label + ": guess control has " + std::to_string(u.size()) +
                    " entries, expected " + std::to_string(nu));
    if (!ph.reference.empty() && static_cast<int>(ph.reference.size()) != nx)
      throw Error(label + ": reference state has " + std::to_string(ph.reference.size()) +
                  " entries, expected " + std::to_string(nx));
  }
  for (const auto& f : fixed_states) {
    if (f.point.phase < 0 || f.point.phase >= static_cast<int>(phases.size()))
      throw Error("fixed state '" + f.name + "': no phase " + std::to_string(f.point.phase));
    const Dynamics& dyn = *phases[f.point.phase].dynamics;
    const int n = f.tangent ? dyn.ndx() : dyn.nx();
    if (static_cast<int>(f.value.size()) != n)
      throw Error("fixed state '" + f.name + "' has " + std::to_string(f.value.size()) +
                  " entries, expected " + std::to_string(n));
  }
  for (const auto& b : boundary) {
    if (!b.term) throw Error("boundary constraint '" + b.name + "' has no term");
    if (static_cast<int>(b.points.size()) != b.term->num_points())
      throw Error("boundary constraint '" + b.name + "' needs " +
                  std::to_string(b.term->num_points()) + " event points, got " +
                  std::to_string(b.points.size()));
    if (b.points.empty())
      throw Error("boundary constraint '" + b.name +
                  "' has no event points: give at least one (a constraint on parameters alone "
                  "may name any phase's start)");
    for (const auto& pt : b.points)
      if (pt.phase < 0 || pt.phase >= static_cast<int>(phases.size()))
        throw Error("boundary constraint '" + b.name + "': no phase " + std::to_string(pt.phase));
    check_term_bounds("boundary constraint '" + b.name + "'", *b.term);
  }
}

}  // namespace galileo
