#include "testing/testing.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>

#include "galileo/core/autodiff.hpp"
#include "galileo/core/config.hpp"
#include "galileo/core/tape_derivatives.hpp"

namespace galileo::testing {

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? text : text.replace(pos, from.size(), to);
}

std::size_t StartStateIndex(const Problem& p) {
  for (std::size_t i = 0; i < p.fixed_states.size(); ++i)
    if (p.fixed_states[i].point.phase == 0 && p.fixed_states[i].point.side == EventSide::kStart)
      return i;
  ADD_FAILURE() << "no fixed start state";
  return 0;
}

const char* const kNanRampPhases = R"(
phases:
  - name: ramp
    dynamics: {type: nan_above, threshold: 0.5}
    segments: 4
    degree: 3
    duration: 1.0
    initial_state: [0]
    final_state: [1]
    running_cost: {type: quadratic, control_weights: [1]}
)";

namespace {

// f(z) = the tangent rate of xi(x0 (+) dx, u) for z = [dx, u]: exactly what the transcription
// differentiates at each collocation point.
struct TangentDynamics {
  const Dynamics& dyn;
  const Manifold& man;
  const std::vector<double>& x0;
  template <class T>
  void operator()(const T* z, T* out) const {
    std::vector<T> x(dyn.nx()), xi(dyn.ndx());
    if constexpr (std::is_same_v<T, double>)
      man.plus(x0.data(), z, x.data(), nullptr, nullptr);
    else
      man.plus(x0.data(), z, x.data());
    dyn.evaluate(0.0, x.data(), z + dyn.ndx(), xi.data(), nullptr);
    man.tangent_rate(x0.data(), z, xi.data(), out);
  }
};

double scale_of(double v) { return std::max(1.0, std::fabs(v)); }

}  // namespace

void ExpectDynamicsDerivatives(const Dynamics& dyn, const Manifold& manifold,
                               const std::vector<double>& x, const std::vector<double>& u,
                               double tolerance) {
  const int ndx = dyn.ndx(), nu = dyn.nu(), nz = ndx + nu, nout = ndx;
  TangentDynamics f{dyn, manifold, x};
  std::vector<double> z(nz, 0.0);
  for (int i = 0; i < nu; ++i) z[ndx + i] = u[i];
  std::vector<double> val(nout), J(nout * nz), H(nz * nz);
  AdScratch s;
  ASSERT_TRUE(ad_jacobian(f, nz, nout, z.data(), val.data(), J.data(), s));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  std::vector<double> w(nout);
  for (double& wi : w) wi = dist(rng);
  ASSERT_TRUE(ad_hessian(f, nz, nout, z.data(), w.data(), H.data(), s));

  const double h = 1e-6;
  std::vector<double> zp(z), fp(nout), fm(nout);
  for (int c = 0; c < nz; ++c) {
    zp = z;
    zp[c] = z[c] + h;
    f(zp.data(), fp.data());
    zp[c] = z[c] - h;
    f(zp.data(), fm.data());
    for (int r = 0; r < nout; ++r) {
      const double fd = (fp[r] - fm[r]) / (2 * h);
      EXPECT_NEAR(J[r + c * nout], fd, tolerance * scale_of(fd))
          << "d f[" << r << "] / d z[" << c << "]";
    }
  }
  // Hessian columns: central differences of the AD gradient of w' f.
  std::vector<double> Jp(nout * nz), Jm(nout * nz);
  for (int c = 0; c < nz; ++c) {
    zp = z;
    zp[c] = z[c] + h;
    ad_jacobian(f, nz, nout, zp.data(), fp.data(), Jp.data(), s);
    zp[c] = z[c] - h;
    ad_jacobian(f, nz, nout, zp.data(), fm.data(), Jm.data(), s);
    for (int r = 0; r < nz; ++r) {
      double fd = 0;
      for (int k = 0; k < nout; ++k) fd += w[k] * (Jp[k + r * nout] - Jm[k + r * nout]) / (2 * h);
      EXPECT_NEAR(H[r + c * nz], fd, tolerance * scale_of(fd))
          << "Hessian (" << r << ", " << c << ")";
    }
  }
  ExpectTapedDerivatives(f, nz, nout, z, w);
}

