#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "galileo/core/constants.hpp"
#include "galileo/testing/checks.hpp"

namespace galileo::testing {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Vec = std::vector<double>;

// Central-difference Jacobian of a tangent-valued function of a tangent perturbation e.
MatrixXd numeric_jacobian(int n, const std::function<void(const double*, double*)>& f) {
  const double h = 1e-6;
  MatrixXd J(n, n);
  Vec ep(n), em(n), fp(n), fm(n);
  for (int c = 0; c < n; ++c) {
    std::fill(ep.begin(), ep.end(), 0.0);
    std::fill(em.begin(), em.end(), 0.0);
    ep[c] = h;
    em[c] = -h;
    f(ep.data(), fp.data());
    f(em.data(), fm.data());
    for (int r = 0; r < n; ++r) J(r, c) = (fp[r] - fm[r]) / (2 * h);
  }
  return J;
}

// |a - b|_inf relative to max(1, |b|_inf); NaN if either is not finite.
double error(const MatrixXd& a, const MatrixXd& b) {
  if (!a.allFinite() || !b.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}
double error(const Vec& a, const Vec& b) {
  return error(Eigen::Map<const VectorXd>(a.data(), a.size()),
               Eigen::Map<const VectorXd>(b.data(), b.size()));
}

// Checks at one sample: points x, y and step dx.
class PointCheck {
 public:
  PointCheck(const Manifold& m, const Vec& x, const Vec& y, const Vec& dx, double tol,
             const std::string& where, CheckReport* report)
      : m_(m),
        x_(x),
        y_(y),
        dx_(dx),
        tol_(tol),
        where_(where),
        r_(report),
        nx_(m.nx()),
        n_(m.ndx()),
        e_(nx_),
        out_(nx_) {
    m.identity(e_.data());
    m.plus(x.data(), dx.data(), out_.data());
  }

  void run() {
    round_trips();
    if (m_.is_group()) group_law();
    Vec c(m_.num_ambient_constraints());
    m_.ambient_constraints(out_.data(), c.data());
    add("on the manifold (ambient equalities)", error(c, Vec(c.size(), 0.0)));
    plus_minus_jacobians();
    exp_log_jacobians();
    if (m_.is_group()) group_jacobians();
    rates();
  }

 private:
  void add(const std::string& name, double err) { record(r_, name, err, tol_, where_); }
  // p (+) e
  void around(const Vec& p, const double* ev, Vec& to) const { m_.plus(p.data(), ev, to.data()); }
  Vec minus(const Vec& a, const Vec& b) const {
    Vec d(n_);
    m_.minus(a.data(), b.data(), d.data());
    return d;
  }
  Vec plus(const Vec& a, const Vec& d) const {
    Vec p(nx_);
    m_.plus(a.data(), d.data(), p.data());
    return p;
  }

  void round_trips() {
    const Vec zero(n_, 0.0);
    Vec lx(n_), ex(nx_);
    m_.log(x_.data(), lx.data());
    m_.exp(lx.data(), ex.data());
    const double err =
        std::max({error(minus(out_, x_), dx_), error(minus(plus(x_, minus(y_, x_)), y_), zero),
                  error(minus(ex, x_), zero)});
    add("round trips: (x (+) dx) (-) x = dx, x (+) (y (-) x) = y, Exp(Log x) = x", err);
  }

  void group_law() {
    const Vec zero(n_, 0.0);
    Vec xi(nx_), xxi(nx_), edx(nx_), xe(nx_);
    m_.inverse(x_.data(), xi.data());
    m_.compose(x_.data(), xi.data(), xxi.data());
    m_.exp(dx_.data(), edx.data());
    m_.compose(x_.data(), edx.data(), xe.data());
    add("group law: x x^-1 = e, x (+) dx = x Exp(dx)",
        std::max(error(minus(xxi, e_), zero), error(minus(xe, out_), zero)));
  }

  void plus_minus_jacobians() {
    MatrixXd Jx(n_, n_), Jd(n_, n_), Jy(n_, n_), Jm(n_, n_);
    Vec tmp(nx_), tmp2(nx_), d(n_);
    m_.plus(x_.data(), dx_.data(), tmp.data(), Jx.data(), Jd.data());
    m_.minus(y_.data(), x_.data(), d.data(), Jy.data(), Jm.data());
    const double ex = error(Jx, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              around(x_, ev, tmp);
                              m_.plus(tmp.data(), dx_.data(), tmp2.data());
                              m_.minus(tmp2.data(), out_.data(), r);
                            }));
    const double ed = error(Jd, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              Vec a(n_);
                              for (int i = 0; i < n_; ++i) a[i] = dx_[i] + ev[i];
                              m_.plus(x_.data(), a.data(), tmp.data());
                              m_.minus(tmp.data(), out_.data(), r);
                            }));
    add("Jacobians of plus", std::max(ex, ed));
    const double ey = error(Jy, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              around(y_, ev, tmp);
                              m_.minus(tmp.data(), x_.data(), r);
                            }));
    const double em = error(Jm, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              around(x_, ev, tmp);
                              m_.minus(y_.data(), tmp.data(), r);
                            }));
    add("Jacobians of minus", std::max(ey, em));
  }

  void exp_log_jacobians() {
    MatrixXd Je(n_, n_), Jl(n_, n_), Jr(n_, n_), Jri(n_, n_);
    Vec ex(nx_), lx(n_), tmp(nx_);
    m_.exp(dx_.data(), ex.data(), Je.data());
    m_.log(x_.data(), lx.data(), Jl.data());
    m_.right_jacobian(dx_.data(), Jr.data());
    m_.right_jacobian_inverse(dx_.data(), Jri.data());
    const double ee = error(Je, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              Vec a(n_);
                              for (int i = 0; i < n_; ++i) a[i] = dx_[i] + ev[i];
                              m_.exp(a.data(), tmp.data());
                              m_.minus(tmp.data(), ex.data(), r);
                            }));
    const double el = error(Jl, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              around(x_, ev, tmp);
                              m_.log(tmp.data(), r);
                              for (int i = 0; i < n_; ++i) r[i] -= lx[i];
                            }));
    add("Jacobians of exp and log, J_r = J_exp", std::max({ee, el, error(Jr, Je)}));
    add("J_r J_r^-1 = I", error(Jr * Jri, MatrixXd::Identity(n_, n_)));
    Jri_ = Jri;
  }

  void group_jacobians() {
    MatrixXd Ja(n_, n_), Jb(n_, n_), Ji(n_, n_);
    Vec cxy(nx_), ix(nx_), tmp(nx_), tmp2(nx_);
    m_.compose(x_.data(), y_.data(), cxy.data(), Ja.data(), Jb.data());
    m_.inverse(x_.data(), ix.data(), Ji.data());
    const double ea = error(Ja, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              around(x_, ev, tmp);
                              m_.compose(tmp.data(), y_.data(), tmp2.data());
                              m_.minus(tmp2.data(), cxy.data(), r);
                            }));
    const double eb = error(Jb, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              around(y_, ev, tmp);
                              m_.compose(x_.data(), tmp.data(), tmp2.data());
                              m_.minus(tmp2.data(), cxy.data(), r);
                            }));
    const double ei = error(Ji, numeric_jacobian(n_, [&](const double* ev, double* r) {
                              around(x_, ev, tmp);
                              m_.inverse(tmp.data(), tmp2.data());
                              m_.minus(tmp2.data(), ix.data(), r);
                            }));
    add("Jacobians of compose and inverse", std::max({ea, eb, ei}));
  }

  // The tangent rate at the reference x against d/de [((x (+) dx) (+) e v) (-) x], J_r^-1 v
  // at the identity, and the ambient velocity d/de (x (+) e v).
  void rates() {
    std::mt19937 rng(29);
    std::uniform_real_distribution<double> unif(-1.0, 1.0);
    Vec v(n_), w(n_), fd(n_), rp(n_), rm(n_), moved(nx_);
    for (double& vi : v) vi = unif(rng);
    const double h = 1e-6;
    Vec sv(n_);
    for (int i = 0; i < n_; ++i) sv[i] = h * v[i];
    m_.plus(out_.data(), sv.data(), moved.data());
    m_.minus(moved.data(), x_.data(), rp.data());
    for (double& s : sv) s = -s;
    m_.plus(out_.data(), sv.data(), moved.data());
    m_.minus(moved.data(), x_.data(), rm.data());
    for (int i = 0; i < n_; ++i) fd[i] = (rp[i] - rm[i]) / (2 * h);
    m_.tangent_rate(x_.data(), dx_.data(), v.data(), w.data());
    add("tangent rate at the reference x (not at the identity)", error(w, fd));
    m_.tangent_rate(e_.data(), dx_.data(), v.data(), w.data());
    const VectorXd jv = Jri_ * Eigen::Map<const VectorXd>(v.data(), n_);
    add("tangent rate at the identity = J_r^-1 v", error(w, Vec(jv.data(), jv.data() + n_)));
    Vec xdot(nx_), xp(nx_), xm(nx_), amb(nx_);
    m_.ambient_velocity(x_.data(), v.data(), xdot.data());
    for (int i = 0; i < n_; ++i) sv[i] = h * v[i];
    m_.plus(x_.data(), sv.data(), xp.data());
    for (double& s : sv) s = -s;
    m_.plus(x_.data(), sv.data(), xm.data());
    for (int k = 0; k < nx_; ++k) amb[k] = (xp[k] - xm[k]) / (2 * h);
    add("ambient velocity", error(xdot, amb));
  }

  const Manifold& m_;
  const Vec &x_, &y_, &dx_;
  double tol_;
  std::string where_;
  CheckReport* r_;
  int nx_, n_;
  Vec e_, out_;
  MatrixXd Jri_;
};

}  // namespace

