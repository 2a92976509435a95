#pragma once

// Checks of a robot model that the loader cannot make (MuJoCo compiles a model whose feet
// are under the floor): what the planner, the whole-body controller and the simulation
// assume of it. `galileo check-robot` prints them; the legged dynamics refuse a model that
// fails one (docs/porting-a-robot.md).

#include <string>
#include <vector>

#include "galileo/legged/robot_model.hpp"

namespace galileo::legged {

struct RobotCheckOptions {
  /// A contact this far (m) above or below the ground at home is off it; a flat sole tilted
  /// more than ground_tilt (rad) too. Below the ground (or tilted) fails; above it warns.
  double ground_tolerance = 0.005;
  double ground_tilt = 0.02;
  /// As strict as the MuJoCo closed loop: it starts from the home keyframe with the feet
  /// on the ground and drives every joint by torque, so what only warns offline fails (no
  /// home, feet above the ground, a joint without a torque motor).
  bool closed_loop = false;
};

/// One check: its name, its result and what it found, with the numbers.
struct RobotCheck {
  enum class Result { kPass, kWarn, kFail };
  std::string name;
  Result result = Result::kPass;
  std::string detail;
};

/// The checks, in order: masses and inertias, the home keyframe, joint limits around home,
/// contacts on the ground at home, motors.
std::vector<RobotCheck> check_robot(const RobotModel& robot, const RobotCheckOptions& options = {});

/// "pass", "warn" or "fail".
const char* to_string(RobotCheck::Result r);

/// The failed checks' details, one line each ("name: detail"); empty when none failed.
std::string failures(const std::vector<RobotCheck>& checks);

}  // namespace galileo::legged
