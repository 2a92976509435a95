#include "galileo/qp/fixed_variables.hpp"

#include "galileo/core/constants.hpp"

#include <algorithm>
#include <cstddef>

namespace galileo::qp {

namespace {

using Index = std::vector<int>;

int size_of(const Index& i) { return static_cast<int>(i.size()); }

// out(i, j) = M(rows[i], cols[j]); out already sized. Runs of consecutive rows (a foot's
// three forces) are copied as column segments.
void gather(const Eigen::MatrixXd& M, const Index& rows, const Index& cols, Eigen::MatrixXd* out) {
  for (int i0 = 0, i1 = 0; i0 < size_of(rows); i0 = i1) {
    for (i1 = i0 + 1; i1 < size_of(rows) && rows[i1] == rows[i1 - 1] + 1;) ++i1;
    for (int j = 0; j < size_of(cols); ++j)
      out->col(j).segment(i0, i1 - i0) = M.col(cols[j]).segment(rows[i0], i1 - i0);
  }
}

// out(:, j) = M(:, cols[j]) over all of M's rows.
template <class Out>
void gather_columns(const Eigen::MatrixXd& M, const Index& cols, Out&& out) {
  for (int j = 0; j < size_of(cols); ++j) out.col(j) = M.col(cols[j]);
}

void gather(const Eigen::VectorXd& v, const Index& at, Eigen::VectorXd* out) {
  for (int i = 0; i < size_of(at); ++i) (*out)[i] = v[at[i]];
}

// out += M(:, cols) v, a column at a time.
template <class Out>
void add_columns_times(const Eigen::MatrixXd& M, const Index& cols, const Eigen::VectorXd& v,
                       Out&& out) {
  for (int j = 0; j < size_of(cols); ++j) out += v[j] * M.col(cols[j]);
}

// Whether the entries of lo == hi are exactly `fixed` (ascending).
bool same_fixed(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const Index& fixed) {
  std::size_t c = 0;
  for (Eigen::Index i = 0; i < lo.size(); ++i) {
    if (lo[i] != hi[i]) continue;
    if (c == fixed.size() || fixed[c] != i) return false;
    ++c;
  }
  return c == fixed.size();
}

}  // namespace

FixedVariables::FixedVariables(const OcpQp& qp) {
  pattern_.resize(qp.stages.size());
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    const OcpQpStage& s = qp.stages[k];
    Pattern& p = pattern_[k];
    for (Index* v : {&p.fu, &p.cu}) v->reserve(s.nu());
    for (Index* v : {&p.fx, &p.cx}) v->reserve(s.nx());
  }
  update_pattern(qp);  // sizes the reduced QP: it has no stages yet
}

void FixedVariables::split(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, Index* free,
                           Index* fixed) {
  free->clear();
  fixed->clear();
  for (Eigen::Index i = 0; i < lo.size(); ++i)
    (lo[i] == hi[i] ? fixed : free)->push_back(static_cast<int>(i));
}

bool FixedVariables::update_pattern(const OcpQp& qp) {
  bool same = qp.stages.size() == reduced_.stages.size();
  pattern_.resize(qp.stages.size());
  num_fixed_ = 0;
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    const OcpQpStage& s = qp.stages[k];
    Pattern& p = pattern_[k];
    split(s.lbu, s.ubu, &p.fu, &p.cu);
    split(s.lbx, s.ubx, &p.fx, &p.cx);
    num_fixed_ += size_of(p.cu) + size_of(p.cx);
  }
  for (std::size_t k = 0; same && k < qp.stages.size(); ++k) {
    const OcpQpStage& r = reduced_.stages[k];
    const ReducedSizes z = reduced_sizes(qp, k);
    same = r.nu() == z.nu && r.nx() == z.nx && r.ng() == z.ng && r.b.size() == z.nx_next;
  }
  if (!same) size_reduced(qp);
  return same;
}

bool FixedVariables::matches(const OcpQp& qp) const {
  if (qp.stages.size() != pattern_.size()) return false;
  for (std::size_t k = 0; k < pattern_.size(); ++k) {
    const OcpQpStage& s = qp.stages[k];
    const Pattern& p = pattern_[k];
    if (s.nu() != size_of(p.fu) + size_of(p.cu) || s.nx() != size_of(p.fx) + size_of(p.cx) ||
        !same_fixed(s.lbu, s.ubu, p.cu) || !same_fixed(s.lbx, s.ubx, p.cx))
      return false;
  }
  return true;
}

