#pragma once

// Receding-horizon MPC on a legged model (docs/mpc.md). Every update takes the
// measured state and the gait clock, fills the gait schedule's request with the horizon's
// phases (the current contact phase's remaining time first, then whole phases; in a phase's
// last min_first_phase seconds it does not replan) and writes the problem from it
// (legged::write_gait; the user's schedule keys are read into it once), warm-starts the NLP
// from the previous plan sampled at the new phases' times, and solves within a work bound. A solve
// that fails, or stops at its bound without a usable iterate, keeps the last good plan and is
// counted.
//
// Each update writes the problem's values anew, with the last one's dynamics and manifold
// objects (load_problem's reuse); it is bound into an earlier cycle's transcription, and the
// backend's analysis is kept (SolveWorkspace). The guess is the last plan; the multipliers
// are the last solve's, carried to the same phases (named by the gait clock), so that a
// phase switch does not shift them by a phase (SolveWorkspace::warm_multipliers; ocp_sqp's
// QP warm start matches its stages by label).
//
// With a backend that has the real-time iteration's split (NlpBackend::prepare, ocp_sqp),
// prepare() does the work of the next update before its measurement arrives, from the plan's
// predicted state; feedback() then only takes the measured state as the first knot's bounds
// and solves the prepared QP.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "galileo/core/backend.hpp"
#include "galileo/core/config.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/solve.hpp"
#include "galileo/core/transcription.hpp"
#include "galileo/core/constants.hpp"
#include "galileo/legged/gait.hpp"

namespace galileo::mpc {

/// Fills `into` with the entries of `defaults` it lacks, maps recursively. It reads `into`
/// only where `defaults` has the key, so that its unknown keys stay unread and get reported.
void merge_defaults(Config into, const Config& defaults);

/// rad: the heading (yaw about the world's z axis) of a unit quaternion (w, x, y, z).
double heading_of(const double* q);

class Mpc {
 public:
  struct Options {
    Config dynamics;  ///< the legged dynamics spec (model path absolute or relative to cwd)
    std::vector<std::vector<std::string>> gait;  ///< stance sets of one cycle, by foot name
    double phase_duration = 0.3;
    int horizon_phases = 2;
    int segments = 2, degree = 3;
    double min_first_phase = 0.04;  ///< s: a shorter remainder of a phase is not planned for
    /// More gait-schedule keys (friction, weights, reach, terrain, ...), read once when the
    /// MPC is made; the keys the MPC writes itself (gait, start, goal, mesh, ...) are
    /// refused. Unset, weights.position is 1e4 and weights.orientation 1e3. The node is used
    /// as given, so that keys nobody reads are reported against the user's file.
    Config schedule = Config::map();
    SolverOptions solver;
    std::string backend = "ocp_sqp";  ///< the NLP backend, by name (ocp_sqp, ipopt, ...)
    /// A backend object to use instead of the named one (e.g. a test's fault injector).
    std::shared_ptr<NlpBackend> backend_instance;
    /// An iterate at the work bound is used if its constraint violation is below this.
    double usable_violation = 1e-3;
    /// Each solve starts from the last one's multipliers as well as its shifted plan
    /// (SolveWorkspace::warm_multipliers). ocp_sqp's real-time iteration warm-starts its QP
    /// on its own.
    bool dual_warm_start = true;
    /// Where a state of the full kinematics (`centroidal`) puts the feet: x, y, z per foot,
    /// in the dynamics spec's order. With it, a swing keeps the region its plan aimed it at
    /// (`start.swing_targets`) as on the rigid body, whose feet are states; without it, not.
    std::function<std::vector<double>(const std::vector<double>& x)> feet_positions;
  };
  struct Command {
    double forward = 0.0, lateral = 0.0, yaw_rate = 0.0;  ///< m/s in the heading frame, rad/s
    double height = kNaN;                                 ///< base, m; NaN: the home pose's
    /// rad: the heading the plan's path starts from (the integral of the commanded yaw rate,
    /// so that drift is turned back); NaN: the measured one.
    double heading = kNaN;
  };
  struct Plan {
    bool valid = false;
    double t0 = 0.0;                        ///< when it was made
    std::vector<double> phase_start;        ///< absolute times, one per phase, and the end
    std::vector<std::vector<bool>> stance;  ///< per phase, per foot
    /// The gait clock's number of the first phase (phases begun since t = 0): the problem's
    /// phases are named by it (the gait schedule's first_phase_number).
    long first_number = 0;
    Trajectory dense;  ///< times are absolute
  };
  struct Summary {
    SolverSummary solver;
    bool used = false;     ///< the plan was replaced
    bool skipped = false;  ///< not solved: the current phase ends too soon; the plan holds
    double build_s = 0.0;  ///< writing the problem and the warm start
    /// The whole update: building, transcribing, solving, sampling the plan. This is the
    /// cycle time (solver.wall_time_s is the backend's share of it). For a prepared
    /// feedback, the feedback's alone: the time from the measurement to the plan.
    double total_s = 0.0;
    /// A feedback on a preparation (prepare()); false for a whole update.
    bool prepared = false;
    /// s: the preparation this feedback used, done before the measurement.
    double prepare_s = 0.0;
  };

