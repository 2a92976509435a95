#include "galileo/qp/ocp_ipm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace galileo::qp {

namespace {

bool all_finite(const OcpQpSolution& z) {
  for (const auto* vs : {&z.u, &z.x, &z.pi, &z.lam_u, &z.lam_x, &z.lam_g})
    for (const Eigen::VectorXd& v : *vs)
      if (!v.allFinite()) return false;
  return true;
}

// Slacks and multipliers are kept off zero (as HPIPM does, at 1e-16).
constexpr double kTiny = 1e-16;
// Steps stop short of the boundary by this fraction [Nocedal & Wright, eq. 16.66].
constexpr double kFractionToBoundary = 0.995;
// A general row with at most this many entries adds its outer product entry by entry.
constexpr int kSparseRow = 8;

double inf_norm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

// Largest alpha in (0, 1] with x + alpha dx >= 0 on the masked entries.
double step_to_boundary(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                        const Eigen::VectorXd& mask, double alpha) {
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (mask[i] > 0.0 && dx[i] < 0.0) alpha = std::min(alpha, -x[i] / dx[i]);
  return alpha;
}

}  // namespace

OcpIpm::OcpIpm(const OcpQp& qp) : OcpIpm(qp, Options()) {}

OcpIpm::OcpIpm(const OcpQp& qp, Options options)
    : options_(options), riccati_(qp, options.riccati) {
  const std::size_t n = qp.stages.size();
  st_.resize(n);
  Hbar_.resize(n);
  gbar_.resize(n);
  rb_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const OcpQpStage& q = qp.stages[k];
    Stage& s = st_[k];
    s.nu = q.nu();
    s.nx = q.nx();
    s.ng = q.ng();
    const int nz = s.nu + s.nx, nc = nz + s.ng;
    s.H.resize(nz, nz);
    Hbar_[k].resize(nz, nz);
    gbar_[k].resize(nz);
    rb_[k].resize(q.b.size());
    for (auto* v : {&s.lo, &s.hi, &s.ml, &s.mu, &s.me, &s.y,  &s.dy,  &s.re,  &s.v,   &s.tl, &s.tu,
                    &s.ll, &s.lu, &s.rl, &s.ru, &s.w,  &s.dv, &s.dtl, &s.dtu, &s.dll, &s.dlu})
      v->resize(nc);
    s.rg.resize(nz);
    s.W.resize(s.ng, s.nu + s.nx);
    s.dense_rows.resize(s.ng);
    s.sparse_rows.resize(s.ng);
    s.sparse_start.resize(s.ng + 1);
    s.sparse_col.resize(s.ng * kSparseRow);
    s.sparse_val.resize(s.ng * kSparseRow);
    s.gbar.resize(nz);
    s.Ru.resize(s.nu);
    s.Sx.resize(s.nu);
    s.Qx.resize(s.nx);
  }
  step_.resize(qp);
  correction_.resize(qp);
  res_g_ = gbar_;
  res_b_ = rb_;
  factorization_.message.reserve(Riccati::kMessageCapacity);
}

void OcpIpm::sort_rows(const OcpQpStage& q, Stage* s) const {
  const int nu = s->nu, nx = s->nx;
  s->n_dense = s->n_sparse = 0;
  int e = 0;
  s->sparse_start[0] = 0;
  for (int r = 0; r < s->ng; ++r) {
    int count = 0;
    for (int j = 0; j < nu && count <= kSparseRow; ++j) count += q.D(r, j) != 0.0;
    for (int j = 0; j < nx && count <= kSparseRow; ++j) count += q.C(r, j) != 0.0;
    if (count > kSparseRow) {
      s->dense_rows[s->n_dense++] = r;
      continue;
    }
    for (int j = 0; j < nu + nx; ++j) {
      const double v = j < nu ? q.D(r, j) : q.C(r, j - nu);
      if (v == 0.0) continue;
      s->sparse_col[e] = j;
      s->sparse_val[e++] = v;
    }
    s->sparse_rows[s->n_sparse++] = r;
    s->sparse_start[s->n_sparse] = e;
  }
}

