// `galileo mpc SCENARIO.yaml`: a scenario file (docs/mpc.md) run by galileo::sim's ScenarioRun,
// its outputs written and its result printed.
#include "mpc_command.hpp"

#include <cstdio>
#include <filesystem>

#include "galileo/core/config.hpp"
#include "galileo/core/output.hpp"
#include "galileo/sim/scenario_run.hpp"
#include "plot_command.hpp"

namespace galileo::app {

namespace fs = std::filesystem;

int run_mpc(const MpcArgs& args) {
  const Config root = Config::from_yaml_file(args.scenario);
  sim::ScenarioOverrides overrides;
  if (args.duration_given) overrides.duration = args.duration;
  overrides.backend = args.backend;
  overrides.interrupt = args.interrupt;
  PluginHost host;
  sim::ScenarioRun run(host, args.scenario, root, overrides);
  const std::string& name = run.name();
  const std::string out = args.out.empty() ? (fs::path("results") / name).string() : args.out;
  OutputFolder folder(out);  // before the run: a folder it may not replace fails now
  const sim::ScenarioResult r = run.run([&](const std::string& line) {
    if (!args.quiet) {
      std::printf("\r%s", line.c_str());
      std::fflush(stdout);
    }
  });
  if (!args.quiet) std::printf("\n");
  folder.write("log.csv", r.log_csv);
  folder.write("summary.json", r.summary_json);
  folder.commit();
  const sim::SimulationSummary& s = r.summary;
  char prepared[96] = "";
  if (s.mpc_prepared > 0)
    std::snprintf(prepared, sizeof prepared, " after %.1f ms of preparation (%d of %d updates)",
                  s.mpc_prepare_ms.median, s.mpc_prepared, s.mpc_updates);
  const std::string& status = r.status;
  std::printf(
      "%s: %s after %.2f s of %.2f, %.3f m (%.3f m along its path) at %.3f m/s forward, turned "
      "%.2f rad to a yaw of %.2f; MPC median %.1f ms (p95 %.1f)%s, %d failures; WBC median "
      "%.3f ms; real-time factor %.3f\nwrote %s/{log.csv,summary.json}\n",
      name.c_str(), status.c_str(), s.sim_time, s.requested_time, s.distance_m, s.path_length_m,
      s.mean_forward_velocity, s.turned_rad, s.final_yaw_rad, s.mpc_solve_ms.median,
      s.mpc_solve_ms.p95, prepared, s.mpc_failures, s.wbc_solve_ms.median, s.real_time_factor,
      out.c_str());
  if (!s.unstable.empty())
    std::fprintf(stderr, "galileo: the run stopped: %s\n", s.unstable.c_str());
  if (args.plot) {
    PlotArgs figures;
    figures.dir = out;
    if (run_plot(figures) != 0) return 2;
  }
  return sim::exit_code(r);
}

}  // namespace galileo::app