  /// Checks the options by writing one problem from the home pose (errors name the key).
  Mpc(PluginHost& host, Options options);

  Summary update(double t, const std::vector<double>& x_measured, const Command& command);
  /// Prepares the update at time t (the next cycle's) from the current plan's state at t.
  /// Returns whether it did (else why in *why_not): only for the real-time iteration
  /// (max_iterations 1) on a backend with the split, after a first plan.
  bool prepare(double t, const Command& command, std::string* why_not = nullptr);
  /// The update at time t with the measured state: the prepared one's feedback when prepare()
  /// was called for this t and the gait schedule gives the same phases, else update().
  Summary feedback(double t, const std::vector<double>& x_measured, const Command& command);
  const Plan& plan() const { return plan_; }
  /// The plan at time t (clamped to its span): state, control and the feet in stance.
  bool sample(double t, std::vector<double>* x, std::vector<double>* u,
              std::vector<bool>* stance) const {
    return sample(plan_, t, x, u, stance);
  }
  /// The same on any plan (e.g. one kept while a newer one waits out its compute delay). At
  /// a phase boundary t is the start of the next phase, or with left_limit the end of the one
  /// before: its controls (the forces of its stance), not the next phase's.
  static bool sample(const Plan& plan, double t, std::vector<double>* x, std::vector<double>* u,
                     std::vector<bool>* stance, bool left_limit = false);
  int failures() const { return failures_; }
  /// The options, e.g. to change the work bound between updates.
  Options& options() { return options_; }
  int num_feet() const { return static_cast<int>(feet_.size()); }

  /// Changes the gait at run time: from the first phase boundary at or after t, plan with
  /// these stance sets (one cycle, by contact name) and phase duration. A change already
  /// scheduled after that boundary is replaced. Throws Error for an empty gait, a name that
  /// is not one of the contacts, or a duration that is not positive.
  void set_gait(double t, const std::vector<std::vector<std::string>>& gait, double phase_duration);
  /// The phases from t on: the current phase's remainder, then whole phases, following the
  /// gait changes (set_gait).
  Plan horizon(double t) const;

 private:
  // A gait from `start` on: its stance masks (one cycle) and phase duration.
  struct GaitSpan {
    double start = 0.0;
    std::vector<std::vector<bool>> stance;
    double duration = 0.0;
  };
  std::size_t span_at(double t) const;
  // Reads the user's schedule keys into gait_template_ and checks them on one problem.
  void read_schedule();
  // The template filled in for the horizon next, from the measured state (null: at rest in
  // the home pose) and the command.
  legged::GaitRequest request(const Plan& next, double elapsed,
                              const std::vector<double>* x_measured, const Command& command) const;
  // Where the last plan lands each foot that swings at next's start and was swinging in it
  // there, by contact index: the gait schedule keeps a swing's region (start.swing_targets),
  // so that a robot behind its command does not re-aim a swing over a riser midway.
  std::map<int, Eigen::Vector2d> swing_targets(const Plan& next) const;
  ProblemFile write_problem(const legged::GaitRequest& request);
  // Whether the update at t is skipped (the end of a phase), and else its problem, with the
  // previous plan as its guess.
  bool skip(double t, const Plan& next) const;
  ProblemFile problem_at(double t, const Plan& next, const std::vector<double>& x_start,
                         const Command& command);
  // Takes a solve's result as the plan if it is usable, else counts a failure.
  void accept(const SolveResult& r, double t, Plan next, Summary* sum);
  struct Prepared {
    bool valid = false, skipped = false;
    double t = 0.0, prepare_s = 0.0;
    Plan next;
    std::size_t start_index = 0;      // the fixed start state in the prepared problem
    std::vector<double> start_value;  // its value there, from the predicted state
  };

  PluginHost& host_;
  Options options_;
  std::unique_ptr<const legged::CentroidalModel> model_;
  // The user's schedule keys, read once with the MPC's defaults; each update fills in the rest.
  legged::GaitRequest gait_template_;
  SourceLocation schedule_where_;  // the user's keys' place, for the written problem's messages
  std::shared_ptr<NlpBackend> backend_;
  std::vector<std::string> feet_;
  bool rigid_body_ = false;  // the feet are states: measured ones in stance are put down
  Plan plan_;
  int failures_ = 0;
  /// The last cycles' transcriptions: the next problem of the same shape is bound into one.
  SolveWorkspace workspace_;
  /// The last problem solved or prepared: the next one shares its dynamics and manifold.
  ProblemFile last_problem_;
  std::vector<GaitSpan> gaits_;  // in time order; the first starts at 0
  Prepared prepared_;
  bool backend_split_ = true;  // until the backend refuses a preparation
};

}  // namespace galileo::mpc
