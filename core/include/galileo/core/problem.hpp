#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "galileo/core/constants.hpp"
#include "galileo/core/dynamics.hpp"
#include "galileo/core/export.hpp"
#include "galileo/core/manifold.hpp"
#include "galileo/core/terms.hpp"

namespace galileo {

/// A phase's duration T: fixed, or a decision variable within [lower, upper] starting at value.
struct PhaseDuration {
  double value = 1.0;
  bool free = false;
  double lower = 0.0;
  double upper = kInfinity;
};

/// Initial guess of a phase, piecewise linear in s = (t - t0) / T in [0, 1]; states are
/// interpolated in the tangent space of the first sample. Empty x or u means "use defaults".
struct PhaseGuess {
  std::vector<double> s;
  std::vector<std::vector<double>> x;  ///< nx each
  std::vector<std::vector<double>> u;  ///< nu each
};

template <class Term>
struct NamedTerm {
  std::string name;  ///< For messages: the type name and where it was declared.
  std::shared_ptr<const Term> term;
};

struct PathConstraintEntry {
  std::string name;
  std::shared_ptr<const PathConstraint> term;
  bool include_start = false;  ///< Also enforce at the phase's first knot (not collocated).
};

/// lower <= integral of g(t, x, u) over the phase <= upper, row by row: g is the term's
/// evaluate(), its lower()/upper() bound the integrals. Transcribed by the phase's Radau
/// quadrature, sum over segments k and points j of T f_k w_j g(t_kj, x_kj, u_kj): one row per
/// component, no extra state.
struct IntegralConstraintEntry {
  std::string name;
  std::shared_ptr<const PathConstraint> term;
};

/// How a phase's states become decision variables (docs/manifolds.md).
enum class TangentOde {
  kExact,       ///< Tangent deviations dx, defects with the exact J_r(dx)^-1 xi.
  kFirstOrder,  ///< Tangent deviations, J_r^-1 dropped (d(dx)/dt = xi): a comparison only.
  kNormalized,  ///< Ambient coordinates, ambient defects and the manifold's equalities
                ///< (unit quaternions) at every collocation point: the baseline.
};

struct Phase {
  std::string name;
  std::string dynamics_name;  ///< The plugin's name, for messages.
  std::shared_ptr<const Dynamics> dynamics;
  std::shared_ptr<const Manifold> manifold;

  int segments = 4;        ///< N_p
  int state_degree = 4;    ///< d: collocation points per segment
  int control_degree = 0;  ///< d_u in [1, d]; 0 means d
  /// Relative segment lengths (N_p positive numbers); empty means uniform.
  std::vector<double> segment_fractions;
  PhaseDuration duration;

  /// Bounds on ambient state coordinates (nx entries, +-inf for none). Only coordinates that
  /// are Euclidean on the manifold may be bounded.
  std::vector<double> state_lower, state_upper;
  std::vector<double> control_lower, control_upper;  ///< nu entries; enforced at control nodes.

  std::vector<NamedTerm<RunningCost>> running_costs;
  std::vector<NamedTerm<TerminalCost>> terminal_costs;
  std::vector<PathConstraintEntry> path_constraints;
  std::vector<IntegralConstraintEntry> integral_constraints;
  /// Maps this phase's final state to the next phase's initial state; nullptr = identity.
  std::shared_ptr<const JumpMap> jump;

  TangentOde tangent_ode = TangentOde::kExact;

  PhaseGuess guess;
  /// Reference state x0 of the tangent deviations (nx); empty = the guess at the phase start.
  std::vector<double> reference;

  int effective_control_degree() const {
    return control_degree > 0 ? control_degree : state_degree;
  }
  /// Whether the dynamics or a running cost, path or integral constraint depends on t.
  bool time_varying() const {
    if (dynamics && dynamics->time_varying()) return true;
    for (const auto& c : running_costs)
      if (c.term->time_varying()) return true;
    for (const auto& c : path_constraints)
      if (c.term->time_varying()) return true;
    for (const auto& c : integral_constraints)
      if (c.term->time_varying()) return true;
    return false;
  }
};

enum class EventSide { kStart, kEnd };

struct EventPoint {
  int phase = 0;
  EventSide side = EventSide::kStart;
};

/// x at an event point equals `value`: ambient coordinates (nx; NaN entries are free, but the
/// non-Euclidean coordinates only all together), or with `tangent` the deviation dx from the
/// phase's reference (ndx; NaN entries free), which can name a rotation beyond the short way
/// (a 300 degree slew within one chart). Either way the transcription fixes variables by
/// bounds: value (-) x0 is exact in the reference chart.
struct FixedState {
  std::string name;
  EventPoint point;
  std::vector<double> value;
  bool tangent = false;
};

struct BoundaryEntry {
  std::string name;
  std::shared_ptr<const BoundaryConstraint> term;
  std::vector<EventPoint> points;
};

/// A static parameter: one decision variable shared by every phase, within [lower, upper]
/// starting at guess. Terms see the problem's parameters behind their states (terms.hpp).
struct StaticParameter {
  std::string name;
  double lower = -kInfinity;
  double upper = kInfinity;
  double guess = 0.0;
};

/// A multi-phase Bolza problem (docs/architecture.md, "The transcribed NLP").
struct GALILEO_API Problem {
  std::string name;
  double start_time = 0.0;
  std::vector<StaticParameter> parameters;
  std::vector<Phase> phases;
  std::vector<FixedState> fixed_states;
  std::vector<BoundaryEntry> boundary;

  /// Checks dimensions, degrees, bounds and term sizes; throws Error naming what is wrong.
  void validate() const;
};

}  // namespace galileo