// A stage without free entries keeps no rows; one with keeps its own and gains one per
// fixed next state.
FixedVariables::ReducedSizes FixedVariables::reduced_sizes(const OcpQp& qp, std::size_t k) const {
  const Pattern& p = pattern_[k];
  const bool last = k + 1 == qp.stages.size();
  const int converted = last ? 0 : size_of(pattern_[k + 1].cx);
  return {size_of(p.fx), size_of(p.fu), last ? 0 : size_of(pattern_[k + 1].fx),
          has_free(p) ? qp.stages[k].ng() + converted : 0};
}

void FixedVariables::size_reduced(const OcpQp& qp) {
  const std::size_t n = qp.stages.size();
  reduced_.stages.resize(n);
  uc_.resize(n);
  xc_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Pattern& p = pattern_[k];
    const ReducedSizes z = reduced_sizes(qp, k);
    reduced_.stages[k] = OcpQpStage::zero(z.nx, z.nu, z.nx_next, z.ng);
    uc_[k].resize(size_of(p.cu));
    xc_[k].resize(size_of(p.cx));
  }
  Eigen::Index nu = 0, nx = 0, ng = 0;
  for (const OcpQpStage& s : qp.stages) {
    nu = std::max<Eigen::Index>(nu, s.nu());
    nx = std::max<Eigen::Index>(nx, s.nx());
    ng = std::max<Eigen::Index>(ng, s.ng());
  }
  work_u_.resize(nu);
  work_x_.resize(nx);
  work_n_.resize(nx);
  work_g_.resize(ng);
}

void FixedVariables::reduce(const OcpQp& qp) {
  const std::size_t n = qp.stages.size();
  constant_violation_ = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Pattern& p = pattern_[k];
    gather(qp.stages[k].lbu, p.cu, &uc_[k]);
    gather(qp.stages[k].lbx, p.cx, &xc_[k]);
  }
  for (std::size_t k = 0; k < n; ++k) {
    reduce_cost(qp, k);
    const bool last = k + 1 == n;
    // b + A x_c + B u_c over the next stage's states, for both kinds of its rows.
    const Eigen::Ref<const Eigen::VectorXd> next =
        last ? work_n_.head(0) : fixed_dynamics(qp.stages[k], pattern_[k], k);
    if (has_free(pattern_[k]))
      reduce_rows(qp, k, next);
    else
      constant_rows(qp, k, next);
    if (!last) reduce_dynamics(qp, k, next);
  }
}

void FixedVariables::reduce_cost(const OcpQp& qp, std::size_t k) {
  const OcpQpStage& q = qp.stages[k];
  OcpQpStage& r = reduced_.stages[k];
  const Pattern& p = pattern_[k];
  const Eigen::VectorXd &uc = uc_[k], &xc = xc_[k];
  gather(q.R, p.fu, p.fu, &r.R);
  gather(q.S, p.fu, p.fx, &r.S);
  gather(q.Q, p.fx, p.fx, &r.Q);
  // h_f + H_fc z_c: (R u_c + S x_c) over the controls, (S^T u_c + Q x_c) over the states.
  auto wu = work_u_.head(q.nu());
  wu = q.r;
  add_columns_times(q.R, p.cu, uc, wu);
  add_columns_times(q.S, p.cx, xc, wu);
  auto wx = work_x_.head(q.nx());
  wx = q.q;
  add_columns_times(q.Q, p.cx, xc, wx);
  for (int j = 0; j < size_of(p.cu); ++j) wx += uc[j] * q.S.row(p.cu[j]).transpose();
  for (int i = 0; i < size_of(p.fu); ++i) r.r[i] = wu[p.fu[i]];
  for (int i = 0; i < size_of(p.fx); ++i) r.q[i] = wx[p.fx[i]];
  gather(q.lbu, p.fu, &r.lbu);
  gather(q.ubu, p.fu, &r.ubu);
  gather(q.lbx, p.fx, &r.lbx);
  gather(q.ubx, p.fx, &r.ubx);
}