void ExpectTapedDerivatives(const std::function<void(const Taped*, Taped*)>& f_taped,
                            const std::function<void(const Jet1*, Jet1*)>& f_jet1,
                            const std::function<void(const Jet2*, Jet2*)>& f_jet2,
                            const std::function<void(const double*, double*)>& f_double, int nz,
                            int nout, const std::vector<double>& z, const std::vector<double>& w) {
  Tape tape;
  std::vector<Taped> in(nz), out(nout);
  for (int i = 0; i < nz; ++i) in[i] = tape.input(z[i]);
  f_taped(in.data(), out.data());
  std::vector<double> val(nout), J(nout * nz), H(nz * nz), Jt(nout * nz), Ht(nz * nz);
  f_double(z.data(), val.data());
  for (int r = 0; r < nout; ++r)
    EXPECT_NEAR(out[r].v, val[r], 1e-12 * scale_of(val[r])) << "taped value " << r;
  AdScratch s;
  auto j1 = [&](const auto* a, auto* b) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(*a)>>;
    if constexpr (std::is_same_v<T, double>)
      f_double(a, b);
    else if constexpr (std::is_same_v<T, Jet1>)
      f_jet1(a, b);
    else
      f_jet2(a, b);
  };
  ASSERT_TRUE(ad_jacobian(j1, nz, nout, z.data(), val.data(), J.data(), s, true));
  ASSERT_TRUE(ad_hessian(j1, nz, nout, z.data(), w.data(), H.data(), s));
  const TapeSparsity pattern = tape_sparsity(tape, nz, out.data(), nout);
  const HessianSeeds seeds = hessian_seeds(pattern);
  TapeSweeper sweeper;
  ASSERT_TRUE(sweeper.jacobian(tape, seeds, out.data(), nout, Jt.data()));
  ASSERT_TRUE(sweeper.hessian(tape, seeds, out.data(), nout, w.data(), Ht.data()));
  for (int r = 0; r < nout; ++r)
    for (int c = 0; c < nz; ++c) {
      const double d = J[r * nz + c];
      EXPECT_NEAR(Jt[r * nz + c], d, 1e-10 * scale_of(d))
          << "taped Jacobian (" << r << ", " << c << ")";
      if (d != 0.0)
        EXPECT_TRUE(std::binary_search(pattern.jacobian[r].begin(), pattern.jacobian[r].end(), c))
            << "the pattern misses Jacobian (" << r << ", " << c << ")";
    }
  for (int r = 0; r < nz; ++r)
    for (int c = 0; c < nz; ++c) {
      const double d = H[r * nz + c];
      EXPECT_NEAR(Ht[r * nz + c], d, 1e-10 * scale_of(d))
          << "taped Hessian (" << r << ", " << c << ")";
      EXPECT_EQ(Ht[r * nz + c], Ht[c * nz + r]);
      if (d != 0.0 && r >= c)
        EXPECT_TRUE(std::binary_search(pattern.hessian.begin(), pattern.hessian.end(),
                                       std::make_pair(r, c)))
            << "the pattern misses Hessian (" << r << ", " << c << ")";
    }
}

namespace {

// Central-difference Jacobian of a tangent-valued function of a tangent perturbation e.
Eigen::MatrixXd numeric_jacobian(int n,
                                 const std::function<void(const double* e, double* out)>& f) {
  const double h = 1e-6;
  Eigen::MatrixXd J(n, n);
  std::vector<double> ep(n, 0.0), em(n, 0.0), fp(n), fm(n);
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

void expect_matrix_near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tol,
                        const std::string& what) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_LT((a - b).lpNorm<Eigen::Infinity>(), tol) << what << "\n" << a << "\nvs\n" << b;
}

// The tangent rate at the reference x against its definition
// d/de [((x (+) dx) (+) e v) (-) x] (the reference matters off Lie groups), J_r^-1 v at the
// identity, and the ambient velocity d/de (x (+) e v).
void check_rates(const Manifold& m, const std::vector<double>& x, const std::vector<double>& dx,
                 const Eigen::MatrixXd& Jri, double tol) {
  const int nx = m.nx(), n = m.ndx();
  std::vector<double> e(nx), out(nx);
  m.identity(e.data());
  m.plus(x.data(), dx.data(), out.data());
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> unif(-1.0, 1.0);
  Eigen::VectorXd v(n), w(n), fd(n);
  for (int i = 0; i < n; ++i) v[i] = unif(rng);
  m.tangent_rate(x.data(), dx.data(), v.data(), w.data());
  {
    const double h = 1e-6;
    std::vector<double> moved(nx), rp(n), rm(n);
    Eigen::VectorXd sv = v * h;
    m.plus(out.data(), sv.data(), moved.data());
    m.minus(moved.data(), x.data(), rp.data());
    sv = -sv;
    m.plus(out.data(), sv.data(), moved.data());
    m.minus(moved.data(), x.data(), rm.data());
    for (int i = 0; i < n; ++i) fd[i] = (rp[i] - rm[i]) / (2 * h);
  }
  EXPECT_LT((w - fd).norm(), tol) << "tangent rate at the reference x";
  m.tangent_rate(e.data(), dx.data(), v.data(), w.data());
  EXPECT_LT((w - Jri * v).norm(), tol) << "J_r^-1 v";
  std::vector<double> xdot(nx), xp(nx), xm(nx);
  m.ambient_velocity(x.data(), v.data(), xdot.data());
  const double h = 1e-6;
  Eigen::VectorXd sp = v * h, sm = -v * h;
  m.plus(x.data(), sp.data(), xp.data());
  m.plus(x.data(), sm.data(), xm.data());
  for (int k = 0; k < nx; ++k)
    EXPECT_NEAR(xdot[k], (xp[k] - xm[k]) / (2 * h), tol) << "ambient velocity";
}

