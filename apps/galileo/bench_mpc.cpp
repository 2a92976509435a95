// `galileo bench --suite mpc`: the Go1 trotting forward closed loop (MPC on the rigid body,
// WBC, MuJoCo), once per backend at two horizons and two meshes, and on the full
// kinematics: MPC and WBC solve times, real-time factor. ocp_sqp's modes run twice, back to
// back: with the QP's fixed variables eliminated (its default) and kept
// (qp_eliminate_fixed: false).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bench.hpp"
#include "bench_go1.hpp"
#include "galileo/core/output.hpp"

namespace galileo::app {
namespace {

// The MPC's model in the tables: the single rigid body, or the full kinematics.
const char* model_tag(const std::string& planner) {
  return planner == "centroidal" ? "full" : "srb";
}

struct Case {
  int phases, segments, degree;
  std::string planner = "single_rigid_body";
};

// One row: a backend, its mode and, for ocp_sqp, whether the QP's fixed variables go.
struct Variant {
  std::string backend, mode;
  bool eliminate = true;
  const char* fixed() const { return backend != "ocp_sqp" ? "-" : eliminate ? "elim" : "kept"; }
};

struct Row {
  double ms_per_it = 0.0, ms_per_kkt = 0.0, median_ms = 0.0;
};

// Converged SQP solves ("sqp"); for ocp_sqp also the real-time iteration, prepared ahead
// of its measurement ("rti") and whole after it ("rti-whole"), each with the fixed
// variables eliminated and kept.
std::vector<Variant> variants(const std::vector<std::string>& backends) {
  std::vector<Variant> out;
  for (const std::string& b : backends) {
    if (b != "ocp_sqp") {
      out.push_back({b, "sqp"});
      continue;
    }
    for (const char* mode : {"sqp", "rti", "rti-whole"})
      for (bool eliminate : {true, false}) out.push_back({b, mode, eliminate});
  }
  return out;
}

sim::SimulationSummary simulate(const Case& c, const Variant& v, const BenchArgs& args,
                                const std::string& examples) {
  sim::SimulationOptions o =
      go1_trot(examples, c.phases, c.segments, c.degree, c.planner, 1.0 * std::max(1, args.repeat));
  o.backend = v.backend;
  if (!args.derivatives.empty())
    o.solver.derivatives = derivative_strategy_from_string(args.derivatives);
  if (v.mode != "sqp") o.use_real_time_iteration();
  o.prepare_ahead = v.mode == "rti";
  if (v.backend == "ocp_sqp" && !v.eliminate)
    o.solver.backend_options.set("qp_eliminate_fixed", Config::scalar("false"));
  PluginHost host;
  sim::LeggedSimulation sim(host, o);
  return sim.run(nullptr, nullptr);
}

// Prints the row, appends its record, returns its times.
Row report(const Case& c, const Variant& v, const sim::SimulationSummary& s,
           std::vector<JsonRecord>* records) {
  // Variables of one horizon's NLP: (ndx + nu) per collocation point, about.
  const int vars = c.phases * c.segments * c.degree * (24 + 24);
  const double per_solve =
      s.mpc_updates > 0 ? static_cast<double>(s.mpc_iterations) / s.mpc_updates : 0.0;
  const double ms_per_it = s.mpc_iterations > 0 ? 1e3 * s.mpc_backend_s / s.mpc_iterations : 0.0;
  const int kkt = s.mpc_inner_iterations > 0 ? s.mpc_inner_iterations : s.mpc_iterations;
  const double ms_per_kkt = kkt > 0 ? 1e3 * s.mpc_backend_s / kkt : 0.0;
  const double share = s.mpc_backend_s > 0 ? 100.0 * s.mpc_evaluation_s / s.mpc_backend_s : 0.0;
  std::printf(
      "%-8s %-9s %-5s %-4s %-7.2f %-4d %-3d %5d %4s %6.3f %10.3f %8.3f %8.3f %7.3f %8.1f %6.3f "
      "%6.3f %6.1f %9.4f %8d %6.3f\n",
      v.backend.c_str(), v.mode.c_str(), v.fixed(), model_tag(c.planner), 0.25 * c.phases,
      c.segments, c.degree, vars, s.fell ? "yes" : "no", s.mean_forward_velocity,
      s.mpc_solve_ms.median, s.mpc_solve_ms.p95, s.mpc_solve_ms.max, s.mpc_prepare_ms.median,
      per_solve, ms_per_it, ms_per_kkt, share, s.wbc_solve_ms.median, s.mpc_failures,
      s.real_time_factor);
  std::fflush(stdout);
  records->push_back({{"backend", v.backend},
                      {"mode", v.mode},
                      {"fixed_variables", std::string(v.fixed())},
                      {"planner", c.planner},
                      {"horizon_s", 0.25 * c.phases},
                      {"segments_per_phase", static_cast<long long>(c.segments)},
                      {"degree", static_cast<long long>(c.degree)},
                      {"approx_variables", static_cast<long long>(vars)},
                      {"fell", std::string(s.fell ? "true" : "false")},
                      {"mean_forward_velocity", s.mean_forward_velocity},
                      {"mpc_median_ms", s.mpc_solve_ms.median},
                      {"mpc_p95_ms", s.mpc_solve_ms.p95},
                      {"mpc_max_ms", s.mpc_solve_ms.max},
                      {"iterations_per_solve", per_solve},
                      {"ms_per_iteration", ms_per_it},
                      {"ms_per_kkt_system", ms_per_kkt},
                      {"eval_share_percent", share},
                      {"mpc_prepare_median_ms", s.mpc_prepare_ms.median},
                      {"mpc_prepared", static_cast<long long>(s.mpc_prepared)},
                      {"wbc_median_ms", s.wbc_solve_ms.median},
                      {"wbc_p95_ms", s.wbc_solve_ms.p95},
                      {"mpc_updates", static_cast<long long>(s.mpc_updates)},
                      {"mpc_failures", static_cast<long long>(s.mpc_failures)},
                      {"real_time_factor", s.real_time_factor},
                      {"sim_time_s", s.sim_time}});
  return {ms_per_it, ms_per_kkt, s.mpc_solve_ms.median};
}

double ratio(double a, double b) { return b > 0 ? a / b : std::nan(""); }

}  // namespace

sim::SimulationOptions go1_trot(const std::string& examples, int phases, int segments, int degree,
                                const std::string& planner, double duration) {
  sim::SimulationOptions o;
  o.model = (std::filesystem::path(examples) / ".." / "models" / "go1" / "go1.xml")
                .lexically_normal()
                .string();
  o.feet = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};
  o.foot_radius = 0.023;
  o.gait = {{"FL_foot", "RR_foot"}, {"FR_foot", "RL_foot"}};
  o.phase_duration = 0.25;
  o.horizon_phases = phases;
  o.segments = segments;
  o.degree = degree;
  o.planner = planner;
  o.compute_delay = false;
  o.duration = duration;
  mpc::Mpc::Command forward;
  forward.forward = 0.5;
  sim::SimulationOptions::CommandAt at;
  at.command = forward;
  o.commands.push_back(at);
  return o;
}