// Row i of the reduced stage r: lo <= (its coefficients) z_f + fixed_part <= hi. A row with
// no coefficient left on the free entries (a swinging foot's friction cone once its force is
// fixed) is a number: both sides off (an active one would leave the interior-point method
// no interior), its violation counted.
void FixedVariables::set_row_bounds(int i, double fixed_part, double lo, double hi, OcpQpStage* r) {
  if (r->C.row(i).isZero(0.0) && r->D.row(i).isZero(0.0)) {
    constant_violation_ = std::max({constant_violation_, lo - fixed_part, fixed_part - hi});
    r->lg[i] = -kInfinity;
    r->ug[i] = kInfinity;
    return;
  }
  r->lg[i] = lo - fixed_part;
  r->ug[i] = hi - fixed_part;
}

// The general rows on the free entries, then the dynamics rows to fixed next states.
void FixedVariables::reduce_rows(const OcpQp& qp, std::size_t k,
                                 const Eigen::Ref<const Eigen::VectorXd>& next_fixed) {
  const OcpQpStage& q = qp.stages[k];
  OcpQpStage& r = reduced_.stages[k];
  const Pattern& p = pattern_[k];
  const int ng = q.ng();
  gather_columns(q.C, p.fx, r.C.topRows(ng));
  gather_columns(q.D, p.fu, r.D.topRows(ng));
  const auto g = fixed_rows(q, p, k);
  for (int i = 0; i < ng; ++i) set_row_bounds(i, g[i], q.lg[i], q.ug[i], &r);
  if (k + 1 == qp.stages.size()) return;
  const Pattern& next = pattern_[k + 1];
  for (int i = 0; i < size_of(next.cx); ++i) {
    const int row = next.cx[i];
    for (int j = 0; j < size_of(p.fx); ++j) r.C(ng + i, j) = q.A(row, p.fx[j]);
    for (int j = 0; j < size_of(p.fu); ++j) r.D(ng + i, j) = q.B(row, p.fu[j]);
    set_row_bounds(ng + i, next_fixed[row], xc_[k + 1][i], xc_[k + 1][i], &r);
  }
}

// C x_c + D u_c over the stage's general rows, in a work vector.
Eigen::VectorBlock<Eigen::VectorXd> FixedVariables::fixed_rows(const OcpQpStage& q,
                                                               const Pattern& p, std::size_t k) {
  auto g = work_g_.head(q.ng());
  g.setZero();
  add_columns_times(q.C, p.cx, xc_[k], g);
  add_columns_times(q.D, p.cu, uc_[k], g);
  return g;
}

// b + A x_c + B u_c over the next stage's states, in a work vector.
Eigen::VectorBlock<Eigen::VectorXd> FixedVariables::fixed_dynamics(const OcpQpStage& q,
                                                                   const Pattern& p,
                                                                   std::size_t k) {
  auto n = work_n_.head(q.b.size());
  n = q.b;
  add_columns_times(q.A, p.cx, xc_[k], n);
  add_columns_times(q.B, p.cu, uc_[k], n);
  return n;
}

// The dynamics rows to free next states.
void FixedVariables::reduce_dynamics(const OcpQp& qp, std::size_t k,
                                     const Eigen::Ref<const Eigen::VectorXd>& next_fixed) {
  const OcpQpStage& q = qp.stages[k];
  OcpQpStage& r = reduced_.stages[k];
  const Pattern &p = pattern_[k], &next = pattern_[k + 1];
  gather(q.A, next.fx, p.fx, &r.A);
  gather(q.B, next.fx, p.fu, &r.B);
  for (int i = 0; i < size_of(next.fx); ++i) r.b[i] = next_fixed[next.fx[i]];
}

// A stage without free variables: its rows and those to fixed next states are numbers,
// left out of the reduced QP; how far outside their bounds they are.
void FixedVariables::constant_rows(const OcpQp& qp, std::size_t k,
                                   const Eigen::Ref<const Eigen::VectorXd>& next_fixed) {
  const OcpQpStage& q = qp.stages[k];
  const Pattern& p = pattern_[k];
  auto outside = [this](double v, double lo, double hi) {
    constant_violation_ = std::max({constant_violation_, lo - v, v - hi});
  };
  const auto g = fixed_rows(q, p, k);
  for (int i = 0; i < q.ng(); ++i) outside(g[i], q.lg[i], q.ug[i]);
  if (k + 1 == qp.stages.size()) return;
  for (int row : pattern_[k + 1].cx)
    outside(next_fixed[row], qp.stages[k + 1].lbx[row], qp.stages[k + 1].ubx[row]);
}

