#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "galileo/core/constants.hpp"
#include "galileo/core/tape_derivatives.hpp"
#include "galileo/testing/checks.hpp"

namespace galileo::testing {

bool CheckReport::passed() const {
  return std::all_of(checks.begin(), checks.end(), [](const Check& c) { return c.passed; });
}

const Check* CheckReport::find(const std::string& name) const {
  for (const Check& c : checks)
    if (c.name == name) return &c;
  return nullptr;
}

namespace {

// a > b, with NaN above everything.
bool bigger(double a, double b) {
  if (std::isnan(a)) return !std::isnan(b);
  return !std::isnan(b) && a > b;
}

}  // namespace

void record(CheckReport* report, const std::string& name, double error, double tolerance,
            const std::string& where) {
  auto it = std::find_if(report->checks.begin(), report->checks.end(),
                         [&](const Check& c) { return c.name == name; });
  if (it == report->checks.end()) {
    report->checks.push_back(Check{name, true, 0, 0.0, ""});
    it = report->checks.end() - 1;
  }
  Check& c = *it;
  if (++c.samples == 1 || bigger(error, c.worst)) {
    c.worst = error;
    c.detail = where;
  }
  if (!(error <= tolerance)) c.passed = false;
}

std::string describe(const std::vector<double>& v) {
  std::string s = "(";
  char buf[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.4g", i ? ", " : "", v[i]);
    s += buf;
  }
  return s + ")";
}

std::string format_report(const CheckReport& report) {
  std::string out = report.subject + "\n";
  char line[512];
  for (const Check& c : report.checks) {
    std::snprintf(line, sizeof line, "  %-4s  %-72s %4d  %9.2e  %s\n", c.passed ? "pass" : "FAIL",
                  c.name.c_str(), c.samples, c.worst, c.passed ? "" : c.detail.c_str());
    out += line;
  }
  return out;
}

namespace {

using Vec = std::vector<double>;

double relative(double a, double b) {
  if (!std::isfinite(a) || !std::isfinite(b)) return kNaN;
  return std::fabs(a - b) / std::max(1.0, std::fabs(b));
}

std::string entry(const std::string& what, int r, int c) {
  return what + " (" + std::to_string(r) + ", " + std::to_string(c) + ")";
}

Vec random_weights(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  Vec w(n);
  for (double& wi : w) wi = dist(rng);
  return w;
}

// The largest relative error of a over b and its entry.
struct Worst {
  double err = 0.0;
  std::string at;
  void add(double a, double b, const std::string& where) {
    const double e = relative(a, b);
    if (bigger(e, err)) {
      err = e;
      at = where;
    }
  }
};

}  // namespace

void check_taped_derivatives(const ScalarFunction& f, const Vec& z, const Vec& w,
                             const std::string& where, CheckReport* report) {
  const int nz = f.nz, nout = f.nout;
  Tape tape;
  std::vector<Taped> in(nz), out(nout);
  for (int i = 0; i < nz; ++i) in[i] = tape.input(z[i]);
  f.f_taped(in.data(), out.data());
  Vec val(nout), J(nout * nz), H(nz * nz), Jt(nout * nz), Ht(nz * nz);
  f.f_double(z.data(), val.data());
  Worst values;
  for (int r = 0; r < nout; ++r) values.add(out[r].v, val[r], "value " + std::to_string(r));
  record(report, "taped values = double values", values.err, 1e-12, where + ": " + values.at);
  AdScratch s;
  if (!ad_jacobian(f, nz, nout, z.data(), val.data(), J.data(), s, true) ||
      !ad_hessian(f, nz, nout, z.data(), w.data(), H.data(), s)) {
    record(report, "finite derivatives", kNaN, 0.0, where);
    return;
  }
  const TapeSparsity pattern = tape_sparsity(tape, nz, out.data(), nout);
  const HessianSeeds seeds = hessian_seeds(pattern);
  TapeSweeper sweeper;
  if (!sweeper.jacobian(tape, seeds, out.data(), nout, Jt.data()) ||
      !sweeper.hessian(tape, seeds, out.data(), nout, w.data(), Ht.data())) {
    record(report, "finite taped derivatives", kNaN, 0.0, where);
    return;
  }
  Worst jac, hes;
  int outside = 0, asymmetric = 0;
  std::string first_outside;
  for (int r = 0; r < nout; ++r)
    for (int c = 0; c < nz; ++c) {
      const double d = J[r * nz + c];
      jac.add(Jt[r * nz + c], d, entry("Jacobian", r, c));
      if (d != 0.0 &&
          !std::binary_search(pattern.jacobian[r].begin(), pattern.jacobian[r].end(), c) &&
          outside++ == 0)
        first_outside = entry("Jacobian", r, c);
    }
  for (int r = 0; r < nz; ++r)
    for (int c = 0; c < nz; ++c) {
      const double d = H[r * nz + c];
      hes.add(Ht[r * nz + c], d, entry("Hessian", r, c));
      asymmetric += Ht[r * nz + c] != Ht[c * nz + r];
      if (d != 0.0 && r >= c &&
          !std::binary_search(pattern.hessian.begin(), pattern.hessian.end(),
                              std::make_pair(r, c)) &&
          outside++ == 0)
        first_outside = entry("Hessian", r, c);
    }
  record(report, "taped Jacobian = dual numbers'", jac.err, 1e-10, where + ": " + jac.at);
  record(report, "taped Hessian = dual numbers'", hes.err, 1e-10, where + ": " + hes.at);
  record(report, "taped sparsity pattern holds every nonzero", outside, 0.0,
         where + ": " + first_outside + " is outside it");
  record(report, "taped Hessian exactly symmetric", asymmetric, 0.0, where);
}

void check_derivatives(const ScalarFunction& f, const Vec& z, const Vec& w, double tolerance,
                       const std::string& where, CheckReport* report) {
  const int nz = f.nz, nout = f.nout;
  Vec val(nout), J(nout * nz), H(nz * nz);
  AdScratch s;
  f.f_double(z.data(), val.data());
  const bool finite =
      std::all_of(val.begin(), val.end(), [](double v) { return std::isfinite(v); });
  record(report, "finite values", finite ? 0.0 : kNaN, 0.0, where);
  if (!finite || !ad_jacobian(f, nz, nout, z.data(), val.data(), J.data(), s) ||
      !ad_hessian(f, nz, nout, z.data(), w.data(), H.data(), s)) {
    record(report, "Jacobian against differences", kNaN, tolerance, where + ": not finite");
    return;
  }
  // AD entries are column-major here (ad_jacobian without its row-major flag).
  const double h = 1e-6;
  Vec zp(z), fp(nout), fm(nout), Jp(nout * nz), Jm(nout * nz);
  Worst jac, hes;
  for (int c = 0; c < nz; ++c) {
    zp = z;
    zp[c] = z[c] + h;
    f.f_double(zp.data(), fp.data());
    zp[c] = z[c] - h;
    f.f_double(zp.data(), fm.data());
    for (int r = 0; r < nout; ++r)
      jac.add(J[r + c * nout], (fp[r] - fm[r]) / (2 * h), entry("d out / d z", r, c));
  }
  // Hessian columns: central differences of the AD gradient of w' f.
  for (int c = 0; c < nz; ++c) {
    zp = z;
    zp[c] = z[c] + h;
    ad_jacobian(f, nz, nout, zp.data(), fp.data(), Jp.data(), s);
    zp[c] = z[c] - h;
    ad_jacobian(f, nz, nout, zp.data(), fm.data(), Jm.data(), s);
    for (int r = 0; r < nz; ++r) {
      double fd = 0;
      for (int k = 0; k < nout; ++k) fd += w[k] * (Jp[k + r * nout] - Jm[k + r * nout]) / (2 * h);
      hes.add(H[r + c * nz], fd, entry("Hessian of w' out", r, c));
    }
  }
  record(report, "Jacobian against differences", jac.err, tolerance, where + ": " + jac.at);
  record(report, "Hessian against differences", hes.err, tolerance, where + ": " + hes.at);
  check_taped_derivatives(f, z, w, where, report);
}

namespace {

// f(z) = the tangent rate of xi(x0 (+) dx, u) for z = [dx, u]: what the transcription
// differentiates at each collocation point.
struct TangentDynamics {
  const Dynamics* dyn;
  const Manifold* man;
  Vec x0;
  template <class T>
  void operator()(const T* z, T* out) const {
    std::vector<T> x(dyn->nx()), xi(dyn->ndx());
    if constexpr (std::is_same_v<T, double>)
      man->plus(x0.data(), z, x.data(), nullptr, nullptr);
    else
      man->plus(x0.data(), z, x.data());
    dyn->evaluate(0.0, x.data(), z + dyn->ndx(), xi.data(), nullptr);
    man->tangent_rate(x0.data(), z, xi.data(), out);
  }
};

// x = x0 (+) dx for z = [dx, ...] on any scalar.
template <class T>
void state_of(const Manifold& man, const Vec& x0, const T* z, T* x) {
  if constexpr (std::is_same_v<T, double>)
    man.plus(x0.data(), z, x, nullptr, nullptr);
  else
    man.plus(x0.data(), z, x);
}

std::string point_name(const Vec& x, const Vec& u) {
  return "x = " + describe(x) + ", u = " + describe(u);
}

// Random points x = e (+) r and controls; calls f(x, u, where) for each, catching
// exceptions into "no exception".
template <class F>
void for_samples(const Manifold& man, int nu, const CheckOptions& o, CheckReport* report,
                 const F& f) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> unif(-1.0, 1.0);
  Vec e(man.nx()), r(man.ndx()), x(man.nx()), u(nu);
  man.identity(e.data());
  try {
    for (int s = 0; s < o.samples; ++s) {
      for (double& v : r) v = o.radius * unif(rng);
      man.plus(e.data(), r.data(), x.data());
      for (double& v : u) v = o.control_range * unif(rng);
      f(x, u, point_name(x, u));
    }
    record(report, "no exception", 0.0, 0.0, "");
  } catch (const std::exception& ex) {
    record(report, "no exception", kNaN, 0.0, ex.what());
  }
}

}  // namespace

