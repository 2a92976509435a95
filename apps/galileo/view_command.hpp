#pragma once

#include <string>

namespace galileo::app {

struct ViewArgs {
  std::string dir;   ///< a `galileo mpc --out` folder
  std::string out;   ///< the HTML file; empty: DIR/replay.html
  double rate = 50;  ///< Hz: frames kept from the 100 Hz log
};

/// `galileo view`: writes one self-contained HTML file that replays an mpc run in 3-D
/// (three.js, inlined): the robot's MuJoCo geometry posed by the log's qpos, the terrain,
/// the planned contact forces and, on request, the plan's feet and base. Throws Error for bad
/// input or a missing three.js.
int run_view(const ViewArgs& args);

}  // namespace galileo::app
