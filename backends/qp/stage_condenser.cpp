#include "galileo/qp/stage_condenser.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "galileo/core/error.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::qp {

namespace {

// Bounds at or beyond this magnitude mean none (Ipopt's convention, which models may use).
constexpr double kNoBound = 1e20;
// A transition Jacobian with a reciprocal condition number below this counts as singular.
constexpr double kSingularRcond = 1e-14;

double lower(double b) { return b <= -kNoBound ? -kInfinity : b; }
double upper(double b) { return b >= kNoBound ? kInfinity : b; }
bool bounded(double lo, double hi) { return lo > -kNoBound || hi < kNoBound; }

// x = A^-1 b and x = A^-T b (y: scratch) from P A = L U, as Eigen's solve() computes them but
// into a vector other than b: Eigen permutes an aliased right-hand side through an allocated
// mask.
void lu_solve(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::VectorXd& b,
              Eigen::VectorXd* x) {
  *x = lu.permutationP() * b;
  lu.matrixLU().triangularView<Eigen::UnitLower>().solveInPlace(*x);
  lu.matrixLU().triangularView<Eigen::Upper>().solveInPlace(*x);
}

void lu_solve_transposed(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::VectorXd& b,
                         Eigen::VectorXd* y, Eigen::VectorXd* x) {
  *y = b;
  lu.matrixLU().triangularView<Eigen::Upper>().transpose().solveInPlace(*y);
  lu.matrixLU().triangularView<Eigen::UnitLower>().transpose().solveInPlace(*y);
  *x = lu.permutationP().transpose() * *y;
}

}  // namespace

// Eigen 3.4's rcond_estimate_helper and rcond_invmatrix_L1_norm_estimate (Hager's estimate
// of |A^-1|_1 with Higham's alternating-sign check), step for step.
double StageCondenser::rcond(Stage& st, double norm_1) {
  const Eigen::PartialPivLU<Eigen::MatrixXd>& lu = st.lu;
  const Eigen::Index n = st.Js.rows();
  if (n == 0) return kInfinity;
  if (norm_1 == 0.0) return 0.0;
  if (n == 1) return 1.0;
  Eigen::VectorXd &v = st.rc_v, &t = st.rc_t, &sign = st.rc_sign, &old_sign = st.rc_old;
  t.setConstant(1.0 / static_cast<double>(n));
  lu_solve(lu, t, &v);
  double lower_bound = v.lpNorm<1>(), old_lower_bound = lower_bound;
  Eigen::Index v_max_abs_index = -1, old_v_max_abs_index = -1;
  for (int k = 0; k < 4; ++k) {
    for (Eigen::Index i = 0; i < n; ++i) sign[i] = v[i] < 0.0 ? -1.0 : 1.0;
    if (k > 0 && sign == old_sign) break;
    lu_solve_transposed(lu, sign, &st.rc_y, &v);
    v.cwiseAbs().maxCoeff(&v_max_abs_index);
    if (v_max_abs_index == old_v_max_abs_index) break;
    t.setZero();
    t[v_max_abs_index] = 1.0;
    lu_solve(lu, t, &v);
    lower_bound = v.lpNorm<1>();
    if (lower_bound <= old_lower_bound) break;
    old_sign = sign;
    old_v_max_abs_index = v_max_abs_index;
    old_lower_bound = lower_bound;
  }
  double alternating_sign = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    t[i] = alternating_sign * (1.0 + static_cast<double>(i) / static_cast<double>(n - 1));
    alternating_sign = -alternating_sign;
  }
  lu_solve(lu, t, &v);
  const double alternate_lower_bound = (2 * v.lpNorm<1>()) / (3 * static_cast<double>(n));
  const double inverse_norm = std::max(lower_bound, alternate_lower_bound);
  return inverse_norm == 0.0 ? 0.0 : (1.0 / inverse_norm) / norm_1;
}