void check_dynamics_at(const Dynamics& dyn, const Manifold& man, const Vec& x, const Vec& u,
                       double tolerance, CheckReport* report) {
  const int ndx = dyn.ndx(), nz = ndx + dyn.nu();
  const TangentDynamics f{&dyn, &man, x};
  Vec z(nz, 0.0);
  std::copy(u.begin(), u.end(), z.begin() + ndx);
  check_derivatives(ScalarFunction::of(f, nz, ndx), z, random_weights(ndx, 7), tolerance,
                    point_name(x, u), report);
}

CheckReport check_dynamics(const Dynamics& dyn, const Manifold& man, const CheckOptions& o) {
  CheckReport report;
  report.subject = "dynamics on " + man.name();
  if (man.nx() != dyn.nx() || man.ndx() != dyn.ndx()) {
    record(&report, "manifold fits the dynamics (nx, ndx)", kNaN, 0.0,
           man.name() + " has nx " + std::to_string(man.nx()) + ", ndx " +
               std::to_string(man.ndx()) + "; the dynamics nx " + std::to_string(dyn.nx()) +
               ", ndx " + std::to_string(dyn.ndx()));
    return report;
  }
  for_samples(man, dyn.nu(), o, &report, [&](const Vec& x, const Vec& u, const std::string&) {
    check_dynamics_at(dyn, man, x, u, o.tolerance, &report);
  });
  // NaN input: non-finite output is fine, an exception is not.
  try {
    Vec x(dyn.nx(), kNaN), u(dyn.nu(), kNaN), xi(dyn.ndx());
    auto data = dyn.create_data();
    dyn.evaluate(0.0, x.data(), u.data(), xi.data(), data.get());
    record(&report, "NaN input: no exception", 0.0, 0.0, "");
  } catch (const std::exception& ex) {
    record(&report, "NaN input: no exception", kNaN, 0.0, ex.what());
  }
  return report;
}

