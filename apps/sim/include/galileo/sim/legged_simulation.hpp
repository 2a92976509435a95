#pragma once

// The closed loop: MuJoCo simulates the robot at its timestep, the whole-body controller
// runs every step, the MPC every 1/rate seconds of simulated time. With compute delay, a
// new plan is applied only after the wall time its solve took, as on a robot.

#include <Eigen/Core>
#include <Eigen/LU>
#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "galileo/mpc/mpc.hpp"
#include "galileo/sim/wbc.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::sim {

using mpc::Mpc;

struct SimulationOptions {
  std::string model;  ///< MJCF file (torque-controlled joints, a free base, a "home" keyframe)
  std::vector<std::string> feet;  ///< point-foot sites
  double foot_radius = 0.0;
  /// Flat feet: sites at the centres of rectangular soles with sites `<name>_fl`, `_fr`, `_bl`,
  /// `_br` at their corners (front/back, left/right). The MPC plans a wrench on each sole, the
  /// WBC holds it at its corners. Contacts are the feet, then the soles.
  std::vector<std::string> soles;
  std::vector<std::vector<std::string>> gait;  ///< stance sets of one cycle
  double phase_duration = 0.3;
  /// The MPC's dynamics: `single_rigid_body` (feet as states) or `centroidal` (the full
  /// kinematics: joints as states, the feet where they put them).
  std::string planner = "single_rigid_body";
  int horizon_phases = 2, segments = 2, degree = 3;
  double mpc_rate = 50.0;  ///< Hz of simulated time
  bool compute_delay = true;
  /// With the real-time iteration: each update is prepared right after the last one, from
  /// its plan's predicted state (Mpc::prepare), and the measurement only fed back; the
  /// compute delay then charges the feedback, the MPC stays busy for both.
  bool prepare_ahead = true;
  SolverOptions solver;
  /// A plan stopped at the work bound is used below this violation (Mpc::Options).
  double usable_violation = 1e-3;
  std::string backend = "ocp_sqp";               ///< the MPC's NLP backend (mpc.backend)
  std::shared_ptr<NlpBackend> backend_instance;  ///< instead of `backend`, when set
  /// The MPC's gait-schedule keys (Mpc::Options::schedule); missing ones from
  /// default_schedule(planner).
  Config schedule = Config::map();
  /// For the rigid body: its feet within a box around their hips, weighted towards their
  /// footholds; for the full kinematics: the joints weighted towards their home posture.
  static Config default_schedule(const std::string& planner = "single_rigid_body");
  WholeBodyController::Options wbc;
  double duration = 2.0;  ///< s of simulated time, in (0, kMaxDuration]
  /// The longest run: its log is kept in memory (about 60 kB per simulated second).
  static constexpr double kMaxDuration = 3600.0;
  struct CommandAt {
    double time = 0.0;
    Mpc::Command command;
    /// A new gait from this command on (empty: keep the running one), taking over at the
    /// next phase boundary; its phase duration (NaN: the scenario's).
    std::vector<std::vector<std::string>> gait;
    double phase_duration = kNaN;
  };
  std::vector<CommandAt> commands;  ///< each holds from its time on
  /// How fast the command the MPC gets follows the scheduled one, per second of simulated
  /// time: m/s^2 (forward, lateral), rad/s^2, m/s (height); infinite: at once. It starts
  /// from rest. A step from rest to 0.5 m/s pitched the Go1 0.21 rad at the trot's start;
  /// ramped at 1 m/s^2, 0.11 rad, as much as the steady trot.
  struct CommandRamp {
    double forward = kInfinity;
    double lateral = kInfinity;
    double yaw_rate = kInfinity;
    double height = kInfinity;
  } command_ramp;
  struct Push {
    double time = 0.0, duration = 0.0;
    Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< N, world frame, on the base
  };
  std::vector<Push> pushes;
  /// Straight steps across the x axis: each riser at x rises to its height (absolute) and the
  /// step runs on until the next. The simulation gets them as boxes, the MPC as steppable
  /// regions between the risers, `clearance` clear of each.
  struct Steps {
    struct Step {
      double x = 0.0, height = 0.0;
    };
    std::vector<Step> at;     ///< by increasing x
    double width = 2.0;       ///< m, across y, centred on 0
    double clearance = 0.04;  ///< m kept free on both sides of a riser
    double margin = 0.02;     ///< m footholds keep inside their region
  } steps;
  /// The real-time iteration (with the ocp_sqp backend): one full-step SQP iteration per
  /// cycle from the shifted previous plan, its QP started from the last cycle's
  /// multipliers, so a plan's violation is not yet small; only a diverging or non-finite
  /// one (above 10) is refused.
  void use_real_time_iteration();
  int log_every = 10;  ///< control steps between log rows
  /// When set and true (Ctrl-C), the run stops before its next control step, as a result.
  const std::atomic<bool>* interrupt = nullptr;
  /// When set, called at each MPC tick instead of the MPC's own update, with the MPC, the
  /// time, the measured state and the command in force; it updates the MPC (or not: a
  /// summary with `skipped`) and returns the update's summary. The Python package's
  /// galileo.mpc.run(controller=...). The preparation ahead (prepare_ahead) is then off.
  std::function<Mpc::Summary(Mpc&, double t, const std::vector<double>& x,
                             const Mpc::Command& command)>
      mpc_step;
  SimulationOptions();
};