// Dense rows as one symmetric rank update W^T W, W = Sigma^(1/2) [D C] (BLAS-3, half the
// flops of the general product); the sparse ones entry by entry. On the Go1's MPC stages (66
// rows on 96 variables, 30 of them friction cones of about 3 entries) the dense update of
// all rows was most of an interior-point iteration.
void OcpIpm::add_rows_term(const OcpQpStage& q, Stage& s, Eigen::MatrixXd* Hbar) const {
  const int nu = s.nu, nx = s.nx;
  const auto sigma = s.dv.tail(s.ng);
  for (int i = 0; i < s.n_dense; ++i) {
    const int r = s.dense_rows[i];
    const double w = std::sqrt(sigma[r]);
    s.W.row(i).head(nu) = w * q.D.row(r);
    s.W.row(i).tail(nx) = w * q.C.row(r);
  }
  if (s.n_dense > 0)
    Hbar->selfadjointView<Eigen::Lower>().rankUpdate(s.W.topRows(s.n_dense).transpose());
  for (int i = 0; i < s.n_sparse; ++i) {
    const double sg = sigma[s.sparse_rows[i]];
    for (int a = s.sparse_start[i]; a < s.sparse_start[i + 1]; ++a)
      for (int b = s.sparse_start[i]; b <= a;
           ++b)  // columns ascend: (a, b) is in the lower triangle
        (*Hbar)(s.sparse_col[a], s.sparse_col[b]) += sg * s.sparse_val[a] * s.sparse_val[b];
  }
}

// Everything but cold_restart back to an unsolved summary; the message keeps its capacity.
void OcpIpm::clear(Summary* sum) {
  sum->status = Status::kInvalid;
  sum->iterations = 0;
  sum->objective = sum->res_stationarity = sum->res_dynamics = sum->res_rows = sum->mu = 0.0;
  sum->max_multiplier = 0.0;
  sum->regularized = false;
  sum->message.clear();
}

bool OcpIpm::take_multipliers(const OcpQp& qp, const OcpQpSolution& z) {
  if (!z.fits(qp)) return false;
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    Stage& s = st_[k];
    s.w.head(s.nu) = z.lam_u[k];
    s.w.segment(s.nu, s.nx) = z.lam_x[k];
    s.w.tail(s.ng) = z.lam_g[k];
  }
  return true;
}

double OcpIpm::objective_of(const OcpQp& qp, const OcpQpSolution& z) {
  double f = 0.0;
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    const OcpQpStage& q = qp.stages[k];
    Stage& s = st_[k];
    const Eigen::VectorXd& u = z.u[k];
    const Eigen::VectorXd& x = z.x[k];
    s.Ru.noalias() = q.R * u;
    s.Sx.noalias() = q.S * x;
    s.Qx.noalias() = q.Q * x;
    f += 0.5 * u.dot(s.Ru) + u.dot(s.Sx) + 0.5 * x.dot(s.Qx) + q.r.dot(u) + q.q.dot(x);
  }
  return f;
}

void OcpIpm::row_values(const OcpQpStage& q, const Eigen::VectorXd& u, const Eigen::VectorXd& x,
                        Eigen::VectorXd* v) const {
  const int nu = q.nu(), nx = q.nx(), ng = q.ng();
  v->head(nu) = u;
  v->segment(nu, nx) = x;
  auto g = v->tail(ng);
  g.noalias() = q.C * x;
  g.noalias() += q.D * u;
}

void OcpIpm::add_rows_transposed(const OcpQpStage& q, const Eigen::VectorXd& y,
                                 Eigen::VectorXd* out) const {
  const int nu = q.nu(), nx = q.nx(), ng = q.ng();
  *out += y.head(nu + nx);
  out->head(nu).noalias() += q.D.transpose() * y.tail(ng);
  out->tail(nx).noalias() += q.C.transpose() * y.tail(ng);
}