std::vector<StageCondenser::Block> StageCondenser::cover(
    const std::vector<std::pair<int, int>>& entries, int rows, int nv, int nt) {
  std::vector<std::vector<int>> in_col(nt);
  for (const auto& [r, c] : entries)
    if (c >= nv) in_col[c - nv].push_back(r);
  for (std::vector<int>& v : in_col) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  std::vector<Block> blocks;
  long area = 0;
  for (int c0 = 0; c0 < nt;) {
    int c1 = c0 + 1;
    while (c1 < nt && in_col[c1] == in_col[c0]) ++c1;
    const std::vector<int>& r = in_col[c0];
    for (std::size_t i = 0; i < r.size();) {
      std::size_t j = i + 1;
      while (j < r.size() && r[j] == r[j - 1] + 1) ++j;
      blocks.push_back({r[i], static_cast<int>(j - i), c0, c1 - c0});
      area += static_cast<long>(j - i) * (c1 - c0);
      i = j;
    }
    c0 = c1;
  }
  if (2 * area > static_cast<long>(rows) * nt) return {Block{0, rows, 0, nt}};
  return blocks;
}

// What the constructor works out once: each variable's owner stage and role, each
// stage's local index of its variables, each row's stage and local index.
struct StageCondenser::Analysis {
  int N = 0;
  std::vector<int> owner, role;  // role: 0 state, 1 control, 2 interior
  std::vector<int> carried;      // per stage: state entries carried from the last's controls
  std::vector<std::unordered_map<int, int>> local;
  std::vector<int> row_stage, row_local;
  std::vector<char> is_transition;

  bool contains(int k, int v) const { return local[k].count(v) > 0; }
  // The earliest stage holding all of vs, or -1 (a carried control is its owner's and the
  // next stage's).
  int stage_of(const std::vector<int>& vs) const {
    if (vs.empty()) return 0;
    const int v0 = vs.front();
    for (int k : {owner[v0] - 1, owner[v0], owner[v0] + 1}) {
      if (k < 0 || k >= N) continue;
      bool all = true;
      for (int v : vs) all = all && contains(k, v);
      if (all) return k;
    }
    return -1;
  }
};

StageCondenser::StageCondenser(const Nlp& nlp, const StageStructure& structure) {
  n_ = nlp.num_variables();
  m_ = nlp.num_constraints();
  xl_.resize(n_);
  xu_.resize(n_);
  gl_.resize(m_);
  gu_.resize(m_);
  nlp.bounds(xl_.data(), xu_.data(), gl_.data(), gu_.data());
  new_xl_.resize(n_);
  new_xu_.resize(n_);
  new_gl_.resize(m_);
  new_gu_.resize(m_);
  const int N = static_cast<int>(structure.stages.size());
  if (N == 0) throw Error("the stage structure has no stages");
  Analysis an;
  an.N = N;
  assign_owners(nlp, structure, &an);
  build_stages(nlp, structure, &an);
  std::vector<std::vector<std::pair<int, int>>> e_entries(N), h_entries(N);
  index_jacobian(nlp, &an, &e_entries);
  index_hessian(nlp, an, &h_entries);
  mark_first_triplets();
  allocate_stages(e_entries, h_entries);
}

// Owner stage and role of every variable. A state entry that is the previous stage's
// control is carried (StageStructure): owned by that stage.
void StageCondenser::assign_owners(const Nlp& nlp, const StageStructure& structure, Analysis* a) {
  Analysis& an = *a;
  const int N = an.N, n = n_;
  an.owner.assign(n, -1);
  an.role.assign(n, -1);
  an.carried.assign(N, 0);
  for (int k = 0; k < N; ++k) {
    const StageStructure::Stage& s = structure.stages[k];
    int r = 0;
    for (const auto* list : {&s.state, &s.controls, &s.interior}) {
      for (int v : *list) {
        if (v < 0 || v >= n)
          throw Error("stage " + std::to_string(k) + " names variable " + std::to_string(v) +
                      ", which does not exist");
        if (r == 0 && an.owner[v] == k - 1 && an.role[v] == 1) {
          ++an.carried[k];
          continue;
        }
        if (an.owner[v] >= 0)
          throw Error("variable " + nlp.variable_name(v) + " belongs to stages " +
                      std::to_string(an.owner[v]) + " and " + std::to_string(k));
        if (r == 0 && an.carried[k] > 0)
          throw Error("stage " + std::to_string(k) + " lists its state " + nlp.variable_name(v) +
                      " after a control it carries (carried ones come last)");
        an.owner[v] = k;
        an.role[v] = r;
      }
      ++r;
    }
  }
  for (int v = 0; v < n; ++v)
    if (an.owner[v] < 0) throw Error("variable " + nlp.variable_name(v) + " belongs to no stage");
}

