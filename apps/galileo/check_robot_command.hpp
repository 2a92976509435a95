#pragma once

#include <string>
#include <vector>

namespace galileo::app {

struct CheckRobotArgs {
  std::string model;               ///< MJCF or URDF file
  std::vector<std::string> feet;   ///< point-foot sites
  double radius = 0.0;             ///< their spheres' radius (m)
  std::vector<std::string> soles;  ///< flat-sole sites
  double half_length = 0.0, half_width = 0.0;
  bool json = false;
};

/// `galileo check-robot`: loads a robot model with the named contacts and prints
/// galileo::legged::check_robot's table (or JSON), as strict as the MuJoCo closed loop
/// (torque motors required). Returns 0 when nothing failed, 1 otherwise; throws Error for
/// bad input.
int run_check_robot(const CheckRobotArgs& args);

}  // namespace galileo::app