void OcpIpm::residuals(const OcpQp& qp, const OcpQpSolution& z) {
  const int N = qp.horizon();
  for (int k = 0; k <= N; ++k) {
    const OcpQpStage& q = qp.stages[k];
    Stage& s = st_[k];
    const int nu = s.nu, nx = s.nx;
    s.rg.head(nu) = q.r;
    s.rg.head(nu).noalias() += q.R * z.u[k];
    s.rg.head(nu).noalias() += q.S * z.x[k];
    s.rg.tail(nx) = q.q;
    s.rg.tail(nx).noalias() += q.S.transpose() * z.u[k];
    s.rg.tail(nx).noalias() += q.Q * z.x[k];
    if (k < N) {
      s.rg.head(nu).noalias() += q.B.transpose() * z.pi[k];
      s.rg.tail(nx).noalias() += q.A.transpose() * z.pi[k];
      rb_[k] = q.b - z.x[k + 1];
      rb_[k].noalias() += q.A * z.x[k];
      rb_[k].noalias() += q.B * z.u[k];
    }
    if (k > 0) s.rg.tail(nx) -= z.pi[k - 1];
    s.w = s.lu - s.ll + s.y;
    add_rows_transposed(q, s.w, &s.rg);
    row_values(q, z.u[k], z.x[k], &s.v);
    s.rl = (s.v - s.lo - s.tl).cwiseProduct(s.ml);
    s.ru = (s.hi - s.v - s.tu).cwiseProduct(s.mu);
    s.re = (s.v - s.lo).cwiseProduct(s.me);
  }
}

double OcpIpm::complementarity() const {
  if (n_ineq_ == 0) return 0.0;
  double sum = 0.0;
  for (const Stage& s : st_)
    sum += s.tl.cwiseProduct(s.ll).dot(s.ml) + s.tu.cwiseProduct(s.lu).dot(s.mu);
  return sum / n_ineq_;
}

double OcpIpm::complementarity_after(double a) const {
  if (n_ineq_ == 0) return 0.0;
  double sum = 0.0;
  for (const Stage& s : st_)
    sum += (s.tl + a * s.dtl).cwiseProduct(s.ll + a * s.dll).dot(s.ml) +
           (s.tu + a * s.dtu).cwiseProduct(s.lu + a * s.dlu).dot(s.mu);
  return sum / n_ineq_;
}

double OcpIpm::max_step() const {
  double a = 1e300;
  for (const Stage& s : st_) {
    a = step_to_boundary(s.tl, s.dtl, s.ml, a);
    a = step_to_boundary(s.tu, s.dtu, s.mu, a);
    a = step_to_boundary(s.ll, s.dll, s.ml, a);
    a = step_to_boundary(s.lu, s.dlu, s.mu, a);
  }
  return a;
}

