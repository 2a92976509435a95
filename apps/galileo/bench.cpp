// `galileo bench --suite NAME --backends a,b`: tables a person can compare.
//   classic:      bundled problems with analytic optima, on each backend.
//   formulations: Lie-group problems with each transcription of the state (tangent exact,
//                 tangent first-order, the normalized baseline), measured against closed forms.
//   legged:       the offline legged examples with each Hessian strategy (exact,
//                 gauss-newton, limited-memory).
//   derivatives:  the transcription's evaluations per model and derivative strategy
//                 (bench_derivatives.cpp).
//   qp:           the whole-body controller's dense QP solver on random strictly convex QPs
//                 of the controller's sizes (solve-time distribution).
//   mpc:          the Go1 trotting forward closed-loop (MPC on the rigid body, WBC, MuJoCo),
//                 once per backend at two horizons and two meshes, and on the full
//                 kinematics: MPC and WBC solve times, real-time factor.
// Every configuration is solved --repeat times; times are medians, the rest is from the
// first run (solves are deterministic).
#include "bench.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <random>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"
#include "galileo/core/problem_file.hpp"
#include "galileo/core/solve.hpp"
#include "galileo/qp/dense_qp.hpp"
#ifdef GALILEO_HAVE_MPC
#include "galileo/sim/legged_simulation.hpp"
#include "galileo/core/constants.hpp"
#endif