// Each stage's sizes, variables (local order) and transition rows.
void StageCondenser::build_stages(const Nlp& nlp, const StageStructure& structure, Analysis* a) {
  Analysis& an = *a;
  const int N = an.N;
  st_.resize(N);
  an.local.resize(N);
  an.row_stage.assign(m_, -1);
  an.row_local.assign(m_, -1);
  an.is_transition.assign(m_, 0);
  for (int k = 0; k < N; ++k) {
    const StageStructure::Stage& s = structure.stages[k];
    Stage& st = st_[k];
    st.ns = static_cast<int>(s.state.size());
    st.nc = static_cast<int>(s.controls.size());
    st.ni = static_cast<int>(s.interior.size());
    st.nn = k + 1 < N ? static_cast<int>(structure.stages[k + 1].state.size()) : 0;
    st.nf = st.nn - (k + 1 < N ? an.carried[k + 1] : 0);
    st.carried = an.carried[k];
    st.vars = s.state;
    st.vars.insert(st.vars.end(), s.controls.begin(), s.controls.end());
    st.vars.insert(st.vars.end(), s.interior.begin(), s.interior.end());
    if (k + 1 < N) {
      const std::vector<int>& next = structure.stages[k + 1].state;
      st.vars.insert(st.vars.end(), next.begin(), next.begin() + st.nf);
    }
    for (int i = 0; i < static_cast<int>(st.vars.size()); ++i) an.local[k][st.vars[i]] = i;
    // The next stage's carried state: this stage's controls, which its B selects.
    if (k + 1 < N)
      for (int i = st.nf; i < st.nn; ++i)
        st.carry_cols.push_back(an.local[k].at(structure.stages[k + 1].state[i]) - st.ns);
    if (static_cast<int>(s.transition.size()) != st.ni + st.nf)
      throw Error("stage " + std::to_string(k) + " has " + std::to_string(s.transition.size()) +
                  " transition rows for " + std::to_string(st.ni + st.nf) +
                  " interior and next-stage state variables");
    st.transition = s.transition;
    for (int i = 0; i < static_cast<int>(s.transition.size()); ++i) {
      const int r = s.transition[i];
      if (gl_[r] != gu_[r])
        throw Error("transition row " + nlp.constraint_name(r) + " is not an equality");
      an.row_stage[r] = k;
      an.row_local[r] = i;
      an.is_transition[r] = 1;
    }
    for (int i = 0; i < st.ni; ++i) {
      const int v = s.interior[i];
      if (bounded(xl_[v], xu_[v])) st.bounded_interior.push_back(st.ns + st.nc + i);
    }
  }
}

// Every other row to the stage of its variables; each Jacobian triplet to its stage entry.
void StageCondenser::index_jacobian(const Nlp& nlp, Analysis* a,
                                    std::vector<std::vector<std::pair<int, int>>>* e_entries) {
  Analysis& an = *a;
  const int nnz = nlp.jacobian_nonzeros();
  std::vector<int> jr(nnz), jc(nnz);
  nlp.jacobian_structure(jr.data(), jc.data());
  std::vector<std::vector<int>> cols_of_row(m_);
  for (int t = 0; t < nnz; ++t) cols_of_row[jr[t]].push_back(jc[t]);
  for (int r = 0; r < m_; ++r) {
    if (an.is_transition[r]) continue;
    const int k = an.stage_of(cols_of_row[r]);
    if (k < 0)
      throw Error("constraint " + nlp.constraint_name(r) +
                  " couples variables of stages that are not neighbours (ocp_sqp needs every "
                  "row within one stage and the next stage's state)");
    an.row_stage[r] = k;
    an.row_local[r] = static_cast<int>(st_[k].rows.size());
    st_[k].rows.push_back(r);
  }
  jac_.resize(nnz);
  jac_is_transition_.resize(nnz);
  for (int t = 0; t < nnz; ++t) {
    const int r = jr[t], k = an.row_stage[r];
    auto it = an.local[k].find(jc[t]);
    if (it == an.local[k].end())
      throw Error("transition row " + nlp.constraint_name(r) + " depends on " +
                  nlp.variable_name(jc[t]) + ", outside its stage");
    jac_[t] = {k, an.row_local[r], it->second};
    jac_is_transition_[t] = an.is_transition[r];
    if (!an.is_transition[r]) (*e_entries)[k].emplace_back(an.row_local[r], it->second);
  }
}

