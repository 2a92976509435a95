#pragma once

#include <atomic>
#include <stdexcept>

#include <memory>
#include <string>
#include <vector>

#include "galileo/core/derivatives.hpp"
#include "galileo/core/export.hpp"
#include "galileo/core/nlp.hpp"
#include "galileo/core/problem.hpp"

namespace galileo {

/// States and controls of one phase at a list of times (ambient state coordinates).
struct PhaseTrajectory {
  std::string name;
  std::vector<std::string> state_names, control_names;
  std::vector<double> t;
  std::vector<std::vector<double>> x, u;
};

struct Trajectory {
  std::vector<PhaseTrajectory> phases;
  /// The values of Problem::parameters, in order.
  std::vector<double> parameters;
  /// What a term reads at sample i of phase p: the state followed by the parameters and
  /// the time (TermContext).
  std::vector<double> term_state(std::size_t p, std::size_t i) const {
    std::vector<double> x = phases[p].x[i];
    x.insert(x.end(), parameters.begin(), parameters.end());
    x.push_back(phases[p].t[i]);
    return x;
  }
};

/// Costate and Hamiltonian estimates of a phase at its collocation points.
struct PhaseCostates {
  std::string name;
  /// What each costate entry belongs to: the state names when the phase's variables are its
  /// coordinates, else "d0", "d1", ... (the tangent deviation's components).
  std::vector<std::string> names;
  std::vector<double> t;
  std::vector<std::vector<double>> lambda;
  std::vector<double> hamiltonian;  ///< H = L + lambda' f + nu' g (g: integral constraints)
};

struct TranscriptionOptions {
  DerivativeStrategy derivatives = DerivativeStrategy::kAuto;
  /// When set and true (Ctrl-C), the construction stops at its next block, throwing
  /// TranscriptionInterrupted: a large problem takes seconds to lay out.
  const std::atomic<bool>* interrupt = nullptr;
};

/// Thrown by a transcription's construction stopped by TranscriptionOptions::interrupt.
class GALILEO_API TranscriptionInterrupted : public std::runtime_error {
 public:
  TranscriptionInterrupted();
};

/// Legendre-Gauss-Radau transcription of a multi-phase problem into a sparse NLP, with exact
/// first and second derivatives of per-point blocks (Options::derivatives, docs/derivatives.md).
/// With the taped strategy, the NLP's Jacobian and Hessian structures hold only the entries a
/// block's recordings at the initial point and at two points spread within the bounds depend
/// on (structurally); an evaluation whose recording leaves that pattern fails with a message.
///
/// Per phase p with N segments, state degree d and control degree d_u, segment k has nodes
/// tau_0 = 0 and the flipped LGR points tau_1..tau_d = 1. Decision variables, in time order:
///   dx at the N d + 1 state nodes (tau_d of segment k is tau_0 of segment k + 1),
///   u at the N d_u + 1 control nodes (shared knots likewise), except that for d_u = d the
///     phase's first control node is dropped: it would enter no equation, since the state
///     points coincide with the control nodes; u(t0) is then extrapolated,
///   and T_p when the duration is free.
/// Compared with the paper's count sum_p [N_p (ndx d + nu d_u) + (N_p + 1)(ndx + nu)], our
/// variant shares the segment end point tau_d = 1 with the next knot instead of duplicating
/// it and linking the copies by N_p continuity equations per phase (same NLP, smaller).
///
/// Constraints, in time order: for each collocation point j of segment k the defect
///   sum_i D_ji dx_{k,i} - h_k J_r(dx_{k,j})^-1 f(t, x0 (+) dx_{k,j}, u(tau_j)) = 0
/// followed by the path constraints there; after each phase the linkage
///   M_{p+1}.minus(S_p(x(tf_p)), x0_{p+1}) - dx_{p+1,0} = 0;
/// then boundary constraints. Fixed states are bounds on their node's variables.
///
/// A phase with tangent_ode = first_order drops J_r^-1; one with normalized (the baseline)
/// has the ambient points as variables (nx per node), ambient defects with the ambient
/// velocity of xi, and the manifold's equalities (unit quaternions) at each collocation point.
/// Radau collocation does not conserve |q|, so those equalities would over-determine the
/// ambient defects (Ipopt then stalls at a constraint violation ~1e-6); each collocation point
/// therefore also gets one variable mu per equality that moves the defect along the
/// manifold's normal, x' = v(x, xi) + G(x)^T mu (zero in the continuous limit).
class GALILEO_API LgrTranscription final : public Nlp {
 public:
  using Options = TranscriptionOptions;
  /// Validates the problem and lays out the NLP; throws Error on bad input.
  explicit LgrTranscription(const Problem& problem, const Options& options = {});
  /// The same, reusing the sparsity analysis of `like` (a transcription of an earlier problem)
  /// when the new one has the same shape: the same variables, constraint rows and blocks in
  /// the same order. An MPC transcribes a problem of one shape cycle after cycle, with only
  /// values changed. Another shape is analysed anew. `like` may be null and need not outlive
  /// this object.
  LgrTranscription(const Problem& problem, const LgrTranscription* like,
                   const Options& options = {});
  /// Whether the sparsity came from `like` (which must have the same derivative strategy).
  bool reused_structure() const;
  /// The strategy in use (kAuto resolved).
  DerivativeStrategy derivatives() const;
  /// Takes `problem` in place of this one's problem when it has the same shape (as for
  /// `like`; phases with tangent_ode normalized excepted) and returns true: the NLP then
  /// equals a new transcription of `problem` (bounds, initial point, every evaluation) with
  /// this one's structure_id, and the layout and sparsity are not made again; an MPC's cycle
  /// costs no transcription. False, and nothing changed, for another shape. Throws Error for
  /// an invalid problem or a fixed state outside its bounds, as the constructor does; after
  /// the latter the transcription is not to be used.
  bool rebind(const Problem& problem);
  /// Shared with `like` when its sparsity was reused, else new.
  std::uint64_t structure_id() const override;
  ~LgrTranscription() override;
  LgrTranscription(const LgrTranscription&) = delete;
  LgrTranscription& operator=(const LgrTranscription&) = delete;

