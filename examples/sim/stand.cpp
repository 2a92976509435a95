// Runs a `galileo mpc` scenario's closed loop (MPC, whole-body controller, MuJoCo) through
// galileo::sim, without the galileo command line:  stand SCENARIO.yaml [SECONDS]
// Exit status 0 when the robot stood the whole time with every MPC update solved.
#include <galileo/core/error.hpp>
#include <galileo/core/plugin_host.hpp>
#include <galileo/sim/legged_simulation.hpp>
#include <galileo/sim/scenario_file.hpp>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: stand SCENARIO.yaml [SECONDS]\n");
    return 2;
  }
  try {
    const galileo::Config root = galileo::Config::from_yaml_file(argv[1]);
    galileo::sim::SimulationOptions options = galileo::sim::read_scenario(argv[1], root);
    if (argc == 3) options.duration = std::stod(argv[2]);
    options.compute_delay = false;  // the plan applies at once: the run is deterministic
    galileo::PluginHost host;
    galileo::sim::LeggedSimulation simulation(host, options);
    root.check_all_used();
    const galileo::sim::SimulationSummary s = simulation.run([](const std::string&) {}, nullptr);
    const bool stood = !s.fell && s.mpc_failures == 0 && s.sim_time >= options.duration - 1e-9;
    std::printf(
        "%s after %.2f s: base height >= %.3f m, tilt <= %.3f rad, %d MPC updates, %d failed\n",
        stood ? "stood" : "did not stand", s.sim_time, s.min_base_height, s.max_tilt, s.mpc_updates,
        s.mpc_failures);
    return stood ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stand: %s\n", e.what());
    return 2;
  }
}
