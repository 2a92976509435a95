#include <algorithm>

#include "impl.hpp"
#include "galileo/core/constants.hpp"

namespace galileo {

namespace {

// The end of a message for a point whose deviation from the phase's reference is not finite.
std::string unreachable(const Manifold& man) {
  return " is out of the reach of the phase's reference on " + man.name() +
         ": its deviation (-) reference is not finite (on s2: the reference's antipode); "
         "set the phase's 'reference' nearer the motion";
}

}  // namespace

void LgrTranscription::Impl::phase_values(PhaseData& pd) {
  const Phase& ph = *pd.ph;
  pd.label = "phase '" + (ph.name.empty() ? std::to_string(&pd - P.data()) : ph.name) + "'";
  pd.frac = ph.segment_fractions.empty() ? std::vector<double>(pd.N, 1.0) : ph.segment_fractions;
  double total = 0;
  for (double f : pd.frac) total += f;
  pd.cum.assign(pd.N, 0.0);
  double acc = 0;
  for (int k = 0; k < pd.N; ++k) {
    pd.frac[k] /= total;
    pd.cum[k] = acc;
    acc += pd.frac[k];
  }
  pd.T_fixed = ph.duration.value;
  if (pd.data_of != ph.dynamics.get()) {
    pd.data = ph.dynamics->create_data();
    pd.data_of = ph.dynamics.get();
  }
  build_guess(pd);
}

void LgrTranscription::Impl::variable_values() {
  xl.assign(n, -kInfinity);
  xu.assign(n, kInfinity);
  x_init.assign(n, 0.0);
  double fixed = problem.start_time;
  for (PhaseData& pd : P) {
    pd.fixed_before = fixed;
    if (pd.T_index < 0) fixed += pd.T_fixed;
  }
  for (PhaseData& pd : P) {
    const Phase& ph = *pd.ph;
    const int nstate = pd.N * pd.d + 1;
    for (int g = 0; g < nstate; ++g) {
      const int k = std::min(g / pd.d, pd.N - 1);
      const double tau = pd.seg.nodes[g - k * pd.d];
      const double s = pd.cum[k] + pd.frac[k] * tau;
      guess_state(pd, s, &x_init[pd.state_var[g]]);
      state_bounds(pd, &xl[pd.state_var[g]], &xu[pd.state_var[g]]);
    }
    for (int c = 0; c <= pd.N * pd.du; ++c) {
      if (pd.control_var[c] < 0) continue;
      const int k = std::min(c / pd.du, pd.N - 1);
      const double tau = pd.unodes[c - k * pd.du];
      guess_control(pd, pd.cum[k] + pd.frac[k] * tau, &x_init[pd.control_var[c]]);
      for (int i = 0; i < pd.nu; ++i) {
        if (!ph.control_lower.empty()) xl[pd.control_var[c] + i] = ph.control_lower[i];
        if (!ph.control_upper.empty()) xu[pd.control_var[c] + i] = ph.control_upper[i];
      }
    }
    if (pd.T_index >= 0) {
      xl[pd.T_index] = ph.duration.lower;
      xu[pd.T_index] = ph.duration.upper;
      x_init[pd.T_index] = ph.duration.value;
    }
  }
  for (int i = 0; i < npar; ++i) {
    const StaticParameter& sp = problem.parameters[i];
    xl[par_var + i] = sp.lower;
    xu[par_var + i] = sp.upper;
    x_init[par_var + i] = sp.guess;
  }
  // Fixed states become bounds on the variables of their node.
  for (const FixedState& f : problem.fixed_states) {
    const int v0 = node_variable(f);
    fix_state(f, &xl[v0], &xu[v0]);
  }
  for (int i = 0; i < n; ++i) x_init[i] = std::min(std::max(x_init[i], xl[i]), xu[i]);
}

// Defects, linkages and manifold equalities are equalities to zero; the terms' rows take
// their own bounds, in the order the blocks list their rows.
void LgrTranscription::Impl::row_bounds() {
  gl.assign(m, 0.0);
  gu.assign(m, 0.0);
  auto put = [&](const Block& b, int out, const std::vector<double>& lo,
                 const std::vector<double>& hi) {
    for (std::size_t r = 0; r < lo.size(); ++r, ++out) {
      gl[b.row[out]] = lo[r];
      gu[b.row[out]] = hi[r];
    }
    return out;
  };
  for (const Block& b : blocks) {
    int out = 0;
    if (b.kind == BlockKind::kStartPath) {
      for (const auto& c : P[b.phase].ph->path_constraints)
        if (c.include_start) out = put(b, out, c.term->lower(), c.term->upper());
    } else if (b.kind == BlockKind::kCollocation) {
      out = P[b.phase].nv + 1;
      for (const auto& c : P[b.phase].ph->path_constraints)
        out = put(b, out, c.term->lower(), c.term->upper());
    } else if (b.kind == BlockKind::kBoundary) {
      const BoundaryConstraint& t = *problem.boundary[b.other].term;
      put(b, out, t.lower(), t.upper());
    }
  }
  for (const PhaseData& pd : P) {
    int row = pd.int_row;
    for (const auto& c : pd.ph->integral_constraints) {
      const std::vector<double> lo = c.term->lower(), hi = c.term->upper();
      for (std::size_t r = 0; r < lo.size(); ++r, ++row) {
        gl[row] = lo[r];
        gu[row] = hi[r];
      }
    }
  }
}

void LgrTranscription::Impl::build_guess(PhaseData& pd) {
  const Phase& ph = *pd.ph;
  const Manifold& man = *ph.manifold;
  const PhaseGuess& g = ph.guess;
  const int p = static_cast<int>(&pd - P.data());
  // Default guess: the fixed start and end states where the problem gives them, interpolated
  // linearly in the tangent space of the reference; the identity elsewhere.
  std::vector<double> start(pd.nx), end;
  man.identity(start.data());
  auto apply_ambient = [&](std::vector<double>& x, EventSide side) {
    for (const auto& f : problem.fixed_states) {
      if (f.point.phase != p || f.point.side != side || f.tangent) continue;
      for (int a = 0; a < pd.nx; ++a)
        if (!std::isnan(f.value[a])) x[a] = f.value[a];
    }
  };
  apply_ambient(start, EventSide::kStart);
  end = start;
  apply_ambient(end, EventSide::kEnd);

  if (!ph.reference.empty())
    pd.x0 = ph.reference;
  else if (!g.x.empty())
    pd.x0 = g.x.front();
  else
    pd.x0 = start;

  std::vector<double> dx(pd.ndx);
  pd.guess_dx.clear();
  pd.guess_u.clear();
  if (!g.x.empty()) {
    pd.guess_s = g.s;
    for (std::size_t k = 0; k < g.x.size(); ++k) {
      man.minus(g.x[k].data(), pd.x0.data(), dx.data(), nullptr, nullptr);
      if (!std::all_of(dx.begin(), dx.end(), [](double v) { return std::isfinite(v); }))
        throw Error("guess state " + std::to_string(k + 1) + " of " + pd.label + unreachable(man));
      pd.guess_dx.push_back(dx);
    }
  } else {
    pd.guess_s = {0.0, 1.0};
    for (const auto* x : {&start, &end}) {
      man.minus(x->data(), pd.x0.data(), dx.data(), nullptr, nullptr);
      pd.guess_dx.push_back(dx);
    }
    // Tangent fixed states say the way to go (e.g. the long way round).
    for (const auto& f : problem.fixed_states) {
      if (f.point.phase != p || !f.tangent) continue;
      auto& target = pd.guess_dx[f.point.side == EventSide::kStart ? 0 : 1];
      for (int i = 0; i < pd.ndx; ++i)
        if (!std::isnan(f.value[i])) target[i] = f.value[i];
    }
  }
  if (!g.u.empty()) pd.guess_u = g.u;
}

void LgrTranscription::Impl::state_bounds(const PhaseData& pd, double* lo, double* hi) const {
  const Phase& ph = *pd.ph;
  for (int i = 0; i < pd.ndx; ++i) {
    const int a = ph.manifold->euclidean_coordinate(i);
    if (a < 0) continue;
    const int v = pd.ambient ? a : i;
    const double shift = pd.ambient ? 0.0 : pd.x0[a];
    if (!ph.state_lower.empty()) lo[v] = ph.state_lower[a] - shift;
    if (!ph.state_upper.empty()) hi[v] = ph.state_upper[a] - shift;
  }
}

int LgrTranscription::Impl::node_variable(const FixedState& f) const {
  const PhaseData& pd = P[f.point.phase];
  return pd.state_var[f.point.side == EventSide::kStart ? 0 : pd.N * pd.d];
}

void LgrTranscription::Impl::fix_state(const FixedState& f, const double* lo, const double* hi) {
  const PhaseData& pd = P[f.point.phase];
  const int v0 = node_variable(f);
  std::vector<double> fixed;  // per variable of the node; NaN = free
  fixed_node_values(pd, f, &fixed);
  for (int i = 0; i < pd.nv; ++i) {
    if (std::isnan(fixed[i])) continue;
    const int var = v0 + i;
    if (fixed[i] < lo[i] - 1e-12 || fixed[i] > hi[i] + 1e-12)
      throw Error("fixed state '" + f.name + "' violates the state bounds of " + pd.label +
                  " (variable " + std::to_string(i) + ")");
    xl[var] = xu[var] = x_init[var] = fixed[i];
  }
}

void LgrTranscription::Impl::fixed_node_values(const PhaseData& pd, const FixedState& f,
                                               std::vector<double>* out) const {
  const Manifold& man = *pd.ph->manifold;
  const double nan = kNaN;
  std::vector<bool> euclid_ambient(pd.nx, false);
  for (int i = 0; i < pd.ndx; ++i)
    if (man.euclidean_coordinate(i) >= 0) euclid_ambient[man.euclidean_coordinate(i)] = true;
  auto check_together = [&](int given, int missing) {
    if (given > 0 && missing > 0)
      throw Error("fixed state '" + f.name + "': the non-Euclidean coordinates of " + man.name() +
                  " must be given all together");
  };
  // The tangent value of the node (dx in the reference chart), NaN where free.
  std::vector<double> dx(pd.ndx, nan);
  if (f.tangent) {
    dx = f.value;
    int given = 0, missing = 0;
    for (int i = 0; i < pd.ndx; ++i)
      if (man.euclidean_coordinate(i) < 0) (std::isnan(dx[i]) ? missing : given)++;
    if (pd.ambient) check_together(given, missing);
  } else {
    int given = 0, missing = 0;
    std::vector<double> filled = f.value;
    for (int a = 0; a < pd.nx; ++a) {
      if (!euclid_ambient[a]) (std::isnan(f.value[a]) ? missing : given)++;
      if (std::isnan(filled[a])) filled[a] = pd.x0[a];
    }
    check_together(given, missing);
    if (pd.ambient) {
      *out = f.value;  // ambient variables: each given coordinate is a bound
      return;
    }
    // y (-) x0 in the reference chart; on a product, each block depends on its own coordinates.
    std::vector<double> d(pd.ndx);
    man.minus(filled.data(), pd.x0.data(), d.data(), nullptr, nullptr);
    if (!std::all_of(d.begin(), d.end(), [](double v) { return std::isfinite(v); }))
      throw Error("fixed state '" + f.name + "'" + unreachable(man));
    for (int i = 0; i < pd.ndx; ++i) {
      const int a = man.euclidean_coordinate(i);
      const bool known = a >= 0 ? !std::isnan(f.value[a]) : given > 0;
      if (known) dx[i] = d[i];
    }
  }
  if (!pd.ambient) {
    *out = dx;
    return;
  }
  // Ambient variables from a tangent value: x0 (+) dx, free coordinates left free.
  std::vector<double> full(pd.ndx), x(pd.nx);
  for (int i = 0; i < pd.ndx; ++i) full[i] = std::isnan(dx[i]) ? 0.0 : dx[i];
  man.plus(pd.x0.data(), full.data(), x.data(), nullptr, nullptr);
  out->assign(pd.nx, nan);
  for (int i = 0; i < pd.ndx; ++i) {
    const int a = man.euclidean_coordinate(i);
    if (a >= 0 && !std::isnan(dx[i])) (*out)[a] = x[a];
  }
  bool others_given = false;
  for (int i = 0; i < pd.ndx; ++i)
    if (man.euclidean_coordinate(i) < 0 && !std::isnan(dx[i])) others_given = true;
  for (int a = 0; a < pd.nx; ++a)
    if (!euclid_ambient[a] && others_given) (*out)[a] = x[a];
}

namespace {
// Piecewise-linear interpolation of samples at increasing s (constant outside).
void interpolate(const std::vector<double>& s, const std::vector<std::vector<double>>& v, double at,
                 double* out) {
  const std::size_t n = v.front().size();
  if (s.size() == 1 || at <= s.front()) {
    std::copy(v.front().begin(), v.front().end(), out);
    return;
  }
  if (at >= s.back()) {
    std::copy(v.back().begin(), v.back().end(), out);
    return;
  }
  std::size_t i = std::upper_bound(s.begin(), s.end(), at) - s.begin() - 1;
  const double w = (at - s[i]) / (s[i + 1] - s[i]);
  for (std::size_t k = 0; k < n; ++k) out[k] = (1 - w) * v[i][k] + w * v[i + 1][k];
}
}  // namespace

void LgrTranscription::Impl::guess_state(const PhaseData& pd, double s, double* vars) const {
  if (!pd.ambient) {
    interpolate(pd.guess_s, pd.guess_dx, s, vars);
    return;
  }
  std::vector<double> dx(pd.ndx);
  interpolate(pd.guess_s, pd.guess_dx, s, dx.data());
  pd.ph->manifold->plus(pd.x0.data(), dx.data(), vars, nullptr, nullptr);
}

void LgrTranscription::Impl::guess_control(const PhaseData& pd, double s, double* u) const {
  if (!pd.guess_u.empty()) {
    interpolate(pd.ph->guess.s, pd.guess_u, s, u);
    return;
  }
  for (int i = 0; i < pd.nu; ++i) u[i] = 0.0;
}

void LgrTranscription::set_fixed_state(std::size_t index, const std::vector<double>& value) {
  Impl& m = *impl_;
  const std::size_t count = m.problem.fixed_states.size();
  if (index >= count)
    throw Error("set_fixed_state: there is no fixed state " + std::to_string(index) +
                " (the problem has " + std::to_string(count) + ")");
  FixedState f = m.problem.fixed_states[index];
  if (value.size() != f.value.size())
    throw Error("set_fixed_state: '" + f.name + "' has " + std::to_string(f.value.size()) +
                " entries, got " + std::to_string(value.size()));
  for (std::size_t i = 0; i < value.size(); ++i)
    if (std::isnan(value[i]) != std::isnan(f.value[i]))
      throw Error("set_fixed_state: entry " + std::to_string(i) + " of '" + f.name +
                  "' would change between free and fixed, which changes the NLP's structure");
  f.value = value;
  // The node's bounds without the fixed state: the state bounds in the reference chart.
  const PhaseData& pd = m.P[f.point.phase];
  std::vector<double> lo(pd.nv, -kInfinity), hi(pd.nv, kInfinity);
  m.state_bounds(pd, lo.data(), hi.data());
  m.fix_state(f, lo.data(), hi.data());
  m.problem.fixed_states[index].value = value;
}

}  // namespace galileo