CheckReport check_running_cost(const RunningCost& cost, const Manifold& man, int nu,
                               const CheckOptions& o) {
  CheckReport report;
  report.subject = "running cost on " + man.name();
  const int n = man.ndx();
  for_samples(man, nu, o, &report, [&](const Vec& x0, const Vec& u, const std::string& where) {
    auto f = [&](const auto* z, auto* out) {
      using T = std::remove_cv_t<std::remove_reference_t<decltype(*z)>>;
      std::vector<T> x(man.nx());
      state_of(man, x0, z, x.data());
      out[0] = cost.evaluate(0.0, x.data(), z + n);
    };
    Vec z(n + nu, 0.0);
    std::copy(u.begin(), u.end(), z.begin() + n);
    check_derivatives(ScalarFunction::of(f, n + nu, 1), z, {1.0}, o.tolerance, where, &report);
  });
  return report;
}

CheckReport check_terminal_cost(const TerminalCost& cost, const Manifold& man,
                                const CheckOptions& o) {
  CheckReport report;
  report.subject = "terminal cost on " + man.name();
  const int n = man.ndx();
  for_samples(man, 0, o, &report, [&](const Vec& x0, const Vec&, const std::string& where) {
    auto f = [&](const auto* z, auto* out) {
      using T = std::remove_cv_t<std::remove_reference_t<decltype(*z)>>;
      std::vector<T> x(man.nx());
      state_of(man, x0, z, x.data());
      out[0] = cost.evaluate(x.data(), z[n]);
    };
    Vec z(n + 1, 0.0);
    z[n] = 1.5;  // a duration
    check_derivatives(ScalarFunction::of(f, n + 1, 1), z, {1.0}, o.tolerance, where, &report);
  });
  return report;
}

CheckReport check_path_constraint(const PathConstraint& constraint, const Manifold& man, int nu,
                                  const CheckOptions& o) {
  CheckReport report;
  report.subject = "path constraint on " + man.name();
  const int n = man.ndx(), m = constraint.size();
  for_samples(man, nu, o, &report, [&](const Vec& x0, const Vec& u, const std::string& where) {
    auto f = [&](const auto* z, auto* out) {
      using T = std::remove_cv_t<std::remove_reference_t<decltype(*z)>>;
      std::vector<T> x(man.nx());
      state_of(man, x0, z, x.data());
      constraint.evaluate(0.0, x.data(), z + n, out);
    };
    Vec z(n + nu, 0.0);
    std::copy(u.begin(), u.end(), z.begin() + n);
    check_derivatives(ScalarFunction::of(f, n + nu, m), z, random_weights(m, 7), o.tolerance, where,
                      &report);
  });
  return report;
}

}  // namespace galileo::testing
