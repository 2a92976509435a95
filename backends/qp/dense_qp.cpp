#include "galileo/qp/dense_qp.hpp"

#include <cmath>
#include <limits>
#include "galileo/core/constants.hpp"

namespace galileo::qp {
namespace {

// Relative size below which a step direction is zero, i.e. a normal depends on the active ones.
constexpr double kDependent = 1e-10;

// A Givens rotation (c, s) with [c s; -s c] (a, b) = (h, 0).
void givens(double a, double b, double* c, double* s, double* h) {
  *h = std::hypot(a, b);
  if (*h == 0) {
    *c = 1;
    *s = 0;
    return;
  }
  *c = a / *h;
  *s = b / *h;
}

}  // namespace

std::string DenseQp::to_string(Status s) {
  switch (s) {
    case Status::kSolved:
      return "solved";
    case Status::kInfeasible:
      return "infeasible";
    case Status::kNotConvex:
      return "not_convex";
    case Status::kMaxIterations:
      return "max_iterations";
    case Status::kInvalid:
      return "invalid";
  }
  return "?";
}

DenseQp::DenseQp(int n, int n_eq, int n_in)
    : n_(n),
      n_eq_(n_eq),
      n_in_(n_in),
      llt_(n),
      J_(n, n),
      R_(n, n),
      d_(n),
      z_dir_(n),
      r_(n),
      u_(n),
      np_(n),
      y_(n_eq),
      z_(n_in) {
  active_.reserve(n);
  is_active_.assign(n_eq + 2 * n_in, 0);
}

double DenseQp::normal_dot(int j, const Eigen::VectorXd& v) const {
  if (j < n_eq_) return A_->row(j).dot(v);
  const int i = (j - n_eq_) / 2;
  const double sigma = (j - n_eq_) % 2 == 0 ? 1.0 : -1.0;
  return sigma * C_->row(i).dot(v);
}

void DenseQp::normal(int j, Eigen::VectorXd* out) const {
  if (j < n_eq_) {
    *out = A_->row(j).transpose();
    return;
  }
  const int i = (j - n_eq_) / 2;
  *out = C_->row(i).transpose();
  if ((j - n_eq_) % 2 == 1) *out = -*out;
}

double DenseQp::rhs(int j) const {
  if (j < n_eq_) return (*b_)[j];
  const int i = (j - n_eq_) / 2;
  return (j - n_eq_) % 2 == 0 ? (*lower_)[i] : -(*upper_)[i];
}

void DenseQp::step_directions(int j) {
  normal(j, &np_);
  d_.noalias() = J_.transpose() * np_;
  const int free = n_ - q_;
  z_dir_.noalias() = J_.rightCols(free) * d_.tail(free);
  if (q_ > 0) {
    auto r = r_.head(q_);
    r = d_.head(q_);
    R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(r);
  }
}

bool DenseQp::add_to_active(int j) {
  // Rotate d = J^T n_j so that only its first q + 1 entries are nonzero; J follows.
  for (int i = n_ - 1; i > q_; --i) {
    double c, s, h;
    givens(d_[i - 1], d_[i], &c, &s, &h);
    if (s == 0) continue;
    d_[i - 1] = h;
    d_[i] = 0;
    for (int r = 0; r < n_; ++r) {
      const double a = J_(r, i - 1), b = J_(r, i);
      J_(r, i - 1) = c * a + s * b;
      J_(r, i) = -s * a + c * b;
    }
  }
  if (std::fabs(d_[q_]) <= kDependent * d_.norm()) return false;
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  active_.push_back(j);
  is_active_[j] = 1;
  ++q_;
  return true;
}

void DenseQp::drop_from_active(int k) {
  is_active_[active_[k]] = 0;
  active_.erase(active_.begin() + k);
  for (int a = k; a + 1 < q_; ++a) {
    R_.col(a).head(a + 2) = R_.col(a + 1).head(a + 2);
    u_[a] = u_[a + 1];
  }
  --q_;
  // R is now upper Hessenberg from column k on: rotate rows (a, a + 1) back, and J with them.
  for (int a = k; a < q_; ++a) {
    double c, s, h;
    givens(R_(a, a), R_(a + 1, a), &c, &s, &h);
    R_(a, a) = h;
    R_(a + 1, a) = 0;
    for (int col = a + 1; col < q_; ++col) {
      const double p = R_(a, col), q = R_(a + 1, col);
      R_(a, col) = c * p + s * q;
      R_(a + 1, col) = -s * p + c * q;
    }
    for (int r = 0; r < n_; ++r) {
      const double p = J_(r, a), q = J_(r, a + 1);
      J_(r, a) = c * p + s * q;
      J_(r, a + 1) = -s * p + c * q;
    }
  }
}

DenseQp::Summary DenseQp::solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                                const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                const Eigen::MatrixXd& C, const Eigen::VectorXd& lower,
                                const Eigen::VectorXd& upper, Eigen::VectorXd* x_out) {
  Summary sum;
  auto fail = [&](Status s, const std::string& why) {
    sum.status = s;
    sum.message = why;
    return sum;
  };
  if (H.rows() != n_ || H.cols() != n_ || g.size() != n_ || A.rows() != n_eq_ ||
      (n_eq_ > 0 && A.cols() != n_) || b.size() != n_eq_ || C.rows() != n_in_ ||
      (n_in_ > 0 && C.cols() != n_) || lower.size() != n_in_ || upper.size() != n_in_)
    return fail(Status::kInvalid, "the QP's matrices do not match the sizes it was made for");
  for (int i = 0; i < n_in_; ++i)
    if (lower[i] > upper[i])
      return fail(Status::kInfeasible, "lower > upper in inequality " + std::to_string(i));
  A_ = &A;
  b_ = &b;
  C_ = &C;
  lower_ = &lower;
  upper_ = &upper;
  Eigen::VectorXd& x = *x_out;
  x.resize(n_);

  llt_.compute(H);
  if (llt_.info() != Eigen::Success) return fail(Status::kNotConvex, "H is not positive definite");
  J_.setIdentity();
  llt_.matrixU().solveInPlace(J_);  // J = L^-T, so J J^T = H^-1
  d_.noalias() = J_.transpose() * g;
  x.noalias() = -J_ * d_;  // the unconstrained minimum
  q_ = 0;
  active_.clear();
  std::fill(is_active_.begin(), is_active_.end(), 0);
  const int limit =
      options_.max_iterations > 0 ? options_.max_iterations : 10 * (n_ + n_eq_ + 2 * n_in_) + 10;
  const double tol = options_.tolerance;

  // Equalities first: full steps onto each, multipliers of either sign.
  for (int j = 0; j < n_eq_; ++j) {
    step_directions(j);
    const double s = normal_dot(j, x) - rhs(j);
    if (z_dir_.norm() <= kDependent * (1.0 + d_.norm())) {
      if (std::fabs(s) <= tol * (1.0 + std::fabs(rhs(j)))) continue;  // redundant
      return fail(Status::kInfeasible, "equality " + std::to_string(j) + " contradicts the others");
    }
    const double t = -s / z_dir_.dot(np_);
    x += t * z_dir_;
    u_.head(q_) -= t * r_.head(q_);
    if (!add_to_active(j))
      return fail(Status::kInfeasible, "equality " + std::to_string(j) + " is dependent");
    u_[q_ - 1] = t;
    ++sum.iterations;
  }

  // Inequalities: add the most violated one while staying dual feasible (u >= 0).
  const int m = n_eq_ + 2 * n_in_;
  while (true) {
    int p = -1;
    double worst = 0;
    for (int j = n_eq_; j < m; ++j) {
      if (is_active_[j] || !std::isfinite(rhs(j))) continue;
      const double viol = (normal_dot(j, x) - rhs(j)) / (1.0 + std::fabs(rhs(j)));
      if (viol < -tol && viol < worst) {
        worst = viol;
        p = j;
      }
    }
    if (p < 0) break;
    double u_p = 0;
    while (true) {
      if (++sum.iterations > limit) return fail(Status::kMaxIterations, "iteration limit");
      step_directions(p);
      // Partial step: the largest that keeps the active inequalities' multipliers >= 0.
      double t1 = kInfinity;
      int k = -1;
      for (int a = 0; a < q_; ++a) {
        if (active_[a] < n_eq_ || r_[a] <= 0) continue;
        const double ratio = u_[a] / r_[a];
        if (ratio < t1) {
          t1 = ratio;
          k = a;
        }
      }
      // Full step: onto constraint p.
      const double s_p = normal_dot(p, x) - rhs(p);
      const bool z_zero = z_dir_.norm() <= kDependent * (1.0 + d_.norm());
      const double t2 = z_zero ? kInfinity : -s_p / z_dir_.dot(np_);
      if (t1 == kInfinity && t2 == kInfinity)
        return fail(Status::kInfeasible,
                    "inequality " + std::to_string((p - n_eq_) / 2) + " (" +
                        ((p - n_eq_) % 2 == 0 ? "lower" : "upper") +
                        " side) cannot be met together with the active constraints");
      if (t2 == kInfinity) {  // dual step only
        u_.head(q_) -= t1 * r_.head(q_);
        u_p += t1;
        drop_from_active(k);
        continue;
      }
      const double t = std::min(t1, t2);
      x += t * z_dir_;
      u_.head(q_) -= t * r_.head(q_);
      u_p += t;
      if (t2 <= t1) {
        if (!add_to_active(p)) return fail(Status::kInfeasible, "a constraint became dependent");
        u_[q_ - 1] = u_p;
        break;
      }
      drop_from_active(k);
    }
  }

  y_.setZero();
  z_.setZero();
  for (int a = 0; a < q_; ++a) {
    const int j = active_[a];
    if (j < n_eq_) {
      y_[j] = u_[a];
    } else {
      const int i = (j - n_eq_) / 2;
      z_[i] += (j - n_eq_) % 2 == 0 ? u_[a] : -u_[a];
    }
  }
  sum.status = Status::kSolved;
  sum.active = q_;
  d_.noalias() = H * x;
  sum.objective = 0.5 * x.dot(d_) + g.dot(x);
  return sum;
}

}  // namespace galileo::qp