void check_point(const Manifold& m, const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<double>& dx, double tol) {
  const int nx = m.nx(), n = m.ndx();
  std::vector<double> e(nx), out(nx), back(n), tmp(nx), tmp2(nx), d(n);
  m.identity(e.data());

  // Round trips.
  m.plus(x.data(), dx.data(), out.data());
  m.minus(out.data(), x.data(), back.data());
  for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i], dx[i], tol) << "(x (+) dx) (-) x = dx";
  m.minus(y.data(), x.data(), d.data());
  m.plus(x.data(), d.data(), tmp.data());
  m.minus(tmp.data(), y.data(), back.data());
  for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i], 0.0, tol) << "x (+) (y (-) x) = y";
  m.log(x.data(), d.data());
  m.exp(d.data(), tmp.data());
  m.minus(tmp.data(), x.data(), back.data());
  for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i], 0.0, tol) << "Exp(Log(x)) = x";
  if (m.is_group()) {
    m.inverse(x.data(), tmp.data());
    m.compose(x.data(), tmp.data(), tmp2.data());
    m.minus(tmp2.data(), e.data(), back.data());
    for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i], 0.0, tol) << "x x^-1 = e";
    // plus agrees with compose and exp: x (+) dx = x Exp(dx).
    m.exp(dx.data(), tmp.data());
    m.compose(x.data(), tmp.data(), tmp2.data());
    m.minus(tmp2.data(), out.data(), back.data());
    for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i], 0.0, tol) << "x (+) dx = x Exp(dx)";
  } else {
    EXPECT_THROW(m.compose(x.data(), y.data(), tmp.data()), Error) << "compose of a non-group";
  }
  // Points stay on the manifold.
  std::vector<double> c(m.num_ambient_constraints());
  m.ambient_constraints(out.data(), c.data());
  for (double ci : c) EXPECT_NEAR(ci, 0.0, 1e-12) << "ambient equality at x (+) dx";

  // Jacobians against differences along tangent perturbations.
  Eigen::MatrixXd Jx(n, n), Jd(n, n), Jy(n, n), Jm(n, n), Je(n, n), Jl(n, n), Ja(n, n), Jb(n, n),
      Ji(n, n), Jr(n, n), Jri(n, n);
  m.plus(x.data(), dx.data(), out.data(), Jx.data(), Jd.data());
  m.minus(y.data(), x.data(), d.data(), Jy.data(), Jm.data());
  std::vector<double> ex(nx), lx(n), cxy(nx), ix(nx);
  m.exp(dx.data(), ex.data(), Je.data());
  m.log(x.data(), lx.data(), Jl.data());
  m.right_jacobian(dx.data(), Jr.data());
  m.right_jacobian_inverse(dx.data(), Jri.data());
  auto around = [&](const std::vector<double>& p, const double* ev, std::vector<double>& to) {
    m.plus(p.data(), ev, to.data());
  };
  expect_matrix_near(Jx,
                     numeric_jacobian(n,
                                      [&](const double* ev, double* r) {
                                        around(x, ev, tmp);
                                        m.plus(tmp.data(), dx.data(), tmp2.data());
                                        m.minus(tmp2.data(), out.data(), r);
                                      }),
                     tol, "J_plus_x");
  expect_matrix_near(Jd,
                     numeric_jacobian(n,
                                      [&](const double* ev, double* r) {
                                        std::vector<double> a(n);
                                        for (int i = 0; i < n; ++i) a[i] = dx[i] + ev[i];
                                        m.plus(x.data(), a.data(), tmp.data());
                                        m.minus(tmp.data(), out.data(), r);
                                      }),
                     tol, "J_plus_dx");
  expect_matrix_near(Jy,
                     numeric_jacobian(n,
                                      [&](const double* ev, double* r) {
                                        around(y, ev, tmp);
                                        m.minus(tmp.data(), x.data(), r);
                                      }),
                     tol, "J_minus_y");
  expect_matrix_near(Jm,
                     numeric_jacobian(n,
                                      [&](const double* ev, double* r) {
                                        around(x, ev, tmp);
                                        m.minus(y.data(), tmp.data(), r);
                                      }),
                     tol, "J_minus_x");
  expect_matrix_near(Je,
                     numeric_jacobian(n,
                                      [&](const double* ev, double* r) {
                                        std::vector<double> a(n);
                                        for (int i = 0; i < n; ++i) a[i] = dx[i] + ev[i];
                                        m.exp(a.data(), tmp.data());
                                        m.minus(tmp.data(), ex.data(), r);
                                      }),
                     tol, "J_exp");
  expect_matrix_near(Jr, Je, tol, "J_r = J_exp");
  expect_matrix_near(Jl,
                     numeric_jacobian(n,
                                      [&](const double* ev, double* r) {
                                        around(x, ev, tmp);
                                        m.log(tmp.data(), r);
                                        for (int i = 0; i < n; ++i) r[i] -= lx[i];
                                      }),
                     tol, "J_log");
  if (m.is_group()) {
    m.compose(x.data(), y.data(), cxy.data(), Ja.data(), Jb.data());
    m.inverse(x.data(), ix.data(), Ji.data());
    expect_matrix_near(Ja,
                       numeric_jacobian(n,
                                        [&](const double* ev, double* r) {
                                          around(x, ev, tmp);
                                          m.compose(tmp.data(), y.data(), tmp2.data());
                                          m.minus(tmp2.data(), cxy.data(), r);
                                        }),
                       tol, "J_compose_a");
    expect_matrix_near(Jb,
                       numeric_jacobian(n,
                                        [&](const double* ev, double* r) {
                                          around(y, ev, tmp);
                                          m.compose(x.data(), tmp.data(), tmp2.data());
                                          m.minus(tmp2.data(), cxy.data(), r);
                                        }),
                       tol, "J_compose_b");
    expect_matrix_near(Ji,
                       numeric_jacobian(n,
                                        [&](const double* ev, double* r) {
                                          around(x, ev, tmp);
                                          m.inverse(tmp.data(), tmp2.data());
                                          m.minus(tmp2.data(), ix.data(), r);
                                        }),
                       tol, "J_inverse");
  }
  expect_matrix_near(Jr * Jri, Eigen::MatrixXd::Identity(n, n), tol, "J_r J_r^-1 = I");

  check_rates(m, x, dx, Jri, tol);
}

}  // namespace

