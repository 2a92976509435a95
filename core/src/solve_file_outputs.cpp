#include "galileo/core/solve_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace galileo {
namespace {

std::string format(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

// A CSV field: quoted when it holds a comma or a quote (term names carry file:line:column).
std::string field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

std::string constraints_csv(const Problem& problem, const Trajectory& collocation) {
  std::ostringstream out;
  out << "phase,t,constraint,row,name,value,lower,upper\n";
  for (std::size_t p = 0; p < problem.phases.size() && p < collocation.phases.size(); ++p) {
    const PhaseTrajectory& tr = collocation.phases[p];
    for (const PathConstraintEntry& c : problem.phases[p].path_constraints) {
      const std::vector<double> lower = c.term->lower(), upper = c.term->upper();
      std::vector<double> value(c.term->size());
      const std::string name = field(c.name);
      std::vector<std::string> rows = c.term->row_names();
      rows.resize(c.term->size());  // a plugin's short list: the rest stay unnamed
      for (std::string& r : rows) r = field(r);
      // Point 0 is the phase start, enforced only for at_start terms.
      for (std::size_t i = c.include_start ? 0 : 1; i < tr.t.size(); ++i) {
        c.term->evaluate(tr.t[i], collocation.term_state(p, i).data(), tr.u[i].data(),
                         value.data());
        for (int r = 0; r < c.term->size(); ++r)
          out << p << ',' << format(tr.t[i]) << ',' << name << ',' << r << ',' << rows[r] << ','
              << format(value[r]) << ',' << format(lower[r]) << ',' << format(upper[r]) << '\n';
      }
    }
  }
  return out.str();
}

std::string integrals_csv(const Problem& problem,
                          const std::vector<std::vector<double>>& integrals) {
  std::ostringstream out;
  bool any = false;
  for (std::size_t p = 0; p < problem.phases.size() && p < integrals.size(); ++p) {
    std::size_t k = 0;  // the phase's rows, term after term
    for (const IntegralConstraintEntry& c : problem.phases[p].integral_constraints) {
      const std::vector<double> lower = c.term->lower(), upper = c.term->upper();
      std::vector<std::string> rows = c.term->row_names();
      rows.resize(c.term->size());
      for (int r = 0; r < c.term->size() && k < integrals[p].size(); ++r, ++k) {
        out << p << ',' << field(c.name) << ',' << r << ',' << field(rows[r]) << ','
            << format(integrals[p][k]) << ',' << format(lower[r]) << ',' << format(upper[r])
            << '\n';
        any = true;
      }
    }
  }
  return any ? "phase,constraint,row,name,value,lower,upper\n" + out.str() : std::string();
}

std::string bounds_csv(const Problem& problem, const Trajectory& collocation) {
  // trajectory.csv names a control u_<name> when a state has its name (in any phase).
  std::vector<std::string> states;
  for (const auto& ph : collocation.phases)
    states.insert(states.end(), ph.state_names.begin(), ph.state_names.end());
  std::ostringstream out;
  out << "phase,kind,column,lower,upper\n";
  auto rows = [&](std::size_t p, const char* kind, const std::vector<std::string>& names,
                  const std::vector<double>& lower, const std::vector<double>& upper) {
    const bool control = kind[0] == 'c';
    for (std::size_t k = 0; k < names.size(); ++k) {
      const bool clash =
          control && std::find(states.begin(), states.end(), names[k]) != states.end();
      out << p << ',' << kind << ',' << field(clash ? "u_" + names[k] : names[k]) << ','
          << format(k < lower.size() ? lower[k] : -kInfinity) << ','
          << format(k < upper.size() ? upper[k] : kInfinity) << '\n';
    }
  };
  for (std::size_t p = 0; p < problem.phases.size() && p < collocation.phases.size(); ++p) {
    const Phase& ph = problem.phases[p];
    const PhaseTrajectory& tr = collocation.phases[p];
    rows(p, "state", tr.state_names, ph.state_lower, ph.state_upper);
    rows(p, "control", tr.control_names, ph.control_lower, ph.control_upper);
  }
  return out.str();
}

}  // namespace galileo
