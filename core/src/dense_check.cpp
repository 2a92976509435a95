// check_between_nodes: a solution's polynomials against the bounds and path constraints at
// the dense samples, where the transcription does not enforce them.
#include <cmath>
#include <cstdio>

#include "galileo/core/constants.hpp"
#include "galileo/core/solve.hpp"

namespace galileo {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

struct Worst {
  DenseCheck check;
  // Keeps the larger excess of value over [lo, hi], described by what().
  template <class What>
  void consider(double value, double lo, double hi, const What& what) {
    double excess = 0.0;
    const char* side = "";
    if (!std::isfinite(value)) {
      excess = kInfinity;
      side = "not finite";
    } else if (value < lo) {
      excess = lo - value;
      side = "below its lower bound";
    } else if (value > hi) {
      excess = value - hi;
      side = "above its upper bound";
    }
    if (excess <= check.max_violation) return;
    check.max_violation = excess;
    check.where = what() + " " + side;
    if (std::isfinite(value))
      check.where += " " + number(value < lo ? lo : hi) + " (" + number(value) + ")";
  }
};

}  // namespace

DenseCheck check_between_nodes(const Problem& problem, const Trajectory& dense) {
  Worst w;
  std::vector<double> c;
  for (std::size_t p = 0; p < problem.phases.size() && p < dense.phases.size(); ++p) {
    const Phase& ph = problem.phases[p];
    const PhaseTrajectory& tr = dense.phases[p];
    std::vector<std::vector<double>> lower, upper;  // per path constraint, read once
    for (const PathConstraintEntry& e : ph.path_constraints) {
      lower.push_back(e.term->lower());
      upper.push_back(e.term->upper());
    }
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
      // Where, built only for a new worst violation.
      auto at = [&] { return "phase '" + ph.name + "' at t = " + number(tr.t[i]) + ": "; };
      for (std::size_t k = 0; k < ph.state_lower.size() && k < tr.x[i].size(); ++k)
        w.consider(tr.x[i][k], ph.state_lower[k], ph.state_upper[k],
                   [&] { return at() + "state '" + tr.state_names[k] + "'"; });
      for (std::size_t k = 0; k < ph.control_lower.size() && k < tr.u[i].size(); ++k)
        w.consider(tr.u[i][k], ph.control_lower[k], ph.control_upper[k],
                   [&] { return at() + "control '" + tr.control_names[k] + "'"; });
      for (std::size_t j = 0; j < ph.path_constraints.size(); ++j) {
        const PathConstraintEntry& e = ph.path_constraints[j];
        if (i == 0 && !e.include_start) continue;
        c.resize(e.term->size());
        e.term->evaluate(tr.t[i], dense.term_state(p, i).data(), tr.u[i].data(), c.data());
        for (int r = 0; r < e.term->size(); ++r)
          w.consider(c[r], lower[j][r], upper[j][r], [&] {
            return at() + "path constraint " + e.name + " row " + std::to_string(r) + " (" +
                   e.term->row_names()[r] + ")";
          });
      }
    }
  }
  return w.check;
}

}  // namespace galileo
