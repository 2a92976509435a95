// The `galileo` command line. The only translation unit that sees CLI11.
//
// Exit codes: 0 converged; 1 the solver did not converge (outputs are still written);
// 2 bad input or usage (nothing is solved); 3 out of memory; 128 + the signal's number when
// stopped by SIGINT (130), SIGTERM, SIGHUP or SIGPIPE (outputs written, status interrupted).
#include <signal.h>

#include <array>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>

#include <CLI/CLI.hpp>

#include "batch_command.hpp"
#include "bench.hpp"
#include "check_plugin_command.hpp"
#include "check_robot_command.hpp"
#include "mpc_command.hpp"
#include "plot_command.hpp"
#include "view_command.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/solve.hpp"
#include "galileo/core/solve_file.hpp"
#include "galileo/core/version.hpp"

namespace {

std::atomic<bool> g_interrupt{false};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_stop_signal(int sig) {
  if (g_signal == 0) g_signal = sig;
  g_interrupt.store(true);
}

// While a solve or an MPC run is alive, SIGINT, SIGTERM, SIGHUP and SIGPIPE stop it at its
// next iteration or control step; it then writes its outputs with status `interrupted`. A
// second SIGINT, SIGTERM or SIGHUP ends the process at once (SA_RESETHAND; its staging folder
// is removed by the next run). After SIGPIPE (`galileo solve ... | head`) writes to the
// closed pipe just fail.
class StopOnSignals {
 public:
  StopOnSignals() {
    for (std::size_t i = 0; i < kSignals.size(); ++i) {
      struct sigaction sa {};
      sa.sa_handler = on_stop_signal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = kSignals[i] == SIGPIPE ? 0 : SA_RESETHAND;
      sigaction(kSignals[i], &sa, &previous_[i]);
    }
  }
  ~StopOnSignals() {
    std::fflush(stdout);  // while SIGPIPE is still caught: exit() would flush into a closed pipe
    for (std::size_t i = 0; i < kSignals.size(); ++i)
      sigaction(kSignals[i], &previous_[i], nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  /// The exit code of a stopped run: 128 + the first signal's number.
  static int exit_code() { return 128 + (g_signal != 0 ? static_cast<int>(g_signal) : SIGINT); }

 private:
  static constexpr std::array<int, 4> kSignals{SIGINT, SIGTERM, SIGHUP, SIGPIPE};
  std::array<struct sigaction, 4> previous_{};
};

struct SolveArgs {
  std::string file;
  std::string backend;
  std::string derivatives;
  std::string out;
  std::vector<std::string> overrides;  // --set KEY=VALUE
  std::string guess;                   // --guess DIR
  bool quiet = false;
  bool verbose = false;
  bool plot = false;
};

// Prints one mesh-refinement pass (the CLI's progress line).
void print_mesh_pass(const galileo::MeshPass& m) {
  std::string mesh;
  for (std::size_t p = 0; p < m.segments.size(); ++p)
    mesh += (p ? ", " : "") + std::to_string(m.segments[p]) + " x " + std::to_string(m.degrees[p]);
  std::printf("mesh pass %d: %s: %s, objective %.12g, %d iterations, error estimate %.3g\n\n",
              m.pass, mesh.c_str(), galileo::to_string(m.summary.status).c_str(),
              m.summary.objective, m.summary.iterations, m.max_error);
  std::fflush(stdout);
}

int run_solve(const SolveArgs& a) {
  galileo::PluginHost host;
  galileo::ProblemFile pf = galileo::load_problem_file(a.file, host, a.overrides);
  if (!a.guess.empty()) {
    try {
      galileo::guess_from_run(pf.problem, a.guess);
    } catch (const galileo::Error& e) {
      throw galileo::Error(std::string("--guess: ") + e.what());
    }
  }
  if (a.plot && a.out.empty())
    throw galileo::Error("--plot needs --out: the figures are made from its files");
  std::optional<galileo::OutputFolder> out;  // made before solving, to fail before, not after
  if (!a.out.empty()) out.emplace(a.out);

  galileo::SolverOptions& opts = pf.solver;
  if (!a.derivatives.empty())
    opts.derivatives = galileo::derivative_strategy_from_string(a.derivatives);
  opts.verbosity = a.verbose ? 2 : (a.quiet ? 0 : 1);
  auto backend = galileo::make_file_backend(host, pf, a.backend, opts);
  const std::string& backend_name = a.backend.empty() ? pf.backend : a.backend;

  if (!a.quiet) {
    std::printf("galileo %s: %s, %zu phase(s), backend %s\n", GALILEO_VERSION,
                pf.problem.name.c_str(), pf.problem.phases.size(), backend_name.c_str());
    std::printf("%5s  %-15s %-9s %-9s %-7s %-9s %s\n", "iter", "objective", "inf_pr", "inf_du",
                "lg(mu)", "alpha", "time");
    std::fflush(stdout);  // before the transcription, which takes seconds on a large problem
    opts.on_iteration = [](const galileo::IterationInfo& it) {
      std::printf("%5d  %-15.8e %-9.2e %-9.2e %-7.1f %-9.2e %.3fs\n", it.iteration, it.objective,
                  it.primal_infeasibility, it.dual_infeasibility,
                  it.barrier_parameter > 0 ? std::log10(it.barrier_parameter) : 0.0, it.step_size,
                  it.elapsed_s);
      std::fflush(stdout);
      return true;
    };
  }
  opts.interrupt = &g_interrupt;
  const galileo::FileSolve solved = galileo::solve_problem_file(
      pf, *backend, opts,
      a.quiet ? std::function<void(const galileo::MeshPass&)>{} : print_mesh_pass);
  const galileo::SolveResult& r = solved.result;
  if (solved.refined) {
    if (!a.quiet) std::printf("Mesh refinement: %s\n", solved.refined->message.c_str());
    if (!solved.refined->reached)
      std::fprintf(stderr, "galileo: warning: mesh refinement: %s\n",
                   solved.refined->message.c_str());
  }

  if (!a.quiet) {
    std::printf("\n%s", r.summary.full_report().c_str());
    std::printf("Derivatives                %s\n", galileo::to_string(r.derivatives).c_str());
    if (r.scaling.applied)
      std::printf(
          "Scaling                    variables %.3g to %.3g, rows %.3g to %.3g, objective %.3g\n",
          r.scaling.min_variable, r.scaling.max_variable, r.scaling.min_row, r.scaling.max_row,
          r.scaling.objective);
    for (std::size_t p = 0; p < r.durations.size(); ++p)
      std::printf("Phase %-20s duration %.12g\n", pf.problem.phases[p].name.c_str(),
                  r.durations[p]);
    for (std::size_t i = 0; i < pf.problem.parameters.size() && i < r.trajectory.parameters.size();
         ++i)
      std::printf("Parameter %-16s %.12g\n", pf.problem.parameters[i].name.c_str(),
                  r.trajectory.parameters[i]);
    std::printf("Between the nodes          max violation %.3g%s%s\n",
                r.between_nodes.max_violation, r.between_nodes.where.empty() ? "" : ", ",
                r.between_nodes.where.c_str());
  } else {
    std::printf("%s\n", r.summary.brief_report().c_str());
  }
  if (out) {
    galileo::SolveOrigin origin;
    origin.problem_file = std::filesystem::absolute(a.file).lexically_normal().string();
    origin.overrides = pf.overrides;
    if (!a.guess.empty())
      origin.guess_from = std::filesystem::absolute(a.guess).lexically_normal().string();
    galileo::write_file_solve(*out, solved, pf.problem, origin);
    out->commit();
    if (!a.quiet)
      std::printf(
          "Wrote "
          "%s/"
          "{summary.json,trajectory.csv,trajectory_dense.csv,constraints.csv,bounds.csv%s%s%s%s}"
          "\n",
          a.out.c_str(), r.costates.empty() ? "" : ",costates.csv",
          galileo::integrals_csv(pf.problem, r.integrals).empty() ? "" : ",integrals.csv",
          pf.problem.parameters.empty() ? "" : ",parameters.csv",
          solved.refined ? ",mesh_history.json" : "");
  }
  if (a.plot) {
    galileo::app::PlotArgs figures;
    figures.dir = a.out;
    if (galileo::app::run_plot(figures) != 0) return 2;
  }
  if (r.summary.converged() && r.between_nodes.max_violation > opts.constraint_tolerance)
    std::fprintf(stderr,
                 "galileo: warning: between the collocation points the solution leaves its bounds "
                 "by %.3g (%s): the mesh may be too coarse for it (more segments, knots at the "
                 "corners, or a lower control_degree)\n",
                 r.between_nodes.max_violation, r.between_nodes.where.c_str());
  if (r.summary.status == galileo::SolverStatus::kInterrupted) return StopOnSignals::exit_code();
  if (!r.summary.converged()) {
    std::fprintf(stderr, "galileo: the solver did not converge: %s (%s)\n",
                 galileo::to_string(r.summary.status).c_str(), r.summary.message.c_str());
    return 1;
  }
  return 0;
}

int run_plugins(bool json) {
  galileo::PluginHost host;
  const auto plugins = host.list();
  if (json) {
    std::cout << galileo::plugins_json(plugins, host.problems(), host.search_path());
    return 0;
  }
  std::printf("%-20s %-20s %-10s %s\n", "kind", "name", "version", "path");
  for (const auto& p : plugins)
    std::printf("%-20s %-20s %-10s %s\n", p.kind.c_str(), p.name.c_str(), p.version.c_str(),
                p.path.c_str());
  std::printf("\nSearch path:\n");
  for (const auto& d : host.search_path()) std::printf("  %s\n", d.c_str());
  const auto problems = host.problems();
  if (!problems.empty()) {
    std::printf("\nRefused:\n");
    for (const auto& p : problems) std::printf("  %s\n", p.reason.c_str());
  }
  return 0;
}

// `galileo solve` and its options.
CLI::App* add_solve_command(CLI::App& app, SolveArgs& solve) {
  CLI::App* s = app.add_subcommand("solve", "solve a problem file");
  s->add_option("file", solve.file, "problem file (YAML)")->required();
  s->add_option("--backend", solve.backend, "NLP backend (overrides the file's 'backend')");
  s->add_option("--derivatives", solve.derivatives,
                "auto, taped or dense_forward (overrides the file's solver.derivatives)");
  s->add_option("--out", solve.out, "write summary.json and trajectory CSVs to this folder");
  s->add_option("--set", solve.overrides,
                "KEY=VALUE: override a key of the file (repeatable; e.g. phases[0].segments=40, "
                "solver.tolerance=1e-10, backend=nlopt)")
      ->allow_extra_args(false);
  s->add_option("--guess", solve.guess,
                "start from an earlier run: the --out folder of a galileo solve");
  s->add_flag("--quiet,-q", solve.quiet, "print only a one-line summary");
  s->add_flag("--verbose,-v", solve.verbose, "also print the backend's own log");
  s->add_flag("--plot", solve.plot, "then plot the outputs into OUT/plots (galileo plot)");
  return s;
}

// `galileo batch` and its options.
CLI::App* add_batch_command(CLI::App& app, galileo::app::BatchArgs& batch) {
  CLI::App* bt = app.add_subcommand(
      "batch", "solve every case of a sweep, over MPI under mpirun or srun (docs/batch.md)");
  bt->add_option("sweep", batch.sweep, "sweep file (YAML): problem(s), grid, cases, set");
  bt->add_option("--out", batch.out, "the batch folder (a rerun resumes it)")->required();
  bt->add_flag("--status", batch.status, "print how far the batch in --out is, and its results");
  bt->add_flag("--quiet,-q", batch.quiet, "print nothing but errors");
  return bt;
}

int run_batch_command(galileo::app::BatchArgs& batch) {
  if (!batch.status && batch.sweep.empty())
    throw galileo::Error("galileo batch needs a sweep file (or --status)");
  batch.interrupt = &g_interrupt;
  const StopOnSignals stop;
  const int rc = galileo::app::run_batch(batch);
  return rc == 130 ? StopOnSignals::exit_code() : rc;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Galileo: LGR pseudospectral trajectory optimization on manifolds"};
  app.set_version_flag("--version", GALILEO_VERSION);
  app.require_subcommand(1);

  SolveArgs solve;
  CLI::App* s = add_solve_command(app, solve);

  galileo::app::PlotArgs plot;
  CLI::App* pt = app.add_subcommand(
      "plot", "plot a solve or mpc run's outputs (SVG and PNG, with matplotlib)");
  pt->add_option("dir", plot.dir, "a galileo solve --out or galileo mpc --out folder")->required();
  pt->add_option("--out", plot.out, "folder for the figures (default: DIR/plots)");
  pt->add_option("--format", plot.format,
                 "comma-separated formats: svg, png, pdf (default: svg,png)");

  bool json = false;
  CLI::App* pl = app.add_subcommand("plugins", "list the plugins found on the search path");
  pl->add_flag("--json", json,
               "print {plugins: [{name, kind, version, path, description}], refused: [{path, "
               "reason}], search_path}");

  galileo::app::BenchArgs bench;
  CLI::App* b = app.add_subcommand("bench", "run a benchmark suite and print its table");
  b->add_option("--suite", bench.suite,
                "suite: classic, formulations, legged, derivatives, expressions, qp, ocp_qp or mpc")
      ->required();
  b->add_option("--backends", bench.backends, "comma-separated backends (default: ipopt)")
      ->delimiter(',');
  b->add_option("--json", bench.json, "also write the table as JSON to this file");
  b->add_option("--repeat", bench.repeat,
                "solves per configuration; times are medians (default 5)");
  b->add_option("--derivatives", bench.derivatives,
                "auto, taped or dense_forward for the solves of classic, legged and mpc (default: "
                "the files')");
  b->add_option("--examples", bench.examples, "folder of the problem files (default: installed)");
  b->add_option("--qps", bench.qps,
                "ocp_qp: a QP file (ocp_sqp's qp_dump) to time instead of the MPC's");

  galileo::app::BatchArgs batch;
  CLI::App* bt = add_batch_command(app, batch);

  galileo::app::CheckPluginArgs plugin;
  CLI::App* cp = app.add_subcommand(
      "check-plugin", "check a plugin (or every one in a library) against finite differences");
  cp->add_option("target", plugin.target, "a plugin name, or a library file")->required();
  cp->add_option("--kind", plugin.kind,
                 "only plugins of this kind: manifold, dynamics, running_cost, terminal_cost, "
                 "path_constraint");
  cp->add_option("--params", plugin.params, "the plugin's parameters (YAML map)");
  cp->add_option("--manifold", plugin.manifold,
                 "manifold spec for dynamics and terms (default: the dynamics' own)");
  cp->add_option("--dynamics", plugin.dynamics, "dynamics spec giving a term its phase (YAML)");
  cp->add_option("--samples", plugin.samples, "random points (default 10)");
  cp->add_option("--radius", plugin.radius, "tangent radius of points and steps (default 1)");
  cp->add_option("--tolerance", plugin.tolerance,
                 "relative, against central differences (default 1e-6)");
  cp->add_flag("--json", plugin.json, "print {failed, plugins: [{kind, name, checks}]}");

#ifdef GALILEO_HAVE_MPC
  galileo::app::MpcArgs mpc;
  CLI::App* mp = app.add_subcommand(
      "mpc", "run a legged scenario closed-loop: MPC, whole-body control, MuJoCo");
  mp->add_option("scenario", mpc.scenario, "scenario file (YAML, docs/mpc.md)")->required();
  mp->add_option("--duration", mpc.duration, "simulated seconds (default: the scenario's)");
  mp->add_option("--out", mpc.out, "output folder (default: results/<scenario>)");
  mp->add_option("--backend", mpc.backend,
                 "NLP backend of the MPC (overrides the scenario's mpc.backend)");
  mp->add_flag("--quiet,-q", mpc.quiet, "no live status line");
  mp->add_flag("--plot", mpc.plot, "then plot the outputs into OUT/plots (galileo plot)");

  galileo::app::ViewArgs view;
  CLI::App* vw =
      app.add_subcommand("view", "write a self-contained 3-D replay (HTML) of an mpc run");
  vw->add_option("dir", view.dir, "a galileo mpc --out folder")->required();
  vw->add_option("--out", view.out, "the HTML file (default: DIR/replay.html)");
  vw->add_option("--rate", view.rate,
                 "frames per second of simulated time kept from the log (default 50)");

  galileo::app::CheckRobotArgs robot;
  CLI::App* cr = app.add_subcommand(
      "check-robot",
      "check a robot model: masses, home keyframe, limits, feet on the ground, motors");
  cr->add_option("model", robot.model, "robot model (MJCF or URDF)")->required();
  cr->add_option("--feet", robot.feet, "comma-separated point-foot sites")->delimiter(',');
  cr->add_option("--radius", robot.radius, "the point feet's sphere radius (m, default 0)");
  cr->add_option("--soles", robot.soles, "comma-separated flat-sole sites")->delimiter(',');
  cr->add_option("--half-length", robot.half_length, "the soles' half length (m)");
  cr->add_option("--half-width", robot.half_width, "the soles' half width (m)");
  cr->add_flag("--json", robot.json, "print {model, robot, checks: [{name, result, detail}], ...}");
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    // Given empty, --out would silently write nothing (solve) or the default folder (mpc).
    for (auto [sub, out] : {
             std::pair<CLI::App*, const std::string*>{s, &solve.out},
             {bt, &batch.out},
#ifdef GALILEO_HAVE_MPC
             {mp, &mpc.out},
#endif
         })
      if (sub->parsed() && sub->count("--out") > 0 && out->empty())
        throw galileo::Error("--out needs a folder name");
    if (s->parsed()) {
      const StopOnSignals stop;
      return run_solve(solve);
    }
    if (pl->parsed()) return run_plugins(json);
    if (pt->parsed()) return galileo::app::run_plot(plot);
    if (b->parsed()) return galileo::app::run_bench(bench);
    if (cp->parsed()) return galileo::app::run_check_plugin(plugin);
    if (bt->parsed()) return run_batch_command(batch);
#ifdef GALILEO_HAVE_MPC
    if (mp->parsed()) {
      mpc.duration_given = mp->count("--duration") > 0;
      mpc.interrupt = &g_interrupt;
      const StopOnSignals stop;
      const int rc = galileo::app::run_mpc(mpc);
      return rc == 130 ? StopOnSignals::exit_code() : rc;
    }
    if (vw->parsed()) return galileo::app::run_view(view);
    if (cr->parsed()) return galileo::app::run_check_robot(robot);
#endif
  } catch (const galileo::Error& e) {
    std::fprintf(stderr, "galileo: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // Not bad input: the estimates that refuse oversized problems up front missed this one.
    std::fprintf(stderr,
                 "galileo: out of memory (set GALILEO_MEMORY_LIMIT_GB to what this process may "
                 "use, and problems estimated larger are refused before they are built)\n");
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "galileo: internal error: %s\n", e.what());
    return 2;
  }
  return 2;
}