// The reduced Newton system [Rao, Wright & Rawlings 1998; HPIPM eq. 6]: with complementarity
// residuals r_m = t lambda - sigma mu (+ dt_aff dlambda_aff), the row steps are eliminated through
// dt_l = V dz + r_l, dt_u = r_u - V dz, dlambda = -(r_m + lambda dt) / t, leaving the LQ
// with gradient r_g - V^T w, w = (r_mu + lambda_u r_u) / t_u - (r_ml + lambda_l r_l) / t_l.
void OcpIpm::direction(const OcpQp& qp, double sigma_mu, bool with_correction) {
  const int N = qp.horizon();
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[k];
    // w holds the complementarity residuals first (dtl, dll: the affine step, if used).
    for (Eigen::Index i = 0; i < s.w.size(); ++i) {
      double rml = s.tl[i] * s.ll[i] - sigma_mu, rmu = s.tu[i] * s.lu[i] - sigma_mu;
      if (with_correction) {
        rml += s.dtl[i] * s.dll[i];
        rmu += s.dtu[i] * s.dlu[i];
      }
      s.dtl[i] = rml * s.ml[i];  // kept for the back-substitution below
      s.dtu[i] = rmu * s.mu[i];
      s.w[i] = s.mu[i] * (rmu + s.lu[i] * s.ru[i]) / s.tu[i] -
               s.ml[i] * (rml + s.ll[i] * s.rl[i]) / s.tl[i] -
               s.me[i] * s.re[i] / options_.equality_regularization;
    }
    gbar_[k] = s.rg;
    gbar_[k] -= s.w.head(s.nu + s.nx);
    const OcpQpStage& q = qp.stages[k];
    gbar_[k].head(s.nu).noalias() -= q.D.transpose() * s.w.tail(s.ng);
    gbar_[k].tail(s.nx).noalias() -= q.C.transpose() * s.w.tail(s.ng);
  }
  riccati_.solve(qp, gbar_, rb_, &step_);
  // The predictor sets only the centring and the corrector's second-order term: refining
  // the step taken is enough (a tenth of an iteration saved on the Go1's MPC).
  for (int r = 0; with_correction && r < options_.refinement_steps; ++r) refine(qp);
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[k];
    row_values(qp.stages[k], step_.u[k], step_.x[k], &s.dv);
    for (Eigen::Index i = 0; i < s.w.size(); ++i) {
      const double rml = s.dtl[i], rmu = s.dtu[i];
      s.dtl[i] = s.ml[i] * (s.dv[i] + s.rl[i]);
      s.dtu[i] = s.mu[i] * (s.ru[i] - s.dv[i]);
      s.dll[i] = -s.ml[i] * (rml + s.ll[i] * s.dtl[i]) / s.tl[i];
      s.dlu[i] = -s.mu[i] * (rmu + s.lu[i] * s.dtu[i]) / s.tu[i];
      s.dy[i] = s.me[i] * (s.dv[i] + s.re[i]) / options_.equality_regularization;
    }
  }
}

// One step of iterative refinement on the reduced LQ: its residual, solved with the same
// factors, corrects the step. Under a Sigma of 1e12 and more the recursion alone loses
// digits in the directions the large entries do not cover.
void OcpIpm::refine(const OcpQp& qp) {
  const int N = qp.horizon();
  for (int k = 0; k <= N; ++k) {
    const Stage& s = st_[k];
    const OcpQpStage& q = qp.stages[k];
    Eigen::VectorXd& rz = res_g_[k];
    rz = gbar_[k];
    // Hbar's lower triangle is the stage's (see iterate); empty blocks are skipped, as
    // Eigen's self-adjoint product binds a reference into their null data (UBSan).
    const Eigen::MatrixXd& H = Hbar_[k];
    if (s.nu > 0)
      rz.head(s.nu).noalias() +=
          H.topLeftCorner(s.nu, s.nu).selfadjointView<Eigen::Lower>() * step_.u[k];
    rz.head(s.nu).noalias() += H.bottomLeftCorner(s.nx, s.nu).transpose() * step_.x[k];
    rz.tail(s.nx).noalias() += H.bottomLeftCorner(s.nx, s.nu) * step_.u[k];
    if (s.nx > 0)
      rz.tail(s.nx).noalias() +=
          H.bottomRightCorner(s.nx, s.nx).selfadjointView<Eigen::Lower>() * step_.x[k];
    if (k < N) {
      rz.head(s.nu).noalias() += q.B.transpose() * step_.pi[k];
      rz.tail(s.nx).noalias() += q.A.transpose() * step_.pi[k];
      res_b_[k] = rb_[k] - step_.x[k + 1];
      res_b_[k].noalias() += q.A * step_.x[k];
      res_b_[k].noalias() += q.B * step_.u[k];
    }
    if (k > 0) rz.tail(s.nx) -= step_.pi[k - 1];
  }
  double r = 0.0, scale = 0.0;
  for (int k = 0; k <= N; ++k) {
    r = std::max(r, inf_norm(res_g_[k]));
    scale = std::max(scale, inf_norm(gbar_[k]));
    if (k < N) {
      r = std::max(r, inf_norm(res_b_[k]));
      scale = std::max(scale, inf_norm(rb_[k]));
    }
  }
  if (r <= options_.refinement_tolerance * std::max(1.0, scale)) return;
  riccati_.solve(qp, res_g_, res_b_, &correction_);
  for (int k = 0; k <= N; ++k) {
    step_.u[k] += correction_.u[k];
    step_.x[k] += correction_.x[k];
    if (k < N) step_.pi[k] += correction_.pi[k];
  }
}