// Each Hessian triplet and gradient entry to its stage entry.
void StageCondenser::index_hessian(const Nlp& nlp, const Analysis& an,
                                   std::vector<std::vector<std::pair<int, int>>>* h_entries) {
  const int nh = nlp.hessian_nonzeros();
  std::vector<int> hr(nh), hc(nh);
  nlp.hessian_structure(hr.data(), hc.data());
  hess_.resize(nh);
  for (int t = 0; t < nh; ++t) {
    const int k = an.stage_of({hr[t], hc[t]});
    if (k < 0)
      throw Error("the Hessian couples " + nlp.variable_name(hr[t]) + " and " +
                  nlp.variable_name(hc[t]) + ", which are in no common stage");
    hess_[t] = {k, an.local[k].at(hr[t]), an.local[k].at(hc[t])};
    (*h_entries)[k].emplace_back(hess_[t].a, hess_[t].b);
    (*h_entries)[k].emplace_back(hess_[t].b, hess_[t].a);
  }
  grad_stage_.resize(n_);
  grad_local_.resize(n_);
  for (int v = 0; v < n_; ++v) {
    const int k = an.stage_of({v});
    grad_stage_[v] = k;
    grad_local_[v] = an.local[k].at(v);
  }
}

void StageCondenser::mark_first_triplets() {
  const int N = static_cast<int>(st_.size());
  const int nnz = static_cast<int>(jac_.size()), nh = static_cast<int>(hess_.size());
  // Which triplet reaches each entry first (jac_first_, hess_first_).
  std::vector<std::vector<char>> seen_j(N), seen_e(N), seen_h(N);
  for (int k = 0; k < N; ++k) {
    const std::size_t nw = st_[k].vars.size();
    seen_j[k].assign((st_[k].ni + st_[k].nf) * nw, 0);
    seen_e[k].assign(st_[k].rows.size() * nw, 0);
    seen_h[k].assign(nw * nw, 0);
  }
  const auto first = [](std::vector<char>& seen, std::size_t i) {
    return seen[i] ? false : (seen[i] = 1);
  };
  jac_first_.resize(nnz);
  for (int t = 0; t < nnz; ++t) {
    const Entry& e = jac_[t];
    const std::size_t i = static_cast<std::size_t>(e.a) * st_[e.stage].vars.size() + e.b;
    jac_first_[t] = first(jac_is_transition_[t] ? seen_j[e.stage] : seen_e[e.stage], i);
  }
  hess_first_.resize(nh);
  for (int t = 0; t < nh; ++t) {
    const Entry& e = hess_[t];
    const std::size_t nw = st_[e.stage].vars.size();
    hess_first_[t] =
        static_cast<char>(first(seen_h[e.stage], e.a * nw + e.b) |
                          (e.a != e.b && first(seen_h[e.stage], e.b * nw + e.a) ? 2 : 0));
  }
}

