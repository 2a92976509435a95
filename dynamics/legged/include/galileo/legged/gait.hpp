#pragma once

// The `gait` schedule: a contact schedule becomes the phase sequence. From a centroidal
// model and a gait it writes one phase per contact mode with
//   - the centroidal dynamics, mesh and fixed duration;
//   - joint position limits (state bounds) and joint-rate limits (control bounds);
//   - swing feet unloaded and stance normal forces in [0, max_force] (control bounds);
//   - a legged_contact constraint: no slip and friction in stance, clearance in swing;
//   - on terrain with steppable regions, a region for every stance of every foot: the one
//     that holds the foot's nominal position (the home stance carried along the nominal base
//     path, at mid-stance; for a foot swinging at the start, the one it is aimed at), so
//     that choosing regions stays out of the NLP;
//   - a quadratic cost towards a nominal stance (base moving linearly from start to goal,
//     joints at home, weight-sharing forces, slow joints);
//   - the start state (at rest in the model's home pose, or a given state, e.g. the one an
//     MPC measured) and the goal (the start pose plus a displacement and a yaw, or a velocity
//     and a yaw rate held over the schedule; at rest there unless at_rest is false);
//   - a guess that interpolates the nominal motion.
// Gaits for four feet given in the order (front right, front left, rear right, rear left):
// stand, trot (diagonal pairs), pace (lateral pairs), bound (front, rear), pronk (all, then
// flight); for two feet (left, right): stand, walk (double support, left stance, double
// support, right stance); or an explicit list of stance sets by site name. Optional all-feet
// phases before (settle) and after (finish, e.g. a landing).
//
// The parameters are a GaitRequest: read_gait_request reads and checks a schedule's YAML
// into one, write_gait writes the problem text from one (a program may fill it directly).

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "galileo/legged/centroidal_model.hpp"
#include "galileo/core/config.hpp"
#include "galileo/core/constants.hpp"
#include "galileo/legged/terrain.hpp"