// A downhill step from a near-singular or regularized system, unblocked and enormous against
// the iterate: no curvature along a feasible ray.
bool OcpIpm::unbounded_ray(const OcpQp& qp, const OcpQpSolution& z) const {
  double step = 0.0, size = 0.0, slope = 0.0;
  for (int k = 0; k <= qp.horizon(); ++k) {
    step = std::max({step, inf_norm(step_.u[k]), inf_norm(step_.x[k])});
    size = std::max({size, inf_norm(z.u[k]), inf_norm(z.x[k])});
    slope += st_[k].rg.head(st_[k].nu).dot(step_.u[k]) + st_[k].rg.tail(st_[k].nx).dot(step_.x[k]);
  }
  return slope < 0.0 && step > options_.unbounded_step * (1.0 + size);
}

int OcpIpm::misfit(const OcpQp& qp) const {
  if (qp.stages.size() != st_.size()) return kOtherHorizon;
  for (std::size_t k = 0; k < st_.size(); ++k) {
    const OcpQpStage& q = qp.stages[k];
    if (q.nu() != st_[k].nu || q.nx() != st_[k].nx || q.ng() != st_[k].ng)
      return static_cast<int>(k);
  }
  return kFits;
}

bool OcpIpm::fits(const OcpQp& qp) const { return misfit(qp) == kFits; }

OcpIpm::Summary OcpIpm::solve(const OcpQp& qp, OcpQpSolution* z) {
  Summary sum;
  solve(qp, z, &sum);
  return sum;
}

void OcpIpm::solve(const OcpQp& qp, OcpQpSolution* z, Summary* out) {
  Summary& sum = *out;
  clear(&sum);
  sum.cold_restart = false;
  // The sizes and bounds before the iterations; the pass over all of the QP's entries for
  // non-finite numbers only after a solve that failed: such a number spreads to the point,
  // and a solve is solved only with a finite one (below).
  if (std::string e = qp.check_sizes_and_bounds(); !e.empty()) {
    sum.message = "invalid QP: " + e;
    return;
  }
  if (const int k = misfit(qp); k == kOtherHorizon) {
    sum.message = "invalid QP: sizes differ from the ones the solver was made for";
    return;
  } else if (k != kFits) {
    sum.message = "invalid QP: stage " + std::to_string(k) + " sizes differ from the solver's";
    return;
  }
  const bool warm = options_.warm_start && take_multipliers(qp, *z);
  iterate(qp, z, &sum, warm);
  if (warm && sum.status != Status::kSolved) {
    // A warm start is a guess: from a poor one the multipliers can grow as they do on an
    // infeasible QP. Only a cold start's verdict is reported.
    const int warm_iterations = sum.iterations;
    iterate(qp, z, &sum, false);
    sum.iterations += warm_iterations;
    sum.cold_restart = true;
  }
  // A residual's norm can pass over a NaN (Eigen's max keeps the number it compares it
  // with), so a solve is taken as solved only with a finite point.
  if (sum.status == Status::kSolved && !all_finite(*z)) {
    sum.status = Status::kNumerical;
    sum.message.assign("the solution holds a non-finite number");
  }
  if (sum.status != Status::kSolved) {
    if (std::string e = qp.check(); !e.empty()) {
      sum.status = Status::kInvalid;
      sum.message = "invalid QP: " + e;
    }
  }
}