// The stages' matrices and workspaces, at their final sizes (solves allocate nothing).
void StageCondenser::allocate_stages(
    const std::vector<std::vector<std::pair<int, int>>>& e_entries,
    const std::vector<std::vector<std::pair<int, int>>>& h_entries) {
  const int N = static_cast<int>(st_.size());
  for (int k = 0; k < N; ++k) {
    Stage& st = st_[k];
    const int nw = static_cast<int>(st.vars.size()), nv = st.ns + st.nc, nt = st.ni + st.nf;
    st.h_blocks = cover(h_entries[k], nw, nv, nt);
    st.e_blocks = cover(e_entries[k], static_cast<int>(st.rows.size()), nv, nt);
    st.J = Eigen::MatrixXd::Zero(nt, nw);
    st.H = Eigen::MatrixXd::Zero(nw, nw);
    st.E = Eigen::MatrixXd::Zero(st.rows.size(), nw);
    st.grad = Eigen::VectorXd::Zero(nw);
    st.c = Eigen::VectorXd::Zero(nt);
    st.Gamma = Eigen::MatrixXd::Zero(nt, nv);
    st.gamma = Eigen::VectorXd::Zero(nt);
    st.T = Eigen::MatrixXd::Zero(nw, nv);
    st.T.topRows(nv).setIdentity();
    st.w0 = Eigen::VectorXd::Zero(nw);
    st.HT = Eigen::MatrixXd::Zero(nw, nv);
    st.Ht = Eigen::MatrixXd::Zero(nv, nv);
    st.ET = Eigen::MatrixXd::Zero(st.rows.size(), nv);
    st.gw = Eigen::VectorXd::Zero(nw);
    st.gt = Eigen::VectorXd::Zero(nv);
    st.shift = Eigen::VectorXd::Zero(st.rows.size());
    st.dv = Eigen::VectorXd::Zero(nv);
    st.dw = st.force = Eigen::VectorXd::Zero(nw);
    st.rhs = Eigen::VectorXd::Zero(nt);
    st.Js = Eigen::MatrixXd::Zero(nt, nt);
    st.lu = Eigen::PartialPivLU<Eigen::MatrixXd>(nt);
    for (auto* v : {&st.rc_v, &st.rc_t, &st.rc_y, &st.rc_sign, &st.rc_old})
      *v = Eigen::VectorXd::Zero(nt);
  }
}

bool StageCondenser::rebind(const Nlp& nlp) {
  if (nlp.num_variables() != n_ || nlp.num_constraints() != m_) return false;
  nlp.bounds(new_xl_.data(), new_xu_.data(), new_gl_.data(), new_gu_.data());
  return take_bounds();
}

bool StageCondenser::rebind(const double* x_lower, const double* x_upper, const double* g_lower,
                            const double* g_upper) {
  std::copy(x_lower, x_lower + n_, new_xl_.begin());
  std::copy(x_upper, x_upper + n_, new_xu_.begin());
  std::copy(g_lower, g_lower + m_, new_gl_.begin());
  std::copy(g_upper, g_upper + m_, new_gu_.begin());
  return take_bounds();
}

bool StageCondenser::take_bounds() {
  // From buffers sized by the constructor, swapped in: nothing allocates.
  std::vector<double>&xl = new_xl_, &xu = new_xu_, &gl = new_gl_, &gu = new_gu_;
  for (const Stage& st : st_) {
    for (int r : st.transition)
      if (gl[r] != gu[r]) return false;
    std::size_t b = 0;
    for (int i = 0; i < st.ni; ++i) {
      const int v = st.vars[st.ns + st.nc + i];
      const bool was =
          b < st.bounded_interior.size() && st.bounded_interior[b] == st.ns + st.nc + i;
      if (bounded(xl[v], xu[v]) != was) return false;
      if (was) ++b;
    }
  }
  xl_.swap(xl);
  xu_.swap(xu);
  gl_.swap(gl);
  gu_.swap(gu);
  return true;
}

