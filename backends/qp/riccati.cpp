#include "galileo/qp/riccati.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace galileo::qp {

Riccati::Riccati(const OcpQp& qp) : Riccati(qp, Options()) {}

Riccati::Riccati(const OcpQp& qp, Options options) : options_(options) {
  const std::size_t n = qp.stages.size();
  nx_.resize(n);
  nu_.resize(n);
  for (auto* v : {&P_, &Re_, &Se_, &Qe_, &PA_, &PB_}) v->resize(n);
  for (auto* v : {&p_, &k_, &h_, &se_, &qe_}) v->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int nx = qp.stages[k].nx(), nu = qp.stages[k].nu();
    const int nn = k + 1 < n ? qp.stages[k + 1].nx() : 0;
    nx_[k] = nx;
    nu_[k] = nu;
    P_[k].resize(nx, nx);
    Re_[k].resize(nu, nu);
    Se_[k].resize(nu, nx);
    Qe_[k].resize(nx, nx);
    PA_[k].resize(nn, nx);
    PB_[k].resize(nn, nu);
    p_[k].resize(nx);
    k_[k].resize(nu);
    h_[k].resize(nn);
    se_[k].resize(nu);
    qe_[k].resize(nx);
  }
}

void Riccati::mirror_lower(Eigen::MatrixXd* M) {
  const Eigen::Index n = M->rows();
  for (Eigen::Index j = 0; j + 1 < n; ++j)
    M->row(j).tail(n - j - 1) = M->col(j).tail(n - j - 1).transpose();
}

bool Riccati::cholesky(Eigen::MatrixXd* M, double* ratio) {
  Eigen::MatrixXd& A = *M;
  const Eigen::Index n = A.rows();
  *ratio = 1.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double before = A(j, j);
    if (j > 0)
      A.col(j).tail(n - j).noalias() -= A.block(j, 0, n - j, j) * A.row(j).head(j).transpose();
    const double d = A(j, j);
    // Each pivot against its own diagonal entry: the cancellation a near-dependent row
    // causes, independent of how rows are scaled (the IPM's Sigma spans many decades).
    *ratio = std::min(*ratio, d / std::max(before, 1e-300));
    if (!(d > 0.0) || !std::isfinite(*ratio)) {
      *ratio = 0.0;
      return false;
    }
    const double s = std::sqrt(d);
    A(j, j) = s;
    A.col(j).tail(n - j - 1) /= s;
  }
  return true;
}

bool Riccati::factorize_once(const OcpQp& qp, const std::vector<Eigen::MatrixXd>& H, double delta,
                             Summary* summary) {
  const int N = static_cast<int>(nx_.size()) - 1;
  summary->pivot_ratio = 1.0;
  for (int k = N; k >= 0; --k) {
    const int nu = nu_[k], nx = nx_[k];
    const Eigen::MatrixXd& Hk = H[k];
    Re_[k] = Hk.topLeftCorner(nu, nu);
    Se_[k] = Hk.bottomLeftCorner(nx, nu).transpose();  // H's lower triangle only
    Qe_[k] = Hk.bottomRightCorner(nx, nx);
    if (k < N) {
      const OcpQpStage& s = qp.stages[k];
      PA_[k].noalias() = P_[k + 1] * s.A;
      PB_[k].noalias() = P_[k + 1] * s.B;
      // Lower triangles alone: the Cholesky and P below read no other. Eigen's triangular
      // product binds a reference into an empty operand's null data (UBSan): skipped then.
      const bool next = s.A.rows() > 0;
      if (next && nu > 0) Re_[k].triangularView<Eigen::Lower>() += s.B.transpose() * PB_[k];
      Se_[k].noalias() += s.B.transpose() * PA_[k];
      if (next && nx > 0) Qe_[k].triangularView<Eigen::Lower>() += s.A.transpose() * PA_[k];
    }
    Re_[k].diagonal().array() += delta;
    double ratio = 1.0;
    if (!cholesky(&Re_[k], &ratio)) {
      summary->stage = k;
      summary->pivot_ratio = ratio;
      return false;
    }
    summary->pivot_ratio = std::min(summary->pivot_ratio, ratio);
    // Y = L^-1 S_e in place of S_e: P = Q_e - Y^T Y, and solve() applies the gain
    // K = -L^-T Y to vectors. One triangular solve of nx columns instead of R_e^-1 S_e's two.
    P_[k] = Qe_[k];
    if (nu > 0 && nx > 0) {  // as above
      Re_[k].triangularView<Eigen::Lower>().solveInPlace(Se_[k]);
      P_[k].triangularView<Eigen::Lower>() -= Se_[k].transpose() * Se_[k];
    }
    mirror_lower(&P_[k]);
  }
  if (nx_[0] > 0) {
    Qe_[0] = P_[0];
    Qe_[0].diagonal().array() += delta;
    double ratio = 1.0;
    if (!cholesky(&Qe_[0], &ratio)) {
      summary->stage = 0;
      summary->pivot_ratio = ratio;
      return false;
    }
    summary->pivot_ratio = std::min(summary->pivot_ratio, ratio);
  }
  return true;
}