  int num_variables() const override;
  int num_constraints() const override;
  void bounds(double* x_lower, double* x_upper, double* g_lower, double* g_upper) const override;
  void initial_point(double* x) const override;
  bool objective(const double* x, double* f) override;
  bool gradient(const double* x, double* grad) override;
  bool constraints(const double* x, double* g) override;
  int jacobian_nonzeros() const override;
  void jacobian_structure(int* rows, int* cols) const override;
  bool jacobian(const double* x, double* values) override;
  int hessian_nonzeros() const override;
  void hessian_structure(int* rows, int* cols) const override;
  bool hessian(const double* x, double objective_factor, const double* multipliers,
               double* values) override;
  /// Residuals of the costs that are sums of squares (the built-in quadratic ones), scaled
  /// by the square root of their quadrature weight, so that 1/2 |r|^2 is their share of f.
  int num_residuals() const override;
  bool residuals(const double* x, double* r) override;
  int residual_jacobian_nonzeros() const override;
  void residual_jacobian_structure(int* rows, int* cols) const override;
  bool residual_jacobian(const double* x, double* values) override;
  /// Stage k is segment k of the phases in turn (knot state, the d control nodes of the
  /// segment, the d - 1 interior states, the d defects), a linkage stage at each phase end
  /// but the last, and the final knot; labelled "<phase name>/<segment>" and
  /// "<phase name>/end". With control_degree d_u < d a segment's d_u + 1 control nodes
  /// include both knots': the first segment of a phase has them all as controls, and every
  /// later one carries its first (the last segment's last) in its state. Refused for free
  /// durations (they couple all segments), normalized phases and static parameters.
  bool stage_structure(StageStructure* out, std::string* why_not) const override;
  std::string failure_message() const override;
  std::string variable_name(int i) const override;
  std::string constraint_name(int j) const override;

