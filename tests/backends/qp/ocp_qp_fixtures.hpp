#pragma once

// Random stage QPs and their dense assembly, shared by the Riccati and interior-point tests,
// and the transcribed two-phase problem the condenser tests use.
// The dense layout stacks w = (u_0, x_0, u_1, x_1, ..., u_N, x_N) and, for the KKT system,
// the dynamics multipliers pi_0..pi_{N-1} after it.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "galileo/core/nlp.hpp"
#include "galileo/qp/ocp_ipm.hpp"
#include "galileo/qp/ocp_qp.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::qp::testing {

struct Sizes {
  int N = 5;
  int nx_min = 1, nx_max = 6;
  int nu_min = 0, nu_max = 4;
  bool eliminate_x0 = false;    ///< nx_0 = 0
  bool no_last_control = true;  ///< nu_N = 0
  int ng_max = 0;
};

inline Eigen::MatrixXd random_matrix(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> normal;
  return Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return normal(rng); });
}

inline Eigen::MatrixXd random_spd(std::mt19937& rng, int n, double shift = 0.1) {
  const Eigen::MatrixXd M = random_matrix(rng, n, n);
  return M * M.transpose() / std::max(n, 1) + shift * Eigen::MatrixXd::Identity(n, n);
}

/// A random unconstrained stage LQ with a positive definite stage Hessian [R S; S^T Q]
/// (S != 0), random dynamics scaled to be about stable, and random linear terms.
inline OcpQp random_lq(std::mt19937& rng, const Sizes& z) {
  std::uniform_int_distribution<int> nx_d(z.nx_min, z.nx_max), nu_d(z.nu_min, z.nu_max),
      ng_d(0, z.ng_max);
  std::vector<int> nx(z.N + 1), nu(z.N + 1), ng(z.N + 1);
  for (int k = 0; k <= z.N; ++k) {
    nx[k] = nx_d(rng);
    nu[k] = nu_d(rng);
    ng[k] = ng_d(rng);
  }
  if (z.eliminate_x0) nx[0] = 0;
  if (z.no_last_control) nu[z.N] = 0;
  OcpQp qp;
  for (int k = 0; k <= z.N; ++k) {
    const int nn = k < z.N ? nx[k + 1] : 0;
    OcpQpStage s = OcpQpStage::zero(nx[k], nu[k], nn, ng[k]);
    const Eigen::MatrixXd H = random_spd(rng, nu[k] + nx[k]);
    s.R = H.topLeftCorner(nu[k], nu[k]);
    s.S = H.topRightCorner(nu[k], nx[k]);
    s.Q = H.bottomRightCorner(nx[k], nx[k]);
    s.r = random_matrix(rng, nu[k], 1);
    s.q = random_matrix(rng, nx[k], 1);
    s.A = random_matrix(rng, nn, nx[k]) / std::sqrt(std::max(nx[k], 1));
    s.B = random_matrix(rng, nn, nu[k]);
    s.b = random_matrix(rng, nn, 1);
    s.C = random_matrix(rng, ng[k], nx[k]);
    s.D = random_matrix(rng, ng[k], nu[k]);
    qp.stages.push_back(std::move(s));
  }
  return qp;
}

/// Offsets of each stage's (u, x) in the dense layout, and the total.
inline std::vector<int> offsets(const OcpQp& qp, int* total) {
  std::vector<int> off;
  int n = 0;
  for (const OcpQpStage& s : qp.stages) {
    off.push_back(n);
    n += s.nu() + s.nx();
  }
  *total = n;
  return off;
}

/// The dense Hessian and gradient of the cost over w.
inline void dense_cost(const OcpQp& qp, Eigen::MatrixXd* H, Eigen::VectorXd* g) {
  int n = 0;
  const std::vector<int> off = offsets(qp, &n);
  *H = Eigen::MatrixXd::Zero(n, n);
  *g = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    const OcpQpStage& s = qp.stages[k];
    const int o = off[k], nu = s.nu(), nx = s.nx();
    H->block(o, o, nu, nu) = s.R;
    H->block(o, o + nu, nu, nx) = s.S;
    H->block(o + nu, o, nx, nu) = s.S.transpose();
    H->block(o + nu, o + nu, nx, nx) = s.Q;
    g->segment(o, nu) = s.r;
    g->segment(o + nu, nx) = s.q;
  }
}

/// The dynamics as dense rows E w = -b: A x_k + B u_k - x_{k+1} = -b_k.
inline void dense_dynamics(const OcpQp& qp, Eigen::MatrixXd* E, Eigen::VectorXd* rhs) {
  int n = 0;
  const std::vector<int> off = offsets(qp, &n);
  int m = 0;
  for (int k = 0; k < qp.horizon(); ++k) m += qp.stages[k + 1].nx();
  *E = Eigen::MatrixXd::Zero(m, n);
  *rhs = Eigen::VectorXd::Zero(m);
  int row = 0;
  for (int k = 0; k < qp.horizon(); ++k) {
    const OcpQpStage& s = qp.stages[k];
    const int nn = qp.stages[k + 1].nx();
    E->block(row, off[k], nn, s.nu()) = s.B;
    E->block(row, off[k] + s.nu(), nn, s.nx()) = s.A;
    E->block(row, off[k + 1] + qp.stages[k + 1].nu(), nn, nn) = -Eigen::MatrixXd::Identity(nn, nn);
    rhs->segment(row, nn) = -s.b;
    row += nn;
  }
}