CheckReport check_manifold(const Manifold& m, const CheckOptions& o) {
  CheckReport report;
  report.subject = "manifold " + m.name();
  const int nx = m.nx(), n = m.ndx();
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> unif(-1.0, 1.0);
  auto random_tangent = [&](double r) {
    VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = unif(rng);
    const VectorXd u = v.normalized() * r * std::abs(unif(rng));
    return Vec(u.data(), u.data() + n);
  };
  try {
    Vec e(nx);
    m.identity(e.data());
    MatrixXd J0(n, n), Ji0(n, n);
    const Vec zero(n, 0.0);
    m.right_jacobian(zero.data(), J0.data());
    m.right_jacobian_inverse(zero.data(), Ji0.data());
    record(&report, "J_r(0) = I",
           std::max(error(J0, MatrixXd::Identity(n, n)), error(Ji0, MatrixXd::Identity(n, n))),
           1e-14, "at the identity");
    std::vector<Vec> steps = o.special_steps;
    steps.push_back(zero);
    for (int s = 0; s < o.samples; ++s) steps.push_back(random_tangent(o.radius));
    for (std::size_t s = 0; s < steps.size(); ++s) {
      if (static_cast<int>(steps[s].size()) != n) {
        record(&report, "special steps have ndx entries", kNaN, 0, describe(steps[s]));
        continue;
      }
      Vec x(nx), y(nx);
      const Vec rx = random_tangent(o.radius), ry = random_tangent(o.radius);
      m.plus(e.data(), rx.data(), x.data());
      m.plus(e.data(), ry.data(), y.data());
      const std::string where = "x = e (+) " + describe(rx) + ", dx = " + describe(steps[s]);
      PointCheck(m, x, y, steps[s], o.tolerance, where, &report).run();
    }
    // Non-finite input may give non-finite output, never an exception.
    Vec nan_dx(n, kNaN), out(nx);
    m.plus(e.data(), nan_dx.data(), out.data());
    record(&report, "no exception", 0.0, 0.0, "");
  } catch (const std::exception& ex) {
    record(&report, "no exception", kNaN, 0.0, ex.what());
  }
  return report;
}

}  // namespace galileo::testing