namespace galileo::app {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// A record's own fields, then what every solve reports.
JsonRecord with_summary(JsonRecord record, const SolverSummary& s) {
  record.insert(record.end(), {{"status", to_string(s.status)},
                               {"objective", s.objective},
                               {"max_violation", s.max_constraint_violation},
                               {"iterations", static_cast<long long>(s.iterations)},
                               {"wall_time_s", s.wall_time_s},
                               {"eval_time_s", s.evaluation_time_s},
                               {"solver_time_s", s.solver_time_s},
                               {"n_variables", static_cast<long long>(s.n_variables)},
                               {"n_constraints", static_cast<long long>(s.n_constraints)}});
  return record;
}

// Solves `repeat` times; the result of the first solve with median times.
SolveResult timed_solve(const Problem& p, NlpBackend& backend, const SolverOptions& o, int repeat,
                        int dense) {
  std::vector<double> wall, eval, solver;
  SolveResult first;
  for (int i = 0; i < std::max(1, repeat); ++i) {
    SolveResult r = solve_problem(p, backend, o, dense);
    wall.push_back(r.summary.wall_time_s);
    eval.push_back(r.summary.evaluation_time_s);
    solver.push_back(r.summary.solver_time_s);
    if (i == 0) first = std::move(r);
  }
  first.summary.wall_time_s = median(wall);
  first.summary.evaluation_time_s = median(eval);
  first.summary.solver_time_s = median(solver);
  return first;
}

// ---- classic ----

struct Reference {
  std::string example;
  double objective;
  std::string source;
};

const std::vector<Reference> kClassic = {
    {"brachistochrone", 0.824759143157, "analytic cycloid"},
    {"bryson_denham", 4.0, "Bryson and Ho 1975, 4 / (9 l)"},
    {"lqr_fixed_end", 0.510461418068826, "analytic"},
    {"interior_point", 0.9205314415, "PSOPT (MISER3), analytic"},
    {"two_phase_jump", 1.75, "analytic (examples/two_phase_jump.yaml)"},
    {"hypersensitive", 1.3308069049, "Rao and Mease, closed form"},
};

int run_classic(const BenchArgs& args, const std::string& examples) {
  PluginHost host;
  std::vector<JsonRecord> records;
  std::printf("%-16s %-7s %-15s %-16s %-9s %-9s %5s %10s %10s %10s\n", "problem", "backend",
              "status", "objective", "rel_error", "max_viol", "iter", "wall_ms", "eval_ms",
              "solver_ms");
  for (const Reference& ref : kClassic) {
    for (const std::string& name : args.backends) {
      ProblemFile pf = load_problem_file(examples + "/" + ref.example + ".yaml", host);
      auto backend = host.make_backend(name, Config::map());
      SolverOptions opts = pf.solver;
      if (name != pf.backend) opts.backend_options = Config::map();  // options are per backend
      if (!args.derivatives.empty())
        opts.derivatives = derivative_strategy_from_string(args.derivatives);
      const SolveResult r = timed_solve(pf.problem, *backend, opts, args.repeat, 10);
      const SolverSummary& s = r.summary;
      const double rel = std::fabs(s.objective - ref.objective) / std::fabs(ref.objective);
      std::printf("%-16s %-7s %-15s %-16.10g %-9.2e %-9.2e %5d %10.2f %10.2f %10.2f\n",
                  ref.example.c_str(), name.c_str(), to_string(s.status).c_str(), s.objective, rel,
                  s.max_constraint_violation, s.iterations, 1e3 * s.wall_time_s,
                  1e3 * s.evaluation_time_s, 1e3 * s.solver_time_s);
      records.push_back(with_summary({{"problem", ref.example},
                                      {"backend", name},
                                      {"reference", ref.objective},
                                      {"rel_error", rel},
                                      {"reference_source", ref.source}},
                                     s));
    }
  }
  if (!args.json.empty()) write_file_atomically(args.json, records_json(records));
  return 0;
}

// ---- formulations ----

// Attitude error (rad) between two unit quaternions: |b (-) a| on so3.
double angle_between(const Manifold& so3, const double* a, const double* b) {
  double d[3];
  so3.minus(b, a, d);
  return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

// Torque-free symmetric top (I_t = 1, I_a = 2) from the identity with w0 = (0.3, 0, 0.6):
// R(t) = Exp(w_p t h^) Exp(w_s t e_z), w_p = |h| / I_t, w_s = w_z (I_t - I_a) / I_t
// (tests/accuracy/rigid_body_test.cpp checks it against RK4).
std::array<double, 4> top_attitude(const Manifold& so3, double t) {
  const double hn = std::sqrt(0.09 + 1.44), wp = hn, ws = -0.6;
  const double precession[3] = {wp * t * 0.3 / hn, 0.0, wp * t * 1.2 / hn},
               spin[3] = {0, 0, ws * t};
  double a[4], b[4];
  std::array<double, 4> q;
  so3.exp(precession, a);
  so3.exp(spin, b);
  so3.compose(a, b, q.data());
  return q;
}

struct FormulationCase {
  std::string name;
  std::string example;
  std::string accuracy_metric;
  std::function<double(const SolveResult&)> error;  // against the known answer
};

std::vector<FormulationCase> formulation_cases(std::shared_ptr<const Manifold> so3) {
  const double slew_star = 12 * 9 * std::pow(5 * M_PI / 3, 2) / 8;  // see attitude_slew.yaml
  return {
      {"attitude_slew_300deg", "attitude_slew", "relative objective error",
       [slew_star](const SolveResult& r) {
         return std::fabs(r.summary.objective - slew_star) / slew_star;
       }},
      {"torque_free_top", "torque_free_body", "final attitude error (rad)",
       [so3](const SolveResult& r) {
         const auto& x = r.trajectory.phases[0].x.back();
         return angle_between(*so3, x.data(), top_attitude(*so3, 3.0).data());
       }},
      {"free_flyer_drift", "free_flyer_drift", "final pose error (rad + m)",
       [so3](const SolveResult& r) {
         const auto& x = r.trajectory.phases[0].x.back();
         // The centre moves at the constant world velocity (0.5, 0.2, 0).
         const double dp = std::hypot(x[0] - 1.5, x[1] - 0.6, x[2]);
         return dp + angle_between(*so3, x.data() + 3, top_attitude(*so3, 3.0).data());
       }},
  };
}

// Largest | |q| - 1 | over the dense samples, from the manifolds' ambient equalities
// c = |q|^2 - 1.
double unit_norm_error(const SolveResult& r, const Problem& p) {
  double worst = 0;
  for (std::size_t k = 0; k < r.dense.phases.size(); ++k) {
    const Manifold& m = *p.phases[k].manifold;
    std::vector<double> c(m.num_ambient_constraints());
    for (const auto& x : r.dense.phases[k].x) {
      m.ambient_constraints(x.data(), c.data());
      for (double ci : c) worst = std::max(worst, std::fabs(std::sqrt(1 + ci) - 1));
    }
  }
  return worst;
}

int equality_count(const Problem& p) {
  LgrTranscription nlp(p);
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  std::vector<double> xl(n), xu(n), gl(m), gu(m);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  int eq = 0;
  for (int j = 0; j < m; ++j) eq += gl[j] == gu[j];
  return eq;
}

std::string ode_name(TangentOde o) {
  switch (o) {
    case TangentOde::kExact:
      return "exact";
    case TangentOde::kFirstOrder:
      return "first_order";
    case TangentOde::kNormalized:
      return "normalized";
  }
  return "?";
}

int run_formulations(const BenchArgs& args, const std::string& examples) {
  PluginHost host;
  const std::shared_ptr<const Manifold> so3 =
      host.make_manifold(Config::from_yaml_string("so3"), {});
  std::vector<JsonRecord> records;
  std::printf("%-21s %-7s %-12s %-10s %5s %5s %5s %9s %9s %10s %10s\n", "problem", "backend",
              "formulation", "status", "vars", "eqs", "iter", "wall_ms", "eval_ms", "error",
              "|q|-1");
  for (const FormulationCase& c : formulation_cases(so3)) {
    for (const std::string& name : args.backends) {
      for (TangentOde ode :
           {TangentOde::kExact, TangentOde::kFirstOrder, TangentOde::kNormalized}) {
        ProblemFile pf = load_problem_file(examples + "/" + c.example + ".yaml", host);
        for (Phase& ph : pf.problem.phases) ph.tangent_ode = ode;
        auto backend = host.make_backend(name, Config::map());
        const SolveResult r = timed_solve(pf.problem, *backend, pf.solver, args.repeat, 20);
        const SolverSummary& s = r.summary;
        const double err = c.error(r), norm_err = unit_norm_error(r, pf.problem);
        const int eqs = equality_count(pf.problem);
        std::printf("%-21s %-7s %-12s %-10s %5d %5d %5d %9.2f %9.2f %10.2e %10.2e\n",
                    c.name.c_str(), name.c_str(), ode_name(ode).c_str(),
                    to_string(s.status).c_str(), s.n_variables, eqs, s.iterations,
                    1e3 * s.wall_time_s, 1e3 * s.evaluation_time_s, err, norm_err);
        records.push_back(with_summary({{"problem", c.name},
                                        {"backend", name},
                                        {"formulation", ode_name(ode)},
                                        {"n_equality_constraints", static_cast<long long>(eqs)},
                                        {"accuracy_metric", c.accuracy_metric},
                                        {"error", err},
                                        {"unit_norm_error", norm_err}},
                                       s));
      }
    }
  }
  if (!args.json.empty()) write_file_atomically(args.json, records_json(records));
  return 0;
}

// ---- legged ----

const std::vector<std::string> kLegged = {"go1_trot_in_place",    "go1_trot_forward",
                                          "go1_trot_forward_srb", "go1_pronk",
                                          "go1_step_climb",       "humanoid_walk"};

int run_legged(const BenchArgs& args, const std::string& examples) {
  PluginHost host;
  std::vector<JsonRecord> records;
  std::printf("%-18s %-7s %-14s %-15s %6s %6s %5s %9s %9s %6s %9s %8s %14s\n", "problem", "backend",
              "hessian", "status", "vars", "cons", "iter", "wall_s", "eval_s", "eval%", "solver_s",
              "ms/iter", "objective");
  for (const std::string& example : kLegged) {
    for (const std::string& name : args.backends) {
      for (HessianStrategy h : {HessianStrategy::kExact, HessianStrategy::kGaussNewton,
                                HessianStrategy::kLimitedMemory}) {
        ProblemFile pf = load_problem_file(examples + "/" + example + ".yaml", host);
        auto backend = host.make_backend(name, Config::map());
        SolverOptions opts = pf.solver;
        if (name != pf.backend) opts.backend_options = Config::map();
        opts.hessian = h;
        if (!args.derivatives.empty())
          opts.derivatives = derivative_strategy_from_string(args.derivatives);
        std::string why;
        if (!backend->validate(opts, &why)) {
          std::printf("%-18s %-7s %-14s not available: %s\n", example.c_str(), name.c_str(),
                      to_string(h).c_str(), why.c_str());
          continue;
        }
        const SolveResult r = timed_solve(pf.problem, *backend, opts, args.repeat, 1);
        const SolverSummary& s = r.summary;
        const double per_iter = s.iterations > 0 ? 1e3 * s.wall_time_s / s.iterations : 0.0;
        const double share = s.wall_time_s > 0
                                 ? 100.0 * s.evaluation_time_s / (s.wall_time_s + s.prepare_time_s)
                                 : 0.0;
        std::printf("%-18s %-7s %-14s %-15s %6d %6d %5d %9.2f %9.2f %6.1f %9.2f %8.1f %14.8g\n",
                    example.c_str(), name.c_str(), to_string(h).c_str(),
                    to_string(s.status).c_str(), s.n_variables, s.n_constraints, s.iterations,
                    s.wall_time_s, s.evaluation_time_s, share, s.solver_time_s, per_iter,
                    s.objective);
        std::fflush(stdout);
        records.push_back(with_summary({{"problem", example},
                                        {"backend", name},
                                        {"hessian", to_string(h)},
                                        {"eval_share_percent", share}},
                                       s));
      }
    }
  }
  if (!args.json.empty()) write_file_atomically(args.json, records_json(records));
  return 0;
}

// ---- qp ----

// Sizes of the controller's QP: joint accelerations and contact forces as variables, the
// floating base and stance feet as equalities, friction and torque limits as inequalities.
struct QpSize {
  std::string name;
  int n, n_eq, n_in;
};

int run_qp(const BenchArgs& args) {
  const std::vector<QpSize> sizes = {{"go1_trot (2 stance feet)", 18 + 6, 6 + 6, 8 + 24},
                                     {"go1_stand (4 stance feet)", 18 + 12, 6 + 12, 16 + 24},
                                     {"humanoid (2 soles)", 18 + 12, 6 + 12, 2 * 11 + 24}};
  const int samples = 200 * std::max(1, args.repeat);
  std::vector<JsonRecord> records;
  std::printf("%-28s %4s %5s %5s %8s %10s %10s %10s %8s\n", "size", "n", "n_eq", "n_in", "solved",
              "median_us", "p95_us", "max_us", "active");
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unif(0, 1);
  for (const QpSize& q : sizes) {
    qp::DenseQp solver(q.n, q.n_eq, q.n_in);
    Eigen::VectorXd x;
    std::vector<double> us;
    double active = 0;
    for (int k = 0; k < samples; ++k) {
      // Strictly convex, feasible by construction (a point x_f satisfies everything).
      const Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(q.n, q.n, [&] { return normal(rng); });
      const Eigen::MatrixXd H = M.transpose() * M + 0.1 * Eigen::MatrixXd::Identity(q.n, q.n);
      const Eigen::VectorXd g = Eigen::VectorXd::NullaryExpr(q.n, [&] { return 3 * normal(rng); });
      const Eigen::VectorXd xf = Eigen::VectorXd::NullaryExpr(q.n, [&] { return normal(rng); });
      const Eigen::MatrixXd A =
          Eigen::MatrixXd::NullaryExpr(q.n_eq, q.n, [&] { return normal(rng); });
      const Eigen::VectorXd b = A * xf;
      const Eigen::MatrixXd C =
          Eigen::MatrixXd::NullaryExpr(q.n_in, q.n, [&] { return normal(rng); });
      const Eigen::VectorXd lo =
          C * xf - Eigen::VectorXd::NullaryExpr(q.n_in, [&] { return unif(rng); });
      const Eigen::VectorXd hi = Eigen::VectorXd::Constant(q.n_in, kInfinity);
      const auto t0 = std::chrono::steady_clock::now();
      const qp::DenseQp::Summary s = solver.solve(H, g, A, b, C, lo, hi, &x);
      const auto t1 = std::chrono::steady_clock::now();
      if (s.status != qp::DenseQp::Status::kSolved) continue;
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      active += s.active - q.n_eq;
    }
    std::sort(us.begin(), us.end());
    const double med = median(us), p95 = us[us.size() * 95 / 100], mx = us.back();
    std::printf("%-28s %4d %5d %5d %8zu %10.1f %10.1f %10.1f %8.1f\n", q.name.c_str(), q.n, q.n_eq,
                q.n_in, us.size(), med, p95, mx, active / us.size());
    records.push_back({{"size", q.name},
                       {"n", static_cast<long long>(q.n)},
                       {"n_eq", static_cast<long long>(q.n_eq)},
                       {"n_in", static_cast<long long>(q.n_in)},
                       {"samples", static_cast<long long>(samples)},
                       {"solved", static_cast<long long>(us.size())},
                       {"median_us", med},
                       {"p95_us", p95},
                       {"max_us", mx},
                       {"mean_active_inequalities", active / us.size()}});
  }
  if (!args.json.empty()) write_file_atomically(args.json, records_json(records));
  return 0;
}

// ---- mpc ----

#ifdef GALILEO_HAVE_MPC
// The MPC's model in the tables: the single rigid body, or the full kinematics.
const char* model_tag(const std::string& planner) {
  return planner == "centroidal" ? "full" : "srb";
}

int run_mpc_suite(const BenchArgs& args, const std::string& examples) {
  struct Case {
    int phases, segments, degree;
    std::string planner = "single_rigid_body";
  };
  // Phases of 0.25 s: horizons of 0.5 s and 1.0 s; 2 or 3 segments of degree 3 per phase,
  // and the scenarios' mesh (2 segments of degree 2), also on the full kinematics.
  const std::vector<Case> cases = {{2, 2, 3}, {2, 3, 3}, {4, 2, 3},
                                   {4, 3, 3}, {2, 2, 2}, {2, 2, 2, "centroidal"}};
  const double seconds = 1.0 * std::max(1, args.repeat);
  std::vector<JsonRecord> records;
  // mpc_*: from the measurement to the plan; prep_ms: the preparation before it (rti);
  // ms/kkt: the backend's time per Newton system (Ipopt's iterations, ocp_sqp's
  // interior-point iterations).
  std::printf(
      "%-8s %-9s %-4s %-7s %-4s %-3s %5s %4s %6s %10s %8s %8s %7s %8s %6s %6s %6s %9s %8s %6s\n",
      "backend", "mode", "model", "horizon", "seg", "deg", "vars", "fell", "v_m_s", "mpc_med_ms",
      "mpc_p95", "mpc_max", "prep_ms", "it/solve", "ms/it", "ms/kkt", "eval%", "wbc_med_ms",
      "failures", "rtf");
  // Per case, each backend's sqp row: the ratios printed at the end.
  struct Row {
    double ms_per_it = 0.0, ms_per_kkt = 0.0, median_ms = 0.0;
  };
  std::vector<std::map<std::string, Row>> sqp_rows(cases.size());
  // Case by case, every backend and mode back to back: the machine's slow and fast spells
  // last tens of seconds, and rows compared with each other should share one.
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    const Case& c = cases[ci];
    for (const std::string& backend : args.backends) {
      // Converged SQP solves ("sqp"); for ocp_sqp also the real-time iteration, prepared
      // ahead of its measurement ("rti") and whole after it ("rti-whole").
      std::vector<std::string> modes = {"sqp"};
      if (backend == "ocp_sqp") modes.insert(modes.end(), {"rti", "rti-whole"});
      for (const std::string& mode : modes) {
        sim::SimulationOptions o;
        o.model = (std::filesystem::path(examples) / ".." / "models" / "go1" / "go1.xml")
                      .lexically_normal()
                      .string();
        o.feet = {"FR_foot", "FL_foot", "RR_foot", "RL_foot"};
        o.foot_radius = 0.023;
        o.gait = {{"FL_foot", "RR_foot"}, {"FR_foot", "RL_foot"}};
        o.phase_duration = 0.25;
        o.horizon_phases = c.phases;
        o.segments = c.segments;
        o.degree = c.degree;
        o.planner = c.planner;
        o.compute_delay = false;
        o.duration = seconds;
        o.backend = backend;
        if (!args.derivatives.empty())
          o.solver.derivatives = derivative_strategy_from_string(args.derivatives);
        if (mode != "sqp") o.use_real_time_iteration();
        o.prepare_ahead = mode == "rti";
        mpc::Mpc::Command forward;  // the demo's trot
        forward.forward = 0.5;
        sim::SimulationOptions::CommandAt at;
        at.command = forward;
        o.commands.push_back(at);
        PluginHost host;
        sim::LeggedSimulation sim(host, o);
        const sim::SimulationSummary s = sim.run(nullptr, nullptr);
        // Variables of one horizon's NLP: (ndx + nu) per collocation point, about.
        const int vars = c.phases * c.segments * c.degree * (24 + 24);
        const double per_solve =
            s.mpc_updates > 0 ? static_cast<double>(s.mpc_iterations) / s.mpc_updates : 0.0;
        const double ms_per_it =
            s.mpc_iterations > 0 ? 1e3 * s.mpc_backend_s / s.mpc_iterations : 0.0;
        const int kkt = s.mpc_inner_iterations > 0 ? s.mpc_inner_iterations : s.mpc_iterations;
        const double ms_per_kkt = kkt > 0 ? 1e3 * s.mpc_backend_s / kkt : 0.0;
        if (mode == "sqp") sqp_rows[ci][backend] = {ms_per_it, ms_per_kkt, s.mpc_solve_ms.median};
        const double share =
            s.mpc_backend_s > 0 ? 100.0 * s.mpc_evaluation_s / s.mpc_backend_s : 0.0;
        std::printf(
            "%-8s %-9s %-4s %-7.2f %-4d %-3d %5d %4s %6.3f %10.1f %8.1f %8.1f %7.1f %8.1f %6.2f "
            "%6.3f %6.1f %9.4f %8d %6.3f\n",
            backend.c_str(), mode.c_str(), model_tag(c.planner), 0.25 * c.phases, c.segments,
            c.degree, vars, s.fell ? "yes" : "no", s.mean_forward_velocity, s.mpc_solve_ms.median,
            s.mpc_solve_ms.p95, s.mpc_solve_ms.max, s.mpc_prepare_ms.median, per_solve, ms_per_it,
            ms_per_kkt, share, s.wbc_solve_ms.median, s.mpc_failures, s.real_time_factor);
        std::fflush(stdout);
        records.push_back({{"backend", backend},
                           {"mode", mode},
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
      }
    }
  }
  // Ipopt's time over ocp_sqp's on the same case, converged SQP solves.
  const bool both =
      std::find(args.backends.begin(), args.backends.end(), "ipopt") != args.backends.end() &&
      std::find(args.backends.begin(), args.backends.end(), "ocp_sqp") != args.backends.end();
  if (both) {
    std::printf("\nipopt / ocp_sqp (sqp), case by case:\n%-4s %-7s %-4s %-3s %11s %12s %13s\n",
                "model", "horizon", "seg", "deg", "per_kkt", "per_iteration", "median_cycle");
    for (std::size_t ci = 0; ci < cases.size(); ++ci) {
      const Row& ip = sqp_rows[ci]["ipopt"];
      const Row& oc = sqp_rows[ci]["ocp_sqp"];
      auto ratio = [](double a, double b) { return b > 0 ? a / b : std::nan(""); };
      std::printf("%-4s %-7.2f %-4d %-3d %11.2f %12.2f %13.2f\n", model_tag(cases[ci].planner),
                  0.25 * cases[ci].phases, cases[ci].segments, cases[ci].degree,
                  ratio(ip.ms_per_kkt, oc.ms_per_kkt), ratio(ip.ms_per_it, oc.ms_per_it),
                  ratio(ip.median_ms, oc.median_ms));
    }
  }
  if (!args.json.empty()) write_file_atomically(args.json, records_json(records));
  return 0;
}
#endif

}  // namespace

int run_bench(const BenchArgs& args) {
  // The bundled examples live in <prefix>/share/galileo/examples, next to <prefix>/bin.
  std::string examples = args.examples;
  if (examples.empty()) {
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe");
    examples = (exe.parent_path().parent_path() / "share" / "galileo" / "examples").string();
  }
  if (!std::filesystem::is_directory(examples))
    throw Error("benchmark problems not found in '" + examples + "' (give --examples DIR)");
  if (args.backends.empty()) throw Error("--backends needs at least one backend");
  {
    // Unknown backends are refused before anything runs.
    PluginHost host;
    for (const auto& b : args.backends) host.make_backend(b, Config::map());
  }
  int rc = 2;
  if (args.suite == "classic")
    rc = run_classic(args, examples);
  else if (args.suite == "formulations")
    rc = run_formulations(args, examples);
  else if (args.suite == "legged")
    rc = run_legged(args, examples);
  else if (args.suite == "derivatives")
    rc = run_derivatives_suite(args, examples);
  else if (args.suite == "qp")
    rc = run_qp(args);
#ifdef GALILEO_HAVE_MPC
  else if (args.suite == "mpc")
    rc = run_mpc_suite(args, examples);
#endif
  else {
#ifdef GALILEO_HAVE_MPC
    const std::vector<std::string> suites = {"classic",     "formulations", "legged",
                                             "derivatives", "qp",           "mpc"};
#else
    const std::vector<std::string> suites = {"classic", "formulations", "legged", "derivatives",
                                             "qp"};
#endif
    std::string list;
    for (const auto& name : suites) list += (list.empty() ? "" : ", ") + name;
    throw Error("unknown benchmark suite '" + args.suite + "'" + did_you_mean(args.suite, suites) +
                "; available: " + list);
  }
  if (!args.json.empty()) std::printf("wrote %s\n", args.json.c_str());
  return rc;
}

}  // namespace galileo::app
