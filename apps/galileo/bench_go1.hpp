#pragma once

// The closed loop the mpc and ocp_qp suites run: the Go1 trotting forward at 0.5 m/s from
// standing in 0.25 s phases, plans applied at once (bench_mpc.cpp).

#include <string>

#include "galileo/sim/legged_simulation.hpp"

namespace galileo::app {

/// With the bundled Go1 model (found from `examples`, the bundled problem files' folder) and
/// the MPC's horizon: phases of it, segments per phase, their degree, the planner's model.
sim::SimulationOptions go1_trot(const std::string& examples, int phases, int segments, int degree,
                                const std::string& planner, double duration);

}  // namespace galileo::app