void OcpIpm::iterate(const OcpQp& qp, OcpQpSolution* z, Summary* out, bool warm) {
  Summary& sum = *out;
  const int N = qp.horizon();
  clear(&sum);
  if (warm) {
    for (int k = 0; k <= N; ++k)
      for (auto* v : {&z->u[k], &z->x[k], &z->pi[k], &z->lam_u[k], &z->lam_x[k], &z->lam_g[k]})
        v->setZero();
  } else {
    z->resize(qp);
  }

  start(qp, *z, warm);
  sum.status = Status::kMaxIterations;
  for (int it = 0;; ++it) {
    bool feasible = false;
    if (stop(qp, *z, it, &sum, &feasible)) break;
    barrier_hessians(qp);
    riccati_.factorize(qp, Hbar_, &factorization_);
    const Riccati::Summary& f = factorization_;
    if (f.status == Riccati::Status::kSingular) {
      // Sigma overflowing the recursion while the rows stay violated: infeasible.
      sum.status = !feasible && sum.max_multiplier > options_.infeasible_multiplier
                       ? Status::kInfeasible
                       : Status::kSingular;
      char m[kMessageCapacity];
      std::snprintf(m, sizeof m, "iteration %d (mu %g, largest multiplier %g): %s", it, sum.mu,
                    sum.max_multiplier, f.message.c_str());
      sum.message.assign(m);
      break;
    }
    sum.regularized = sum.regularized || f.status == Riccati::Status::kRegularized;

    // Predictor (affine scaling), then Mehrotra's centring and corrector on the same factors.
    const double mu = sum.mu;
    direction(qp, 0.0, false);
    const double a_aff = std::min(1.0, max_step());
    const double mu_aff = complementarity_after(a_aff);
    const double sigma = mu > 0.0 ? std::pow(mu_aff / mu, 3) : 0.0;
    // The centring target stays above a tenth of the tolerance: a smaller mu only inflates
    // Sigma = lambda / t and costs the recursion its accuracy on the other rows.
    direction(qp, std::max(std::min(sigma, 1.0) * mu, 0.1 * options_.tol_complementarity), true);
    const double a_max = max_step();
    // A full step satisfies the linear rows, so the ray starts from a feasible point.
    if (f.status != Riccati::Status::kOk && a_max >= 1.0 && unbounded_ray(qp, *z)) {
      sum.status = Status::kUnbounded;
      break;
    }
    if (a_max < options_.min_step) {
      // Blocked while the rows are still violated: the symptom of an infeasible QP.
      sum.status = feasible ? Status::kMinStep : Status::kInfeasible;
      break;
    }
    const double a = std::min(1.0, kFractionToBoundary * a_max);
    take_step(a, z);
  }
  finish(qp, z, &sum);
}

