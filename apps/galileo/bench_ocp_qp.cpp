// `galileo bench --suite ocp_qp [--qps FILE]`: the MPC's stage QPs solved by galileo::qp's
// interior-point method with their fixed variables kept (regularized equality rows) and
// eliminated (FixedVariables), each QP both ways back to back, cold, --repeat times (times
// are medians). The QPs: a QP file (galileo/qp/ocp_qp_file.hpp, ocp_sqp's qp_dump), else
// (built with MuJoCo) those of a 2 s closed-loop Go1 trot on the rigid-body (srb) and the
// full-kinematics (full) planner, dumped and read back; and random feasible QPs of the
// full-kinematics trot's shape. max|dz|: the largest difference of the two ways' (u, x), at
// the solves' tolerance (1e-6, the MPC's).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "bench.hpp"
#include "galileo/core/constants.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/output.hpp"
#include "galileo/qp/fixed_variables.hpp"
#include "galileo/qp/ocp_ipm.hpp"
#include "galileo/qp/ocp_qp_file.hpp"
#ifdef GALILEO_HAVE_MPC
#include <unistd.h>

#include "bench_go1.hpp"
#endif

namespace galileo::app {
namespace {

using qp::OcpIpm;
using qp::OcpQp;
using qp::OcpQpSolution;
using qp::OcpQpStage;
using Clock = std::chrono::steady_clock;

#ifdef GALILEO_HAVE_MPC
// The QPs of a 2 s Go1 trot (the scenarios' mesh, real-time iteration) on `planner`
// through ocp_sqp's qp_dump.
std::vector<OcpQp> mpc_qps(const std::string& examples, const std::string& planner, int count) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("galileo_bench_qps_" + std::to_string(::getpid()) + ".bin");
  sim::SimulationOptions o = go1_trot(examples, 2, 2, 2, planner, 2.0);
  o.use_real_time_iteration();
  o.solver.backend_options.set("qp_dump", Config::scalar(file.string()));
  o.solver.backend_options.set("qp_dump_count", Config::number(count));
  PluginHost host;
  sim::LeggedSimulation(host, o).run(nullptr, nullptr);
  std::vector<OcpQp> qps = qp::read_ocp_qps_file(file.string());
  std::filesystem::remove(file);
  return qps;
}
#endif

// A random feasible QP of the Go1 trot MPC's shape: `stages` stages of nx states and nu
// controls (none at the last), half the controls of each stage fixed (the swing feet's
// forces, the stance feet's velocities), the initial state fixed, ng general rows with some
// active; positive definite costs.
OcpQp random_qp(std::mt19937& rng, int stages, int nx, int nu, int ng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unif(0.0, 1.0);
  auto random = [&](int r, int c) {
    return Eigen::MatrixXd(Eigen::MatrixXd::NullaryExpr(r, c, [&] { return normal(rng); }));
  };
  OcpQp qp;
  Eigen::VectorXd x = random(nx, 1);
  for (int k = 0; k < stages; ++k) {
    const bool last = k + 1 == stages;
    const int m = last ? 0 : nu, rows = last ? 0 : ng;
    OcpQpStage s = OcpQpStage::zero(nx, m, last ? 0 : nx, rows);
    const Eigen::MatrixXd M = random(nx + m, nx + m);
    const Eigen::MatrixXd H =
        M * M.transpose() / (nx + m) + 0.1 * Eigen::MatrixXd::Identity(nx + m, nx + m);
    s.R = H.topLeftCorner(m, m);
    s.S = H.topRightCorner(m, nx);
    s.Q = H.bottomRightCorner(nx, nx);
    s.r = random(m, 1);
    s.q = random(nx, 1);
    const Eigen::VectorXd u = random(m, 1);
    if (!last) {
      s.A = Eigen::MatrixXd::Identity(nx, nx) + 0.05 * random(nx, nx);
      s.B = 0.05 * random(nx, m);
      s.b = 0.01 * random(nx, 1);
      s.C = random(rows, nx);
      s.D = random(rows, m);
      const Eigen::VectorXd g = s.C * x + s.D * u;
      for (int i = 0; i < rows; ++i) s.lg[i] = g[i] - (unif(rng) < 0.3 ? 0.0 : unif(rng));
    }
    for (int i = 0; i < m; ++i) {
      if (i % 2 == 0) {
        s.lbu[i] = s.ubu[i] = u[i];
      } else {
        s.lbu[i] = u[i] - unif(rng);
        s.ubu[i] = u[i] + unif(rng);
      }
    }
    if (k == 0) s.lbx = s.ubx = x;
    if (!last) x = s.A * x + s.B * u + s.b;
    qp.stages.push_back(std::move(s));
  }
  return qp;
}

struct Timed {
  double us = 0.0;
  int iterations = 0;
  bool solved = false;
};

// One way of solving a QP; `solve` times itself into a Timed.
Timed timed(int repeat, const std::function<OcpIpm::Summary()>& solve) {
  std::vector<double> us;
  OcpIpm::Summary last;
  for (int r = 0; r < repeat; ++r) {
    const Clock::time_point t0 = Clock::now();
    last = solve();
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  return {median(us), last.iterations, last.status == OcpIpm::Status::kSolved};
}

struct SetResult {
  std::vector<double> us[2], us_per_it[2];
  double iterations[2] = {0.0, 0.0};
  int failed[2] = {0, 0}, fixed = 0, variables = 0;
  double deviation = 0.0;  // largest |u, x| difference between the two ways
};

SetResult run_set(const std::vector<OcpQp>& qps, int repeat) {
  SetResult out;
  OcpIpm::Options o;
  o.tol_stationarity = o.tol_feasibility = o.tol_complementarity = 1e-6;
  for (const OcpQp& qp : qps) {
    OcpIpm kept_ipm(qp, o);
    qp::FixedVariables elim(qp);
    elim.reduce(qp);
    OcpIpm reduced_ipm(elim.reduced(), o);
    OcpQpSolution kept, reduced, expanded;
    OcpIpm::Summary sum;
    sum.message.reserve(OcpIpm::kMessageCapacity);
    const Timed k = timed(repeat, [&] {
      kept_ipm.solve(qp, &kept, &sum);
      return sum;
    });
    const Timed e = timed(repeat, [&] {
      elim.reduce(qp);
      reduced_ipm.solve(elim.reduced(), &reduced, &sum);
      elim.expand(qp, reduced, &expanded);
      return sum;
    });
    int i = 0;
    for (const Timed& t : {k, e}) {
      out.us[i].push_back(t.us);
      out.us_per_it[i].push_back(t.iterations > 0 ? t.us / t.iterations : std::nan(""));
      out.iterations[i] += t.iterations;
      out.failed[i] += t.solved ? 0 : 1;
      ++i;
    }
    out.fixed += elim.num_fixed();
    for (std::size_t s = 0; s < qp.stages.size(); ++s) {
      out.variables += qp.stages[s].nu() + qp.stages[s].nx();
      if (k.solved && e.solved)
        out.deviation =
            std::max({out.deviation, (kept.u[s] - expanded.u[s]).lpNorm<Eigen::Infinity>(),
                      (kept.x[s] - expanded.x[s]).lpNorm<Eigen::Infinity>()});
    }
  }
  return out;
}

void report(const char* set, const std::vector<OcpQp>& qps, const SetResult& r,
            std::vector<JsonRecord>* records) {
  const char* mode[2] = {"kept", "eliminated"};
  const double n = std::max<double>(1.0, static_cast<double>(qps.size()));
  for (int i = 0; i < 2; ++i) {
    std::printf("%-7s %-10s %4zu %6.0f %6.0f %7.1f %10.1f %8.1f %6d %9.1e\n", set, mode[i],
                qps.size(), r.variables / n, r.fixed / n, r.iterations[i] / n, median(r.us[i]),
                median(r.us_per_it[i]), r.failed[i], r.deviation);
    records->push_back({{"set", std::string(set)},
                        {"fixed_variables", std::string(mode[i])},
                        {"qps", static_cast<long long>(qps.size())},
                        {"variables_per_qp", r.variables / n},
                        {"fixed_per_qp", r.fixed / n},
                        {"iterations_per_qp", r.iterations[i] / n},
                        {"median_us_per_qp", median(r.us[i])},
                        {"median_us_per_iteration", median(r.us_per_it[i])},
                        {"failed", static_cast<long long>(r.failed[i])},
                        {"largest_solution_difference", r.deviation}});
  }
}

}  // namespace

int run_ocp_qp_suite(const BenchArgs& args, const std::string& examples) {
  std::vector<std::pair<std::string, std::vector<OcpQp>>> sets;
  if (!args.qps.empty()) {
    sets.push_back({"file", qp::read_ocp_qps_file(args.qps)});
  } else {
#ifdef GALILEO_HAVE_MPC
    sets.push_back({"srb", mpc_qps(examples, "single_rigid_body", 40)});
    sets.push_back({"full", mpc_qps(examples, "centroidal", 40)});
#else
    (void)examples;
    throw Error("--suite ocp_qp needs --qps FILE (this build has no MuJoCo to run the MPC)");
#endif
  }
  std::mt19937 rng(1);
  std::vector<OcpQp> random;
  for (int i = 0; i < 20; ++i) random.push_back(random_qp(rng, 6, 24, 48, 44));
  sets.push_back({"random", std::move(random)});
  const int repeat = std::max(1, args.repeat);
  std::vector<JsonRecord> records;
  std::printf("%-7s %-10s %4s %6s %6s %7s %10s %8s %6s %9s\n", "set", "fixed", "qps", "vars",
              "fixed", "it/qp", "us/qp", "us/it", "failed", "max|dz|");
  std::vector<SetResult> results;
  for (const auto& [name, qps] : sets) {
    results.push_back(run_set(qps, repeat));
    report(name.c_str(), qps, results.back(), &records);
  }
  std::printf("\nkept / eliminated, medians:\n%-7s %8s %8s\n", "set", "per_qp", "per_it");
  for (std::size_t s = 0; s < sets.size(); ++s)
    std::printf("%-7s %8.2f %8.2f\n", sets[s].first.c_str(),
                median(results[s].us[0]) / median(results[s].us[1]),
                median(results[s].us_per_it[0]) / median(results[s].us_per_it[1]));
  if (!args.json.empty()) write_file_atomically(args.json, records_json(records));
  return 0;
}

}  // namespace galileo::app