void FixedVariables::expand(const OcpQp& qp, const OcpQpSolution& r, OcpQpSolution* full) const {
  if (!full->fits(qp)) full->resize(qp);
  const std::size_t n = qp.stages.size();
  for (std::size_t k = 0; k < n; ++k) {
    const OcpQpStage& q = qp.stages[k];
    const Pattern& p = pattern_[k];
    for (int i = 0; i < size_of(p.fu); ++i) {
      full->u[k][p.fu[i]] = r.u[k][i];
      full->lam_u[k][p.fu[i]] = r.lam_u[k][i];
    }
    for (int i = 0; i < size_of(p.cu); ++i) full->u[k][p.cu[i]] = q.lbu[p.cu[i]];
    for (int i = 0; i < size_of(p.fx); ++i) {
      full->x[k][p.fx[i]] = r.x[k][i];
      full->lam_x[k][p.fx[i]] = r.lam_x[k][i];
    }
    for (int i = 0; i < size_of(p.cx); ++i) full->x[k][p.cx[i]] = q.lbx[p.cx[i]];
    const int ng = q.ng();
    const bool rows = has_free(p);  // else none in the reduced QP: multipliers 0
    if (rows)
      full->lam_g[k] = r.lam_g[k].head(ng);
    else
      full->lam_g[k].setZero();
    if (k + 1 == n) continue;
    const Pattern& next = pattern_[k + 1];
    for (int i = 0; i < size_of(next.fx); ++i) full->pi[k][next.fx[i]] = r.pi[k][i];
    for (int i = 0; i < size_of(next.cx); ++i)
      full->pi[k][next.cx[i]] = rows ? r.lam_g[k][ng + i] : 0.0;
  }
  // The fixed entries' bound multipliers: the rows of
  //   H z + g + [B^T; A^T] pi_k - [0; pi_{k-1}] + [I; 0] lam_u + [0; I] lam_x + [D C]^T lam_g = 0.
  for (std::size_t k = 0; k < n; ++k) {
    const OcpQpStage& q = qp.stages[k];
    const Pattern& p = pattern_[k];
    const Eigen::VectorXd &u = full->u[k], &x = full->x[k], &lam_g = full->lam_g[k];
    const bool has_next = k + 1 < n;
    for (int i : p.cu) {
      double g = q.R.row(i).dot(u) + q.S.row(i).dot(x) + q.r[i] + q.D.col(i).dot(lam_g);
      if (has_next) g += q.B.col(i).dot(full->pi[k]);
      full->lam_u[k][i] = -g;
    }
    for (int i : p.cx) {
      double g = q.S.col(i).dot(u) + q.Q.row(i).dot(x) + q.q[i] + q.C.col(i).dot(lam_g);
      if (has_next) g += q.A.col(i).dot(full->pi[k]);
      if (k > 0) g -= full->pi[k - 1][i];
      full->lam_x[k][i] = -g;
    }
  }
}

void FixedVariables::restrict(const OcpQpSolution& full, OcpQpSolution* r) const {
  if (!r->fits(reduced_)) r->resize(reduced_);
  const std::size_t n = pattern_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const Pattern& p = pattern_[k];
    gather(full.u[k], p.fu, &r->u[k]);
    gather(full.lam_u[k], p.fu, &r->lam_u[k]);
    gather(full.x[k], p.fx, &r->x[k]);
    gather(full.lam_x[k], p.fx, &r->lam_x[k]);
    const bool rows = has_free(p);
    const Eigen::Index ng = full.lam_g[k].size();
    if (rows) r->lam_g[k].head(ng) = full.lam_g[k];
    if (k + 1 == n) continue;
    const Pattern& next = pattern_[k + 1];
    gather(full.pi[k], next.fx, &r->pi[k]);
    if (!rows) continue;
    for (int i = 0; i < size_of(next.cx); ++i) r->lam_g[k][ng + i] = full.pi[k][next.cx[i]];
  }
}

}  // namespace galileo::qp