/// The robot's MJCF with the steps as boxes in its world, as the simulation loads it. Throws
/// Error with MuJoCo's message if it does not load; the caller owns the model.
mjModel* load_model(const std::string& path, const SimulationOptions::Steps& steps);

/// The gait schedule's `terrain` for the steps: `regions` (each `vertices` in xy and a
/// `height`) between the risers, and the footholds' `margin`. Needs at least one step.
Config steps_terrain(const SimulationOptions::Steps& steps);

/// `current` moved towards `target` by at most rate * dt in each of forward, lateral,
/// yaw_rate and height, reaching it exactly. A NaN height (the home pose's) is taken at once,
/// as is the change to or from it. The heading stays current's.
Mpc::Command ramp_command(const Mpc::Command& current, const Mpc::Command& target,
                          const SimulationOptions::CommandRamp& ramp, double dt);

struct Distribution {
  double median = kNaN;
  double p95 = kNaN;
  double max = kNaN;
  static Distribution of(std::vector<double> v);
};

struct SimulationSummary {
  bool fell = false;
  bool interrupted = false;  ///< stopped by SimulationOptions::interrupt before its duration
  /// MuJoCo raised a warning that makes the rest meaningless (a non-finite state,
  /// acceleration or control, a full contact or constraint buffer): the run stopped there;
  /// `unstable` says which and when.
  std::string unstable;
  double requested_time = 0.0;         ///< SimulationOptions::duration
  bool completed = false;              ///< every step of requested_time was simulated
  double sim_time = 0.0;               ///< what was simulated
  double distance_m = 0.0;             ///< horizontal, start to end
  double path_length_m = 0.0;          ///< horizontal, along the base's path (every 0.05 s)
  double mean_forward_velocity = 0.0;  ///< along the start's heading
  double final_yaw_rad = 0.0;          ///< the base's heading at the end, in (-pi, pi]
  double turned_rad = 0.0;             ///< its change over the run, unwrapped (+: left)
  /// mpc_solve_ms: from measurement to plan (a prepared update's feedback alone);
  /// mpc_prepare_ms: the preparations those feedbacks used.
  Distribution mpc_solve_ms, mpc_prepare_ms, wbc_solve_ms;
  int mpc_updates = 0, mpc_failures = 0;
  int mpc_prepared = 0;          ///< updates that were feedbacks on a preparation
  int mpc_iterations = 0;        ///< the backend's iterations over all updates
  int mpc_inner_iterations = 0;  ///< its inner iterations (SolverSummary::inner_iterations)
  double mpc_backend_s = 0.0;  ///< the backend's wall time over all updates, preparations included
  double mpc_evaluation_s = 0.0;          ///< of which in the NLP's evaluations (SolverSummary)
  int wbc_failures = 0, wbc_relaxed = 0;  ///< QPs without a solution; torque limits relaxed
  double real_time_factor = 0.0;          ///< simulated time / wall time
  double min_base_height = 0.0, max_tilt = 0.0;  ///< m; rad of the base's z axis from vertical
  std::vector<double> max_foot_lift;             ///< per foot, m above its radius
  /// m: the least horizontal distance between two feet's sites (infinite with one foot). Soles
  /// closer than their width overlap: the robot's own geoms pass through each other.
  double min_foot_separation = kInfinity;
};