void ExpectManifoldInvariants(const Manifold& m, int samples, double radius, double tol,
                              const std::vector<std::vector<double>>& special) {
  const int nx = m.nx(), n = m.ndx();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unif(-1.0, 1.0);
  auto random_tangent = [&](double r) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = unif(rng);
    const Eigen::VectorXd u = v.normalized() * r * std::abs(unif(rng));
    return std::vector<double>(u.data(), u.data() + n);
  };
  std::vector<double> e(nx);
  m.identity(e.data());
  // J_r(0) = I exactly (up to round-off).
  Eigen::MatrixXd J0(n, n), Ji0(n, n);
  const std::vector<double> zero(n, 0.0);
  m.right_jacobian(zero.data(), J0.data());
  m.right_jacobian_inverse(zero.data(), Ji0.data());
  expect_matrix_near(J0, Eigen::MatrixXd::Identity(n, n), 1e-14, "J_r(0) = I");
  expect_matrix_near(Ji0, Eigen::MatrixXd::Identity(n, n), 1e-14, "J_r(0)^-1 = I");

  std::vector<std::vector<double>> steps = special;
  steps.push_back(zero);
  for (int s = 0; s < samples; ++s) steps.push_back(random_tangent(radius));
  for (std::size_t s = 0; s < steps.size(); ++s) {
    SCOPED_TRACE("tangent step " + std::to_string(s));
    ASSERT_EQ(static_cast<int>(steps[s].size()), n);
    std::vector<double> x(nx), y(nx);
    const auto rx = random_tangent(radius), ry = random_tangent(radius);
    m.plus(e.data(), rx.data(), x.data());
    m.plus(e.data(), ry.data(), y.data());
    check_point(m, x, y, steps[s], tol);
  }
}