// z = 0, pi = 0. Cold: slacks at least initial_slack, lambda = mu0 / t. Warm: the given
// multipliers, each pair (t, lambda) centred at warm_start_mu (Options::warm_start).
void OcpIpm::start(const OcpQp& qp, const OcpQpSolution& z, bool warm) {
  const int N = qp.horizon();
  const double mu_w = options_.warm_start_mu, lambda_floor = std::sqrt(mu_w);
  n_ineq_ = 0;
  for (int k = 0; k <= N; ++k) {
    const OcpQpStage& q = qp.stages[k];
    Stage& s = st_[k];
    const int nu = s.nu, nx = s.nx, ng = s.ng;
    s.lo.head(nu) = q.lbu;
    s.lo.segment(nu, nx) = q.lbx;
    s.lo.tail(ng) = q.lg;
    s.hi.head(nu) = q.ubu;
    s.hi.segment(nu, nx) = q.ubx;
    s.hi.tail(ng) = q.ug;
    for (Eigen::Index i = 0; i < s.lo.size(); ++i) {
      s.me[i] = s.lo[i] == s.hi[i] ? 1.0 : 0.0;
      s.ml[i] = std::isfinite(s.lo[i]) && s.me[i] == 0.0 ? 1.0 : 0.0;
      s.mu[i] = std::isfinite(s.hi[i]) && s.me[i] == 0.0 ? 1.0 : 0.0;
      if (!std::isfinite(s.lo[i])) s.lo[i] = 0.0;
      if (!std::isfinite(s.hi[i])) s.hi[i] = 0.0;
    }
    n_ineq_ += static_cast<int>(s.ml.sum() + s.mu.sum());
    sort_rows(q, &s);
    row_values(q, z.u[k], z.x[k], &s.v);
    for (Eigen::Index i = 0; i < s.lo.size(); ++i) {
      if (warm) {
        const double l0 = std::max(-s.w[i], 0.0), u0 = std::max(s.w[i], 0.0);
        s.tl[i] = s.ml[i] > 0 ? std::max(s.v[i] - s.lo[i], mu_w / std::max(l0, lambda_floor)) : 1.0;
        s.tu[i] = s.mu[i] > 0 ? std::max(s.hi[i] - s.v[i], mu_w / std::max(u0, lambda_floor)) : 1.0;
        s.ll[i] = s.ml[i] * std::max(l0, mu_w / s.tl[i]);
        s.lu[i] = s.mu[i] * std::max(u0, mu_w / s.tu[i]);
        s.y[i] = s.me[i] * s.w[i];
        continue;
      }
      s.tl[i] = s.ml[i] > 0 ? std::max(s.v[i] - s.lo[i], options_.initial_slack) : 1.0;
      s.tu[i] = s.mu[i] > 0 ? std::max(s.hi[i] - s.v[i], options_.initial_slack) : 1.0;
      s.ll[i] = s.ml[i] * options_.initial_mu / s.tl[i];
      s.lu[i] = s.mu[i] * options_.initial_mu / s.tu[i];
      s.y[i] = 0.0;
    }
    s.H.topLeftCorner(nu, nu) = q.R;
    s.H.topRightCorner(nu, nx) = q.S;
    s.H.bottomLeftCorner(nx, nu) = q.S.transpose();
    s.H.bottomRightCorner(nx, nx) = q.Q;
  }
}

// The residuals at z into *sum; true when the iteration ends here (its status set).
// *is_feasible: whether the dynamics and the rows hold to tol_feasibility.
bool OcpIpm::stop(const OcpQp& qp, const OcpQpSolution& z, int it, Summary* out,
                  bool* is_feasible) {
  Summary& sum = *out;
  const int N = qp.horizon();
  residuals(qp, z);
  sum.res_stationarity = sum.res_dynamics = sum.res_rows = sum.max_multiplier = 0.0;
  for (int k = 0; k <= N; ++k) {
    const Stage& s = st_[k];
    sum.res_stationarity = std::max(sum.res_stationarity, inf_norm(s.rg));
    if (k < N) sum.res_dynamics = std::max(sum.res_dynamics, inf_norm(rb_[k]));
    sum.res_rows = std::max({sum.res_rows, inf_norm(s.rl), inf_norm(s.ru), inf_norm(s.re)});
    sum.max_multiplier =
        std::max({sum.max_multiplier, inf_norm(s.ll), inf_norm(s.lu), inf_norm(s.y)});
  }
  sum.mu = complementarity();
  sum.iterations = it;
  const bool feasible =
      sum.res_dynamics <= options_.tol_feasibility && sum.res_rows <= options_.tol_feasibility;
  *is_feasible = feasible;
  if (!std::isfinite(sum.res_stationarity + sum.res_dynamics + sum.res_rows + sum.mu)) {
    sum.status = Status::kNumerical;
    sum.message = "a non-finite number appeared in the iterates";
    return true;
  }
  if (feasible && sum.res_stationarity <= options_.tol_stationarity &&
      sum.mu <= options_.tol_complementarity) {
    sum.status = Status::kSolved;
    return true;
  }
  if (!feasible && sum.max_multiplier > options_.divergence_multiplier) {
    sum.status = Status::kInfeasible;
    return true;
  }
  if (it >= options_.max_iterations) {
    // Rows still violated at the end while multipliers grew large: the IPM's symptom of
    // an infeasible QP (there is no certificate).
    if (!feasible && sum.max_multiplier > options_.infeasible_multiplier)
      sum.status = Status::kInfeasible;
    return true;
  }
  return false;
}

