#pragma once

#include <atomic>
#include <string>

namespace galileo::app {

struct MpcArgs {
  std::string scenario;         // YAML file
  double duration = 0;          // s, when duration_given; else the scenario's
  bool duration_given = false;  // --duration was on the command line
  std::string out;              // output folder; empty: results/<scenario name>
  bool quiet = false;
  bool plot = false;    // then `galileo plot` the outputs
  std::string backend;  // NLP backend; empty: the scenario's (default ocp_sqp)
  const std::atomic<bool>* interrupt = nullptr;  // Ctrl-C: stop, write the outputs, return 130
};

/// `galileo mpc`: runs a scenario closed-loop (MPC, whole-body controller, MuJoCo), prints a
/// status line, writes DIR/log.csv and DIR/summary.json. 0 if it simulated its whole duration
/// without falling, 1 if it fell or MuJoCo's simulation went unstable, 130 if interrupted.
int run_mpc(const MpcArgs& args);

}  // namespace galileo::app