Riccati::Summary Riccati::factorize(const OcpQp& qp, const std::vector<Eigen::MatrixXd>& H) {
  Summary s;
  factorize(qp, H, &s);
  return s;
}

void Riccati::factorize(const OcpQp& qp, const std::vector<Eigen::MatrixXd>& H, Summary* s) {
  s->status = Status::kSingular;
  s->regularization = 0.0;
  s->stage = -1;
  s->message.clear();
  if (factorize_once(qp, H, 0.0, s)) {
    s->status =
        s->pivot_ratio < options_.ill_conditioned_pivot ? Status::kIllConditioned : Status::kOk;
    return;
  }
  // Formatted into a fixed buffer and assigned: no allocation when message has the room.
  char m[kMessageCapacity];
  const int failed_at = s->stage;
  const double failed_ratio = s->pivot_ratio;
  double delta = options_.initial_regularization;
  for (int attempt = 0; options_.regularize && attempt < options_.max_attempts; ++attempt) {
    s->stage = -1;
    if (factorize_once(qp, H, delta, s)) {
      s->status = Status::kRegularized;
      s->regularization = delta;
      s->stage = failed_at;
      std::snprintf(m, sizeof m, "pivot failed at stage %d; solved with regularization %g",
                    failed_at, delta);
      s->message.assign(m);
      return;
    }
    delta *= options_.growth;
  }
  s->status = Status::kSingular;
  s->stage = failed_at;
  s->pivot_ratio = failed_ratio;
  std::snprintf(m, sizeof m,
                "singular stage system: the Cholesky pivot at stage %d failed (ratio %g)%s",
                failed_at, failed_ratio, options_.regularize ? " even with regularization" : "");
  s->message.assign(m);
}

void Riccati::solve(const OcpQp& qp, const std::vector<Eigen::VectorXd>& g,
                    const std::vector<Eigen::VectorXd>& b, OcpQpSolution* out) {
  const int N = static_cast<int>(nx_.size()) - 1;
  for (int k = N; k >= 0; --k) {
    const int nu = nu_[k], nx = nx_[k];
    se_[k] = g[k].head(nu);
    qe_[k] = g[k].tail(nx);
    if (k < N) {
      const OcpQpStage& s = qp.stages[k];
      h_[k] = p_[k + 1];
      h_[k].noalias() += P_[k + 1] * b[k];
      se_[k].noalias() += s.B.transpose() * h_[k];
      qe_[k].noalias() += s.A.transpose() * h_[k];
    }
    k_[k] = -se_[k];  // w = -L^-1 s_e
    if (nu > 0) Re_[k].triangularView<Eigen::Lower>().solveInPlace(k_[k]);
    p_[k] = qe_[k];
    if (nu > 0 && nx > 0) p_[k].noalias() += Se_[k].transpose() * k_[k];
  }
  if (nx_[0] > 0) {
    out->x[0] = -p_[0];
    Qe_[0].triangularView<Eigen::Lower>().solveInPlace(out->x[0]);
    Qe_[0].triangularView<Eigen::Lower>().transpose().solveInPlace(out->x[0]);
  }
  for (int k = 0; k <= N; ++k) {
    const int nu = nu_[k], nx = nx_[k];
    out->u[k] = k_[k];  // u = -R_e^-1 (S_e x + s_e) = L^-T (w - Y x)
    if (nu > 0 && nx > 0) out->u[k].noalias() -= Se_[k] * out->x[k];
    if (nu > 0) Re_[k].triangularView<Eigen::Lower>().transpose().solveInPlace(out->u[k]);
    if (k < N) {
      const OcpQpStage& s = qp.stages[k];
      out->x[k + 1] = b[k];
      out->x[k + 1].noalias() += s.A * out->x[k];
      out->x[k + 1].noalias() += s.B * out->u[k];
      out->pi[k] = p_[k + 1];
      out->pi[k].noalias() += P_[k + 1] * out->x[k + 1];
    }
  }
}

std::string Riccati::to_string(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kIllConditioned:
      return "ill_conditioned";
    case Status::kRegularized:
      return "regularized";
    case Status::kSingular:
      return "singular";
  }
  return "unknown";
}

}  // namespace galileo::qp
