#pragma once

// The reader of `galileo mpc` scenario files (docs/mpc.md), in a translation unit of its own
// so that the fuzz target (fuzz/) and the tests parse scenarios without the simulation.

#include <string>

#include "galileo/core/config.hpp"
#include "galileo/sim/legged_simulation.hpp"

namespace galileo::sim {

/// The scenario's options; relative model paths are taken from the folder of `path`. Bad
/// input throws galileo::Error at its place in the file. The `planner` keys are checked when
/// the MPC first writes its problem, the rest by the caller's root.check_all_used() after that.
SimulationOptions read_scenario(const std::string& path, const Config& root);

}  // namespace galileo::sim