int run_mpc_suite(const BenchArgs& args, const std::string& examples) {
  // Phases of 0.25 s: horizons of 0.5 s and 1.0 s; 2 or 3 segments of degree 3 per phase,
  // and the scenarios' mesh (2 segments of degree 2), also on the full kinematics.
  const std::vector<Case> cases = {{2, 2, 3}, {2, 3, 3}, {4, 2, 3},
                                   {4, 3, 3}, {2, 2, 2}, {2, 2, 2, "centroidal"}};
  const std::vector<Variant> rows = variants(args.backends);
  std::vector<JsonRecord> records;
  // mpc_*: from the measurement to the plan; prep_ms: the preparation before it (rti);
  // ms/kkt: the backend's time per Newton system (Ipopt's iterations, ocp_sqp's
  // interior-point iterations).
  std::printf(
      "%-8s %-9s %-5s %-4s %-7s %-4s %-3s %5s %4s %6s %10s %8s %8s %7s %8s %6s %6s %6s %9s %8s "
      "%6s\n",
      "backend", "mode", "fixed", "model", "horizon", "seg", "deg", "vars", "fell", "v_m_s",
      "mpc_med_ms", "mpc_p95", "mpc_max", "prep_ms", "it/solve", "ms/it", "ms/kkt", "eval%",
      "wbc_med_ms", "failures", "rtf");
  // Per case, each row's times, keyed "backend mode fixed": the ratios printed at the end.
  std::vector<std::map<std::string, Row>> times(cases.size());
  // Case by case, every variant back to back: the machine's slow and fast spells last tens
  // of seconds, and rows compared with each other should share one.
  for (std::size_t ci = 0; ci < cases.size(); ++ci)
    for (const Variant& v : rows)
      times[ci][v.backend + " " + v.mode + " " + v.fixed()] =
          report(cases[ci], v, simulate(cases[ci], v, args, examples), &records);
  auto has = [&](const char* b) {
    return std::find(args.backends.begin(), args.backends.end(), b) != args.backends.end();
  };
  if (has("ipopt") && has("ocp_sqp")) {
    std::printf("\nipopt / ocp_sqp (sqp), case by case:\n%-4s %-7s %-4s %-3s %11s %12s %13s\n",
                "model", "horizon", "seg", "deg", "per_kkt", "per_iteration", "median_cycle");
    for (std::size_t ci = 0; ci < cases.size(); ++ci) {
      const Row& ip = times[ci]["ipopt sqp -"];
      const Row& oc = times[ci]["ocp_sqp sqp elim"];
      std::printf("%-4s %-7.2f %-4d %-3d %11.2f %12.2f %13.2f\n", model_tag(cases[ci].planner),
                  0.25 * cases[ci].phases, cases[ci].segments, cases[ci].degree,
                  ratio(ip.ms_per_kkt, oc.ms_per_kkt), ratio(ip.ms_per_it, oc.ms_per_it),
                  ratio(ip.median_ms, oc.median_ms));
    }
  }
  if (has("ocp_sqp")) {
    std::printf(
        "\nocp_sqp, fixed variables kept / eliminated, case by case:\n"
        "%-4s %-7s %-4s %-3s %-9s %11s %13s\n",
        "model", "horizon", "seg", "deg", "mode", "per_kkt", "median_cycle");
    for (std::size_t ci = 0; ci < cases.size(); ++ci)
      for (const char* mode : {"sqp", "rti", "rti-whole"}) {
        const std::string key = std::string("ocp_sqp ") + mode;
        const Row& kept = times[ci][key + " kept"];
        const Row& elim = times[ci][key + " elim"];
        std::printf("%-4s %-7.2f %-4d %-3d %-9s %11.2f %13.2f\n", model_tag(cases[ci].planner),
                    0.25 * cases[ci].phases, cases[ci].segments, cases[ci].degree, mode,
                    ratio(kept.ms_per_kkt, elim.ms_per_kkt), ratio(kept.median_ms, elim.median_ms));
      }
  }
  if (!args.json.empty()) write_file_atomically(args.json, records_json(records));
  return 0;
}

}  // namespace galileo::app