bool StageCondenser::condense(const double* x, const double* grad, const double* g,
                              const double* jac, const double* hess, OcpQp* qp,
                              std::string* error) {
  for (Stage& st : st_) st.grad.setZero();
  for (std::size_t t = 0; t < jac_.size(); ++t) {
    const Entry& e = jac_[t];
    double& to = (jac_is_transition_[t] ? st_[e.stage].J : st_[e.stage].E)(e.a, e.b);
    to = jac_first_[t] ? jac[t] : to + jac[t];
  }
  for (std::size_t t = 0; t < hess_.size(); ++t) {
    const Entry& e = hess_[t];
    Eigen::MatrixXd& H = st_[e.stage].H;
    H(e.a, e.b) = (hess_first_[t] & 1) ? hess[t] : H(e.a, e.b) + hess[t];
    if (e.a != e.b) H(e.b, e.a) = (hess_first_[t] & 2) ? hess[t] : H(e.b, e.a) + hess[t];
  }
  for (int v = 0; v < n_; ++v) st_[grad_stage_[v]].grad[grad_local_[v]] += grad[v];

  const int N = num_stages();
  if (static_cast<int>(qp->stages.size()) != N) {
    qp->stages.clear();
    for (int k = 0; k < N; ++k) {
      const Stage& st = st_[k];
      qp->stages.push_back(OcpQpStage::zero(
          st.ns, st.nc, st.nn, static_cast<int>(st.rows.size() + st.bounded_interior.size())));
    }
  }
  for (int k = 0; k < N; ++k) {
    Stage& st = st_[k];
    OcpQpStage& q = qp->stages[k];
    const int nv = st.ns + st.nc, nt = st.ni + st.nf;
    if (nt > 0) {
      for (int i = 0; i < nt; ++i) st.c[i] = g[st.transition[i]] - gl_[st.transition[i]];
      // Factorized from a matrix of its own so that its 1-norm is summed as Eigen's
      // rcond() would sum it.
      st.Js = st.J.rightCols(nt);
      const double norm_1 = st.Js.cwiseAbs().colwise().sum().maxCoeff();
      st.lu.compute(st.Js);
      const double rcond = StageCondenser::rcond(st, norm_1);
      if (!(rcond > kSingularRcond)) {
        std::ostringstream m;
        m << "the transition Jacobian of stage " << k << " (row " << st.transition[0]
          << " on) is singular (reciprocal condition " << rcond << ")";
        *error = m.str();
        return false;
      }
      // Solved into Gamma and gamma, then negated: -solve() would solve into a temporary.
      st.Gamma = st.lu.solve(st.J.leftCols(nv));
      st.Gamma = -st.Gamma;
      st.gamma = st.lu.solve(st.c);
      st.gamma = -st.gamma;
      st.T.bottomRows(nt) = st.Gamma;
      st.w0.tail(nt) = st.gamma;
    }
    // T = [I; Gamma]: multiply by its blocks, not by the identity.
    st.HT = st.H.leftCols(nv);
    st.gw = st.grad;
    for (const Block& b : st.h_blocks) {
      const auto Hb = st.H.block(b.r0, nv + b.c0, b.rows, b.cols);
      st.HT.middleRows(b.r0, b.rows).noalias() += Hb * st.Gamma.middleRows(b.c0, b.cols);
      st.gw.segment(b.r0, b.rows).noalias() += Hb * st.gamma.segment(b.c0, b.cols);
    }
    st.Ht = st.HT.topRows(nv);
    if (nt > 0) st.Ht.noalias() += st.Gamma.transpose() * st.HT.bottomRows(nt);
    st.gt = st.gw.head(nv);
    if (nt > 0) st.gt.noalias() += st.Gamma.transpose() * st.gw.tail(nt);
    const Eigen::MatrixXd& Ht = st.Ht;
    const Eigen::VectorXd& gt = st.gt;
    q.Q = Ht.topLeftCorner(st.ns, st.ns);
    q.S = Ht.bottomLeftCorner(st.nc, st.ns);
    q.R = Ht.bottomRightCorner(st.nc, st.nc);
    q.q = gt.head(st.ns);
    q.r = gt.tail(st.nc);
    if (st.nn > 0) {
      q.A.topRows(st.nf) = st.Gamma.bottomRows(st.nf).leftCols(st.ns);
      q.B.topRows(st.nf) = st.Gamma.bottomRows(st.nf).rightCols(st.nc);
      q.b.head(st.nf) = st.gamma.tail(st.nf);
      // The carried rows: the next state's copy of a control of this stage.
      q.A.bottomRows(st.nn - st.nf).setZero();
      q.B.bottomRows(st.nn - st.nf).setZero();
      q.b.tail(st.nn - st.nf).setZero();
      for (int i = 0; i < st.nn - st.nf; ++i) q.B(st.nf + i, st.carry_cols[i]) = 1.0;
    }
    const int nr = static_cast<int>(st.rows.size());
    if (nr > 0) {
      st.ET = st.E.leftCols(nv);
      st.shift.setZero();
      for (const Block& b : st.e_blocks) {
        const auto Eb = st.E.block(b.r0, nv + b.c0, b.rows, b.cols);
        st.ET.middleRows(b.r0, b.rows).noalias() += Eb * st.Gamma.middleRows(b.c0, b.cols);
        st.shift.segment(b.r0, b.rows).noalias() += Eb * st.gamma.segment(b.c0, b.cols);
      }
      q.C.topRows(nr) = st.ET.leftCols(st.ns);
      q.D.topRows(nr) = st.ET.rightCols(st.nc);
      for (int i = 0; i < nr; ++i) {
        const int r = st.rows[i];
        q.lg[i] = lower(gl_[r]) - g[r] - st.shift[i];
        q.ug[i] = upper(gu_[r]) - g[r] - st.shift[i];
      }
    }
    for (std::size_t j = 0; j < st.bounded_interior.size(); ++j) {
      const int l = st.bounded_interior[j], row = nr + static_cast<int>(j);
      q.C.row(row) = st.T.row(l).head(st.ns);
      q.D.row(row) = st.T.row(l).tail(st.nc);
    }
  }
  return update_bounds(x, qp);
}