class LeggedSimulation {
 public:
  LeggedSimulation(PluginHost& host, SimulationOptions options);
  ~LeggedSimulation();
  LeggedSimulation(const LeggedSimulation&) = delete;
  LeggedSimulation& operator=(const LeggedSimulation&) = delete;

  /// Runs for options.duration (or until the robot falls). `status` gets a one-line state
  /// about every 0.1 s of simulated time; `log` gets the CSV (header first) when not null.
  SimulationSummary run(const std::function<void(const std::string&)>& status, std::string* log);

  const mjModel* model() const { return m_; }
  const mjData* data() const { return d_; }
  const Mpc& mpc() const { return *mpc_; }
  /// The MPC, to step it from a loop of one's own (the Python package's galileo.mpc.Mpc).
  Mpc& mpc() { return *mpc_; }
  /// What the closed loop measures for the MPC (Mpc::update's x_measured) at MuJoCo's
  /// generalized positions and velocities (nq and nv values): the simulation's state becomes
  /// that one. Throws Error for a wrong size or a value that is not finite.
  std::vector<double> planner_state(const std::vector<double>& qpos,
                                    const std::vector<double>& qvel);
  /// The same at the home keyframe, where run() starts.
  std::vector<double> initial_planner_state();

 private:
  struct Loop;
  // run()'s steps: the log's header, the commands, the MPC, the WBC, the statistics, a log row.
  void write_log_header(std::string* log) const;
  void apply_commands(Loop& l, double t, double dt);
  void mpc_tick(Loop& l, long long i, double t, double dt);
  void track(Loop& l, double t, double dt);
  void record(Loop& l);
  void write_log_row(const Loop& l, std::string* log) const;
  std::vector<double> measure();
  /// What the WBC tracks from the plan at t: x and u there, and (centroidal) x_ahead a
  /// control step later, whose kinematics give the velocities.
  void reference(const std::vector<double>& x, const std::vector<double>& u,
                 const std::vector<double>& x_ahead, const std::vector<bool>& stance,
                 WholeBodyController::Reference* ref);
  /// The centroidal plan's configuration into plan_data_ (mj_kinematics), and where it puts
  /// each contact's site.
  void plan_kinematics(const std::vector<double>& x, std::vector<Eigen::Vector3d>* feet);
  /// Frees the WBC and MuJoCo's objects (the destructor, or a constructor that throws).
  void release();
  /// The foot's body has a contact in MuJoCo (what a contact sensor or estimator reports).
  bool touching(int foot) const;

  PluginHost& host_;
  SimulationOptions options_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int base_ = 1;
  double mass_ = 0.0;
  Eigen::Vector3d com_b_;
  Eigen::Matrix3d inertia_b_inverse_;  // of the inertia about the CoM, base frame, home pose
  Eigen::VectorXd home_joints_;
  // A contact the MPC plans (a point foot or a sole) and the WBC points that hold it.
  struct Contact {
    int site = -1;
    bool flat = false;
    double half_length = 0.0, half_width = 0.0;  // of a sole, from its corners
    int inputs = 0;                              // offset of its force (or wrench) in u
    int first_point = 0, points = 1;             // its WBC points: 1, or 4 corners
    std::vector<Eigen::Vector3d> corners;        // in the sole's frame
  };
  int num_points() const;

  std::vector<Contact> contacts_;
  int contact_inputs_ = 0;  // all forces and wrenches
  bool centroidal_ = false;
  mjData* plan_data_ = nullptr;                 // the centroidal plan's kinematics
  std::vector<Eigen::Vector3d> planned_feet_;   // per contact, its site in the plan (logged)
  std::vector<Eigen::Vector3d> planned_ahead_;  // the same a control step later (centroidal)
  std::unique_ptr<WholeBodyController> wbc_;
  std::unique_ptr<Mpc> mpc_;
};

}  // namespace galileo::sim