/// The general rows as dense rows over w.
inline void dense_rows(const OcpQp& qp, Eigen::MatrixXd* G, Eigen::VectorXd* lo,
                       Eigen::VectorXd* hi) {
  int n = 0;
  const std::vector<int> off = offsets(qp, &n);
  int m = 0;
  for (const OcpQpStage& s : qp.stages) m += s.ng();
  *G = Eigen::MatrixXd::Zero(m, n);
  lo->resize(m);
  hi->resize(m);
  int row = 0;
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    const OcpQpStage& s = qp.stages[k];
    G->block(row, off[k], s.ng(), s.nu()) = s.D;
    G->block(row, off[k] + s.nu(), s.ng(), s.nx()) = s.C;
    lo->segment(row, s.ng()) = s.lg;
    hi->segment(row, s.ng()) = s.ug;
    row += s.ng();
  }
}

/// Stacks (u, x) of a solution into w.
// The stage blocks [R S; S^T Q] of qp, as the Riccati recursion takes them.
inline std::vector<Eigen::MatrixXd> hessians(const OcpQp& qp) {
  std::vector<Eigen::MatrixXd> H;
  for (const OcpQpStage& s : qp.stages) {
    Eigen::MatrixXd h(s.nu() + s.nx(), s.nu() + s.nx());
    h << s.R, s.S, s.S.transpose(), s.Q;
    H.push_back(h);
  }
  return H;
}

// Two phases of fixed duration joined by a jump, with a path constraint and state bounds
// that stay inactive, so that the subproblem is an equality-constrained QP.
inline const char* const kTwoPhases = R"(
name: two_phases
phases:
  - name: a
    dynamics: {type: van_der_pol, mu: 0.7}
    segments: 3
    degree: 4
    segment_fractions: [1, 2, 1.5]
    duration: 1.3
    initial_state: [1.0, 0.0]
    state_bounds: {lower: [-30, -30], upper: [30, 30]}
    running_cost: {type: quadratic, state_weights: [1, 0.5], control_weights: [0.1]}
    path_constraints:
      - {type: linear, state: [[1, 1]], control: [[0.5]], lower: [-40], upper: [40]}
    jump: {type: affine, matrix: [[1, 0.2], [0, 0.9]], offset: [0.1, 0]}
  - name: b
    dynamics: {type: van_der_pol, mu: 1.1}
    segments: 2
    degree: 3
    duration: 0.8
    final_state: [0.2, -0.1]
    running_cost: {type: quadratic, state_weights: [1, 1], control_weights: [1]}
)";

// What the condenser takes: an NLP's derivatives at its initial point moved by
// 0.05 sin(1 + i) (bound-fixed variables left where they are if keep_fixed), with the
// Hessian at the multipliers 0.1 cos(0.3 j). False if an evaluation fails.
struct Linearization {
  std::vector<double> x, lambda0, grad, g, jac, hess;
};
inline bool linearize(Nlp& nlp, bool keep_fixed, Linearization* out) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  Linearization& l = *out;
  std::vector<double> xl(n), xu(n), gl(m), gu(m);
  nlp.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  l.x.resize(n);
  nlp.initial_point(l.x.data());
  for (int i = 0; i < n; ++i)
    if (!keep_fixed || xl[i] != xu[i]) l.x[i] += 0.05 * std::sin(1.0 + i);
  l.lambda0.resize(m);
  for (int j = 0; j < m; ++j) l.lambda0[j] = 0.1 * std::cos(0.3 * j);
  l.grad.resize(n);
  l.g.resize(m);
  l.jac.resize(nlp.jacobian_nonzeros());
  l.hess.resize(nlp.hessian_nonzeros());
  return nlp.gradient(l.x.data(), l.grad.data()) && nlp.constraints(l.x.data(), l.g.data()) &&
         nlp.jacobian(l.x.data(), l.jac.data()) &&
         nlp.hessian(l.x.data(), 1.0, l.lambda0.data(), l.hess.data());
}

inline Eigen::VectorXd stack(const OcpQpSolution& s) {
  Eigen::Index n = 0;
  for (std::size_t k = 0; k < s.u.size(); ++k) n += s.u[k].size() + s.x[k].size();
  Eigen::VectorXd w(n);
  Eigen::Index o = 0;
  for (std::size_t k = 0; k < s.u.size(); ++k) {
    w.segment(o, s.u[k].size()) = s.u[k];
    o += s.u[k].size();
    w.segment(o, s.x[k].size()) = s.x[k];
    o += s.x[k].size();
  }
  return w;
}