bool StageCondenser::update_bounds(const double* x, OcpQp* qp) const {
  if (static_cast<int>(qp->stages.size()) != num_stages()) return false;
  for (int k = 0; k < num_stages(); ++k) {
    const Stage& st = st_[k];
    OcpQpStage& q = qp->stages[k];
    for (int i = 0; i < st.ns; ++i) {
      const int v = st.vars[i];
      const bool copy = i >= st.ns - st.carried;  // bounded as the previous stage's control
      q.lbx[i] = copy ? -kInfinity : lower(xl_[v]) - x[v];
      q.ubx[i] = copy ? kInfinity : upper(xu_[v]) - x[v];
    }
    for (int i = 0; i < st.nc; ++i) {
      const int v = st.vars[st.ns + i];
      q.lbu[i] = lower(xl_[v]) - x[v];
      q.ubu[i] = upper(xu_[v]) - x[v];
    }
    const int nr = static_cast<int>(st.rows.size());
    for (std::size_t j = 0; j < st.bounded_interior.size(); ++j) {
      const int l = st.bounded_interior[j], v = st.vars[l], row = nr + static_cast<int>(j);
      q.lg[row] = lower(xl_[v]) - x[v] - st.w0[l];
      q.ug[row] = upper(xu_[v]) - x[v] - st.w0[l];
    }
  }
  return true;
}

void StageCondenser::expand(const OcpQpSolution& s, double* dx, double* lambda,
                            double* bound_lambda) {
  const int N = num_stages();
  for (int k = 0; k < N; ++k) {
    Stage& st = st_[k];
    const int nv = st.ns + st.nc, nt = st.ni + st.nf, nr = static_cast<int>(st.rows.size());
    st.dv.head(st.ns) = s.x[k];
    st.dv.tail(st.nc) = s.u[k];
    st.dw = st.w0;
    st.dw.noalias() += st.T * st.dv;
    // Carried state entries are the previous stage's controls, which it wrote.
    const int own = st.ns - st.carried;
    for (int i = 0; i < nv + st.ni; ++i)
      if (i < own || i >= st.ns) dx[st.vars[i]] = st.dw[i];
    for (int i = 0; i < own; ++i) bound_lambda[st.vars[i]] = s.lam_x[k][i];
    for (int i = 0; i < st.nc; ++i) bound_lambda[st.vars[st.ns + i]] = s.lam_u[k][i];
    for (int i = 0; i < nr; ++i) lambda[st.rows[i]] = s.lam_g[k][i];
    Eigen::VectorXd& force = st.force;
    force = st.grad;
    force.noalias() += st.H * st.dw;
    if (nr > 0) force.noalias() += st.E.transpose() * s.lam_g[k].head(nr);
    for (std::size_t j = 0; j < st.bounded_interior.size(); ++j) {
      const int l = st.bounded_interior[j];
      const double lam = s.lam_g[k][nr + static_cast<int>(j)];
      bound_lambda[st.vars[l]] = lam;
      force[l] += lam;
    }
    if (nt == 0) continue;
    Eigen::VectorXd& y = st.rhs;
    y = force.tail(nt);
    if (st.nf > 0) y.tail(st.nf) += s.pi[k].head(st.nf);
    // mu = -J_s^-T rhs, from P J_s = L U: U^T L^T P y = rhs.
    const Eigen::MatrixXd& LU = st.lu.matrixLU();
    LU.triangularView<Eigen::Upper>().transpose().solveInPlace(y);
    LU.triangularView<Eigen::UnitLower>().transpose().solveInPlace(y);
    const auto& perm = st.lu.permutationP().indices();
    for (int i = 0; i < nt; ++i) lambda[st.transition[i]] = -y[perm[i]];
  }
}

}  // namespace galileo::qp