void ExpectNlpDerivatives(Nlp& nlp, const std::vector<double>& x, double tolerance) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  const double h = 1e-6;
  std::vector<double> grad(n), g(m), xp(x);
  ASSERT_TRUE(nlp.gradient(x.data(), grad.data())) << nlp.failure_message();
  // Dense Jacobian from triplets.
  const int nnz = nlp.jacobian_nonzeros();
  std::vector<int> jr(nnz), jc(nnz);
  std::vector<double> jv(nnz);
  nlp.jacobian_structure(jr.data(), jc.data());
  ASSERT_TRUE(nlp.jacobian(x.data(), jv.data()));
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
  for (int k = 0; k < nnz; ++k) J(jr[k], jc[k]) += jv[k];

  std::vector<double> gp(m), gm(m);
  for (int c = 0; c < n; ++c) {
    xp = x;
    xp[c] = x[c] + h;
    double fp = 0, fm = 0;
    ASSERT_TRUE(nlp.objective(xp.data(), &fp));
    ASSERT_TRUE(nlp.constraints(xp.data(), gp.data()));
    xp[c] = x[c] - h;
    ASSERT_TRUE(nlp.objective(xp.data(), &fm));
    ASSERT_TRUE(nlp.constraints(xp.data(), gm.data()));
    const double fd = (fp - fm) / (2 * h);
    EXPECT_NEAR(grad[c], fd, tolerance * scale_of(fd)) << "gradient " << nlp.variable_name(c);
    for (int r = 0; r < m; ++r) {
      const double d = (gp[r] - gm[r]) / (2 * h);
      EXPECT_NEAR(J(r, c), d, tolerance * scale_of(d))
          << "Jacobian " << nlp.constraint_name(r) << " / " << nlp.variable_name(c);
    }
  }

  // Hessian of sigma f + lambda' g against differences of the exact gradient and Jacobian.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  std::vector<double> lambda(m);
  for (double& l : lambda) l = dist(rng);
  const double sigma = 0.7;
  const int hnz = nlp.hessian_nonzeros();
  std::vector<int> hr(hnz), hc(hnz);
  std::vector<double> hv(hnz);
  nlp.hessian_structure(hr.data(), hc.data());
  ASSERT_TRUE(nlp.hessian(x.data(), sigma, lambda.data(), hv.data())) << nlp.failure_message();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < hnz; ++k) {
    ASSERT_GE(hr[k], hc[k]) << "Hessian structure must be lower triangular";
    H(hr[k], hc[k]) += hv[k];
    if (hr[k] != hc[k]) H(hc[k], hr[k]) += hv[k];
  }
  auto lagrangian_gradient = [&](const std::vector<double>& at, Eigen::VectorXd* out) {
    std::vector<double> gr(n), vals(nnz);
    ASSERT_TRUE(nlp.gradient(at.data(), gr.data()));
    ASSERT_TRUE(nlp.jacobian(at.data(), vals.data()));
    *out = Eigen::Map<Eigen::VectorXd>(gr.data(), n) * sigma;
    for (int k = 0; k < nnz; ++k) (*out)(jc[k]) += lambda[jr[k]] * vals[k];
  };
  Eigen::VectorXd lp, lm;
  for (int c = 0; c < n; ++c) {
    xp = x;
    xp[c] = x[c] + h;
    lagrangian_gradient(xp, &lp);
    xp[c] = x[c] - h;
    lagrangian_gradient(xp, &lm);
    for (int r = 0; r < n; ++r) {
      const double d = (lp(r) - lm(r)) / (2 * h);
      EXPECT_NEAR(H(r, c), d, tolerance * scale_of(d))
          << "Hessian " << nlp.variable_name(r) << " / " << nlp.variable_name(c);
    }
  }
}

ProblemFile LoadProblem(const std::string& yaml, PluginHost& host) {
  const Config root = Config::from_yaml_string(yaml, "test.yaml");
  return load_problem(root, host, SourcePath("tests"));
}

SolveResult SolveYaml(const std::string& yaml, PluginHost& host) {
  ProblemFile pf = LoadProblem(yaml, host);
  auto backend = host.make_backend(pf.backend, pf.backend_params);
  std::string why;
  EXPECT_TRUE(backend->validate(pf.solver, &why)) << why;
  return solve_problem(pf.problem, *backend, pf.solver, pf.dense_samples);
}

std::string SourcePath(const std::string& relative) {
  return std::string(GALILEO_SOURCE_DIR) + "/" + relative;
}

std::string GalileoExecutable() { return std::string(GALILEO_BINARY_DIR) + "/bin/galileo"; }

SolverOptions StrictIpoptOptions(double tolerance) {
  SolverOptions o;
  o.tolerance = tolerance;
  o.constraint_tolerance = tolerance;
  o.backend_options = Config::from_yaml_string("{bound_relax_factor: 0}");
  return o;
}

}  // namespace galileo::testing