namespace galileo::legged {

/// Where the schedule starts: by default at rest in the model's home pose.
struct GaitStart {
  /// m: the base's position; NaN: the given state's, else the home keyframe's.
  Eigen::Vector3d position = Eigen::Vector3d::Constant(kNaN);
  /// rad: the heading; NaN: the given state's, else 0.
  double yaw = kNaN;
  /// rad: the nominal posture, one per joint; empty: the given state's (full kinematics),
  /// else the home keyframe's. An MPC's measured legs are mid-swing: as the posture they
  /// would lift the nominal feet with them, cycle after cycle.
  std::vector<double> joints;
  /// The whole start state (13 + joints, or 13 + 3 per foot for the rigid body), e.g. the
  /// one an MPC measured; empty: at rest in the nominal start.
  std::vector<double> state;
  /// The rigid body's given stance feet are put down on their ground (a measured foot may
  /// be in the air when its stance begins).
  bool feet_on_ground = false;
  /// m: per foot swinging at the start (contact index), the horizontal point it is aimed at
  /// (an MPC's last plan's landing): its next stance keeps that point's region.
  std::map<int, Eigen::Vector2d> swing_targets;
};

/// Where it ends, relative to the start.
struct GaitGoal {
  Eigen::Vector3d displacement = Eigen::Vector3d::Zero();  ///< m, world frame
  /// m/s: forward and lateral in the start's heading frame, held over the schedule (added
  /// to the displacement).
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  double yaw = 0.0;       ///< rad: the heading's change
  double yaw_rate = 0.0;  ///< rad/s, held over the schedule (added to yaw)
  bool at_rest = true;    ///< the final state at rest at the goal; false: free
};

/// The nominal cost's weights: absolute, in SI units squared inverse.
struct GaitWeights {
  double momentum = 1.0;       ///< the centroidal momentum towards the nominal path's
  double position = 100.0;     ///< the base's position towards the nominal path
  double orientation = 100.0;  ///< the base's quaternion towards the nominal heading
  /// Forces at 1e-2 rather than 1e-4: the lighter weight let forces chatter between
  /// collocation points and the Go1 pronk took 133 Ipopt iterations instead of 35.
  double force = 1e-2;
  double joints = 1.0;          ///< full kinematics: the joints towards the posture
  double joint_rate = 1e-2;     ///< full kinematics: the joint rates towards zero
  double foot_velocity = 1e-2;  ///< rigid body: the foot velocities towards zero
  /// The feet towards their footholds (the rigid body's feet are states; the full
  /// kinematics' a legged_feet cost); NaN: 1 for the rigid body, 0 (none) otherwise.
  double feet = kNaN;
};

/// Every parameter of the gait schedule, with its default.
struct GaitRequest {
  /// The dynamics spec every phase gets: type centroidal or single_rigid_body.
  Config dynamics;
  /// The dynamics is single_rigid_body: feet positions where centroidal has joints, feet
  /// velocities where it has joint rates.
  bool rigid_body = false;
  /// One cycle's stance sets, as contact indices (the spec's order of feet); named_gait
  /// gives the named ones.
  std::vector<std::vector<int>> gait;
  int cycles = 1;  ///< how often the cycle runs
  /// The most phases cycles x gait may make: a problem's size, and the schedule's text, grow
  /// with them (cycles: 1e5 of a 756-byte file ran out of memory).
  static constexpr int kMaxPhases = 1000;
  /// s: one duration for every phase, or a list repeated along the stance sets (e.g. the
  /// stance and flight times of a pronk).
  std::vector<double> phase_duration{0.3};
  double settle = 0.05;  ///< s: all feet down first; 0: no such phase
  double finish = 0.0;   ///< s: all feet down last (a landing); 0: no such phase
  /// s: how long the first phase had already run (an MPC's; the swing profile spans the
  /// whole contact phase).
  double first_phase_elapsed = 0.0;
  /// Phases are named phase<first_phase_number + k>: an MPC numbers them by its gait clock,
  /// so that a phase keeps its name from one horizon to the next.
  int first_phase_number = 0;
  int segments = 3;  ///< mesh segments per phase
  int degree = 3;    ///< collocation points per segment
  /// The controls' degree; unset: degree. With piecewise-linear joint rates the stance
  /// feet's no-slip conditions at d collocation points per segment over-determine the
  /// motion (every example then hit the iteration limit).
  std::optional<int> control_degree;
  GaitStart start;
  GaitGoal goal;
  /// m: the nominal base height; NaN: the start's.
  double height = kNaN;
  /// The nominal base height is the home keyframe's over the mean ground of the feet (it
  /// climbs with them on steps), instead of `height`.
  bool home_height = false;
  double friction = 0.7;               ///< the friction coefficient
  std::string cone = "pyramid";        ///< the friction cone: pyramid or smooth
  double clearance = 0.08;             ///< m: a swing's peak above its ground
  Terrain terrain;                     ///< flat ground at 0 by default
  double max_force = kNaN;             ///< N: a stance foot's force bound; NaN: twice the weight
  double joint_velocity_limit = 20.0;  ///< rad/s (full kinematics)
  double foot_velocity_limit = 5.0;    ///< m/s (rigid body)
  /// m: the rigid body's box on each foot about its home stance (3 half sizes); empty:
  /// legged_contact's default.
  std::vector<double> reach;
  GaitWeights weights;
};

/// The stance sets of one cycle of a named gait (stand, trot, pace, bound, pronk for four
/// feet; stand, walk for two); empty if the name is not known for that many feet.
std::vector<std::vector<int>> named_gait(const std::string& name, int feet);

/// The contact index of the foot at `site`, or -1.
int foot_index(const CentroidalModel& model, const std::string& site);

/// Reads and checks a schedule's parameters (the dynamics spec's type already checked);
/// errors name the offending node.
GaitRequest read_gait_request(const Config& params, const CentroidalModel& model);

/// The problem's text (phases and boundary constraints) for the request, on the model of
/// request.dynamics. Its nodes are located at `where` (the parameters', for the loader's
/// messages). Throws galileo::Error for a request that does not fit the model.
Config write_gait(const GaitRequest& request, const CentroidalModel& model,
                  const SourceLocation& where = {});

}  // namespace galileo::legged