// Each stage's H + Sigma (the barrier's and the equalities' diagonal) into Hbar_.
void OcpIpm::barrier_hessians(const OcpQp& qp) {
  const int N = qp.horizon();
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[k];
    const int nu = s.nu, nx = s.nx, ng = s.ng;
    Hbar_[k] = s.H;
    s.dv = s.ml.cwiseProduct(s.ll.cwiseQuotient(s.tl)) +
           s.mu.cwiseProduct(s.lu.cwiseQuotient(s.tu)) + s.me / options_.equality_regularization;
    Hbar_[k].diagonal() += s.dv.head(nu + nx);
    // [D C]^T Sigma [D C] into the lower triangle: the recursion and the refinement read
    // no other (mirroring it was 7% of an iteration on the Go1's MPC).
    if (ng > 0) add_rows_term(qp.stages[k], s, &Hbar_[k]);
  }
}

// z, slacks and multipliers a step a along step_.
void OcpIpm::take_step(double a, OcpQpSolution* z) {
  const int N = static_cast<int>(st_.size()) - 1;
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[k];
    z->u[k] += a * step_.u[k];
    z->x[k] += a * step_.x[k];
    if (k < N) z->pi[k] += a * step_.pi[k];
    s.tl = (s.tl + a * s.dtl).cwiseMax(kTiny).cwiseProduct(s.ml) + (1.0 - s.ml.array()).matrix();
    s.tu = (s.tu + a * s.dtu).cwiseMax(kTiny).cwiseProduct(s.mu) + (1.0 - s.mu.array()).matrix();
    s.ll = (s.ll + a * s.dll).cwiseMax(kTiny).cwiseProduct(s.ml);
    s.lu = (s.lu + a * s.dlu).cwiseMax(kTiny).cwiseProduct(s.mu);
    s.y += a * s.dy;
  }
}

// The multipliers of the rows into z, the objective and the message.
void OcpIpm::finish(const OcpQp& qp, OcpQpSolution* z, Summary* out) {
  Summary& sum = *out;
  const int N = qp.horizon();
  for (int k = 0; k <= N; ++k) {
    Stage& s = st_[k];
    s.w = s.lu - s.ll + s.y;
    z->lam_u[k] = s.w.head(s.nu);
    z->lam_x[k] = s.w.segment(s.nu, s.nx);
    z->lam_g[k] = s.w.tail(s.ng);
  }
  sum.objective = objective_of(qp, *z);
  if (sum.message.empty()) {
    char m[kMessageCapacity];
    std::snprintf(m, sizeof m,
                  "%s after %d iterations (stationarity %g, dynamics %g, rows %g, mu %g, largest "
                  "multiplier %g)",
                  name(sum.status), sum.iterations, sum.res_stationarity, sum.res_dynamics,
                  sum.res_rows, sum.mu, sum.max_multiplier);
    sum.message.assign(m);
  }
}

std::string OcpIpm::to_string(Status s) { return name(s); }

const char* OcpIpm::name(Status s) {
  switch (s) {
    case Status::kSolved:
      return "solved";
    case Status::kMaxIterations:
      return "max_iterations";
    case Status::kMinStep:
      return "min_step";
    case Status::kInfeasible:
      return "infeasible";
    case Status::kSingular:
      return "singular";
    case Status::kUnbounded:
      return "unbounded";
    case Status::kNumerical:
      return "numerical_error";
    case Status::kInvalid:
      return "invalid";
  }
  return "unknown";
}

}  // namespace galileo::qp