  /// Where this NLP's variables and constraint rows are in `earlier`, a transcription of an
  /// earlier problem of one family (an MPC's last cycle, whose horizon drops phases at the
  /// front and appends them at the back): -1 where they are not. Phases correspond by name
  /// (unnamed ones by position) where both are laid out alike: the same sizes, mesh, control
  /// degree, duration kind and path constraints (by type and size). Within them variables and
  /// rows correspond one to one; a linkage where both its phases do; a boundary constraint
  /// where its type, size and points do.
  struct Correspondence {
    std::vector<int> variables;    ///< n entries: the variable of `earlier`, or -1
    std::vector<int> constraints;  ///< m entries: the row of `earlier`, or -1
  };
  Correspondence correspondence(const LgrTranscription& earlier) const;

  /// Sizes of the NLP by kind.
  struct Counts {
    int state_variables = 0;
    int control_variables = 0;
    int duration_variables = 0;
    int normal_velocity_variables = 0;  ///< normalized phases: mu per collocation point
    int parameter_variables = 0;        ///< the static parameters
    int defect_constraints = 0;
    int manifold_constraints = 0;  ///< normalized phases: unit-norm equalities

    int path_constraints = 0;
    int integral_constraints = 0;  ///< one row per component, summed over the phase
    int linkage_constraints = 0;
    int boundary_constraints = 0;
  };
  Counts counts() const;

  /// Which variables measure one quantity, for scaling (galileo/core/scaling.hpp): a phase's
  /// state coordinate at every node, each control, each normal velocity and each duration
  /// form a group, and so does each static parameter. `rows` gives each defect row and each linkage
  /// row the group of the state it determines, -1 to the other rows.
  struct ScalingGroups {
    std::vector<int> variables;  ///< n entries, ids from 0
    std::vector<int> rows;       ///< m entries
  };
  ScalingGroups scaling_groups() const;

  /// Phase durations at x.
  std::vector<double> durations(const double* x) const;
  /// The static parameters' values at x (Problem::parameters' order), and their variables:
  /// the last parameters().size() of the NLP.
  std::vector<double> parameters(const double* x) const;
  /// States and controls at the phase start and every collocation point.
  Trajectory collocation_trajectory(const double* x) const;
  /// States and controls sampled uniformly in each segment from the interpolating polynomials.
  Trajectory dense_trajectory(const double* x, int samples_per_segment) const;

  /// Costates from the defects' multipliers (m entries, in the convention f + lambda' g): at
  /// each collocation point lambda = -Lambda / w, Lambda the multipliers of its defect rows and
  /// w its quadrature weight on the segment (the LGR costate mapping of Garg et al. 2011, for
  /// the defects D z - h f = 0 and the objective sum h w L), and H = L + lambda' f + nu' g
  /// there, nu the multipliers of the phase's integral constraints g. The costates are those
  /// of the phase's variables: for tangent deviations, of dx. Empty when the model is not
  /// finite at x.
  std::vector<PhaseCostates> costates(const double* x, const double* multipliers);

  /// Each phase's integral constraints at x: their rows' values (the quadratures), in order.
  /// Empty when the constraints cannot be evaluated at x.
  std::vector<std::vector<double>> integrals(const double* x);

  /// The relative error of each segment's state polynomial (per phase, per segment), as in the
  /// hp-adaptive LGR methods of Patterson, Hager and Rao: on the segment's LGR points of one
  /// degree more, the states that the dynamics at the polynomial's states and controls give
  /// from the segment's start (the collocation equations solved on that grid) against the
  /// polynomial there, max |difference| / (1 + max |state|), in the phase's variables. NaN
  /// where the model is not finite. Throws Error for a normalized phase (its variables are
  /// ambient points with normal velocities).
  std::vector<std::vector<double>> mesh_errors(const double* x) const;

  const Problem& problem() const;

  /// Gives problem().fixed_states[index] a new value with the same free (NaN) entries: the
  /// bounds and initial point of its node become those a transcription of the changed problem
  /// has, and nothing else changes (an MPC's measured initial state between the preparation
  /// and the feedback of a real-time iteration, NlpBackend::feedback). Throws Error for
  /// another index, size or free pattern, or a value outside the state bounds.
  void set_fixed_state(std::size_t index, const std::vector<double>& value);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace galileo