// Bounds around a value: none, one side or both, some tight (active at the optimum likely).
inline void bounds_around(std::mt19937& rng, double v, double* lo, double* hi) {
  std::uniform_real_distribution<double> unif(0, 1);
  const double kind = unif(rng);
  *lo = kind < 0.3 ? -kInfinity : v - (kind < 0.45 ? 0.0 : unif(rng));
  *hi = kind > 0.8 ? kInfinity : v + (kind > 0.65 ? 0.0 : unif(rng));
}

/// A random stage QP with a known feasible trajectory inside its bounds and rows (into
/// *feasible if given).
inline OcpQp random_feasible_qp(std::mt19937& rng, bool fix_x0, OcpQpSolution* feasible = nullptr) {
  Sizes z;
  z.N = std::uniform_int_distribution<int>(1, 10)(rng);
  z.nx_max = 5;
  z.nu_min = 1;
  z.nu_max = 4;
  z.ng_max = 3;
  z.no_last_control = std::uniform_int_distribution<int>(0, 1)(rng) == 1;
  OcpQp qp = random_lq(rng, z);
  OcpQpSolution f;
  f.resize(qp);
  f.x[0] = random_matrix(rng, qp.stages[0].nx(), 1);
  for (int k = 0; k <= qp.horizon(); ++k) {
    OcpQpStage& s = qp.stages[k];
    f.u[k] = random_matrix(rng, s.nu(), 1);
    if (k < qp.horizon()) f.x[k + 1] = s.A * f.x[k] + s.B * f.u[k] + s.b;
    for (int i = 0; i < s.nu(); ++i) bounds_around(rng, f.u[k][i], &s.lbu[i], &s.ubu[i]);
    for (int i = 0; i < s.nx(); ++i) bounds_around(rng, f.x[k][i], &s.lbx[i], &s.ubx[i]);
    const Eigen::VectorXd rows = s.C * f.x[k] + s.D * f.u[k];
    for (int i = 0; i < s.ng(); ++i) bounds_around(rng, rows[i], &s.lg[i], &s.ug[i]);
  }
  if (fix_x0) qp.stages[0].lbx = qp.stages[0].ubx = f.x[0];
  if (feasible) *feasible = f;
  return qp;
}

inline OcpIpm::Options tight() {
  OcpIpm::Options o;
  o.tol_stationarity = 1e-9;
  o.tol_feasibility = o.tol_complementarity = 1e-10;
  return o;
}

// The solver's own KKT conditions in the dense layout, as the largest violation.
inline double kkt_violation(const OcpQp& qp, const OcpQpSolution& s) {
  Eigen::MatrixXd H, E, G;
  Eigen::VectorXd g, e, glo, ghi;
  dense_cost(qp, &H, &g);
  dense_dynamics(qp, &E, &e);
  dense_rows(qp, &G, &glo, &ghi);
  const Eigen::VectorXd w = stack(s);
  Eigen::VectorXd pi(E.rows()), lw(w.size()), lg(G.rows());
  Eigen::Index o = 0, ow = 0, og = 0;
  for (int k = 0; k <= qp.horizon(); ++k) {
    if (k < qp.horizon()) pi.segment(o, s.pi[k].size()) = s.pi[k], o += s.pi[k].size();
    lw.segment(ow, s.lam_u[k].size()) = s.lam_u[k], ow += s.lam_u[k].size();
    lw.segment(ow, s.lam_x[k].size()) = s.lam_x[k], ow += s.lam_x[k].size();
    lg.segment(og, s.lam_g[k].size()) = s.lam_g[k], og += s.lam_g[k].size();
  }
  double v = (H * w + g + E.transpose() * pi + lw + G.transpose() * lg).lpNorm<Eigen::Infinity>();
  v = std::max(v, (E * w - e).lpNorm<Eigen::Infinity>());
  // Signs: an upper side's multiplier is >= 0, a lower side's <= 0, zero off an active side.
  std::vector<double> lo, hi;
  for (const OcpQpStage& st : qp.stages) {
    for (int i = 0; i < st.nu(); ++i) lo.push_back(st.lbu[i]), hi.push_back(st.ubu[i]);
    for (int i = 0; i < st.nx(); ++i) lo.push_back(st.lbx[i]), hi.push_back(st.ubx[i]);
  }
  auto side = [&v](double val, double lam, double l, double h) {
    v = std::max({v, l - val, val - h});
    if (lam > 0) v = std::max(v, lam * std::fabs(h - val));  // complementarity
    if (lam < 0) v = std::max(v, -lam * std::fabs(val - l));
  };
  for (Eigen::Index i = 0; i < w.size(); ++i) side(w[i], lw[i], lo[i], hi[i]);
  const Eigen::VectorXd gw = G * w;
  for (Eigen::Index i = 0; i < gw.size(); ++i) side(gw[i], lg[i], glo[i], ghi[i]);
  return v;
}

}  // namespace galileo::qp::testing
