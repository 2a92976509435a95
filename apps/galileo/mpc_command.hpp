#pragma once

#include <atomic>
#include <string>

namespace galileo::app {

struct MpcArgs {
  std::string scenario;  // YAML file
  double duration = -1;  // s; negative: the scenario's
  std::string out;       // output folder; empty: results/<scenario name>
  bool quiet = false;
  bool plot = false;    // then `galileo plot` the outputs
  std::string backend;  // NLP backend; empty: the scenario's (default ocp_sqp)
  const std::atomic<bool>* interrupt = nullptr;  // Ctrl-C: stop, write the outputs, return 130
};

/// `galileo mpc`: runs a scenario closed-loop (MPC, whole-body controller, MuJoCo), prints a
/// status line, writes DIR/log.csv and DIR/summary.json. 0 if the robot did not fall, 130 if
/// interrupted.
int run_mpc(const MpcArgs& args);

}  // namespace galileo::app
