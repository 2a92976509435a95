#include "galileo/qp/ocp_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include "galileo/core/constants.hpp"

namespace galileo::qp {

namespace {

// A template, not const MatrixXd&: a vector bound to that would be copied into a matrix.
template <class Derived>
bool finite(const Eigen::DenseBase<Derived>& m) {
  return m.allFinite();
}

std::string sized(const char* name, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows,
                  Eigen::Index want_cols) {
  if (rows == want_rows && cols == want_cols) return {};
  return std::string(name) + " is " + std::to_string(rows) + "x" + std::to_string(cols) +
         ", expected " + std::to_string(want_rows) + "x" + std::to_string(want_cols);
}

std::string check_bounds(const char* name, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                         Eigen::Index n) {
  if (lo.size() != n || hi.size() != n)
    return std::string(name) + " bounds have sizes " + std::to_string(lo.size()) + " and " +
           std::to_string(hi.size()) + ", expected " + std::to_string(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::isnan(lo[i]) || std::isnan(hi[i]) || lo[i] == kInfinity || hi[i] == -kInfinity)
      return std::string(name) + " bound " + std::to_string(i) + " is NaN or on the wrong side";
    if (lo[i] > hi[i])
      return std::string(name) + " bound " + std::to_string(i) + ": lower " +
             std::to_string(lo[i]) + " > upper " + std::to_string(hi[i]);
  }
  return {};
}

}  // namespace

OcpQpStage OcpQpStage::zero(int nx, int nu, int nx_next, int ng) {
  OcpQpStage s;
  s.Q = Eigen::MatrixXd::Zero(nx, nx);
  s.S = Eigen::MatrixXd::Zero(nu, nx);
  s.R = Eigen::MatrixXd::Zero(nu, nu);
  s.q = Eigen::VectorXd::Zero(nx);
  s.r = Eigen::VectorXd::Zero(nu);
  s.A = Eigen::MatrixXd::Zero(nx_next, nx);
  s.B = Eigen::MatrixXd::Zero(nx_next, nu);
  s.b = Eigen::VectorXd::Zero(nx_next);
  s.lbx = Eigen::VectorXd::Constant(nx, -kInfinity);
  s.ubx = Eigen::VectorXd::Constant(nx, kInfinity);
  s.lbu = Eigen::VectorXd::Constant(nu, -kInfinity);
  s.ubu = Eigen::VectorXd::Constant(nu, kInfinity);
  s.C = Eigen::MatrixXd::Zero(ng, nx);
  s.D = Eigen::MatrixXd::Zero(ng, nu);
  s.lg = Eigen::VectorXd::Constant(ng, -kInfinity);
  s.ug = Eigen::VectorXd::Constant(ng, kInfinity);
  return s;
}

std::string OcpQp::check_sizes_and_bounds() const {
  if (stages.empty()) return "the QP has no stages";
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const OcpQpStage& s = stages[k];
    const Eigen::Index nx = s.nx(), nu = s.nu(), ng = s.ng();
    const Eigen::Index nn = k + 1 < stages.size() ? stages[k + 1].nx() : 0;
    std::string e;
    for (const std::string& m :
         {sized("Q", s.Q.rows(), s.Q.cols(), nx, nx), sized("S", s.S.rows(), s.S.cols(), nu, nx),
          sized("R", s.R.rows(), s.R.cols(), nu, nu), sized("A", s.A.rows(), s.A.cols(), nn, nx),
          sized("B", s.B.rows(), s.B.cols(), nn, nu), sized("b", s.b.size(), 1, nn, 1),
          sized("C", s.C.rows(), s.C.cols(), ng, nx), sized("D", s.D.rows(), s.D.cols(), ng, nu),
          check_bounds("x", s.lbx, s.ubx, nx), check_bounds("u", s.lbu, s.ubu, nu),
          check_bounds("general row", s.lg, s.ug, ng)}) {
      if (e.empty()) e = m;
    }
    if (!e.empty()) return "stage " + std::to_string(k) + ": " + e;
  }
  return {};
}

std::string OcpQp::check() const {
  if (std::string e = check_sizes_and_bounds(); !e.empty()) return e;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const OcpQpStage& s = stages[k];
    if (!(finite(s.Q) && finite(s.S) && finite(s.R) && finite(s.q) && finite(s.r) && finite(s.A) &&
          finite(s.B) && finite(s.b) && finite(s.C) && finite(s.D)))
      return "stage " + std::to_string(k) + ": a matrix or vector holds a non-finite number";
  }
  return {};
}

void OcpQpSolution::resize(const OcpQp& qp) {
  const std::size_t n = qp.stages.size();
  u.resize(n);
  x.resize(n);
  pi.resize(n);
  lam_u.resize(n);
  lam_x.resize(n);
  lam_g.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const OcpQpStage& s = qp.stages[k];
    u[k] = lam_u[k] = Eigen::VectorXd::Zero(s.nu());
    x[k] = lam_x[k] = Eigen::VectorXd::Zero(s.nx());
    pi[k] = Eigen::VectorXd::Zero(s.b.size());
    lam_g[k] = Eigen::VectorXd::Zero(s.ng());
  }
}

bool OcpQpSolution::fits(const OcpQp& qp) const {
  const std::size_t n = qp.stages.size();
  for (const auto* v : {&u, &x, &pi, &lam_u, &lam_x, &lam_g})
    if (v->size() != n) return false;
  for (std::size_t k = 0; k < n; ++k) {
    const OcpQpStage& s = qp.stages[k];
    if (u[k].size() != s.nu() || lam_u[k].size() != s.nu() || x[k].size() != s.nx() ||
        lam_x[k].size() != s.nx() || pi[k].size() != s.b.size() || lam_g[k].size() != s.ng())
      return false;
  }
  return true;
}

int OcpQpSolution::carry(const std::vector<int>& from) {
  // Ascending k reads each source j > k before step j overwrites it.
  int moved = 0;
  const std::size_t n = std::min(from.size(), u.size());
  for (std::size_t k = 0; k < n; ++k) {
    const int j = from[k];
    if (j <= static_cast<int>(k) || static_cast<std::size_t>(j) >= u.size()) continue;
    bool same = true;
    for (auto* v : {&u, &x, &pi, &lam_u, &lam_x, &lam_g})
      same = same && (*v)[k].size() == (*v)[j].size();
    if (!same) continue;
    for (auto* v : {&u, &x, &pi, &lam_u, &lam_x, &lam_g}) (*v)[k] = (*v)[j];
    ++moved;
  }
  return moved;
}

double objective(const OcpQp& qp, const OcpQpSolution& s) {
  double f = 0.0;
  for (std::size_t k = 0; k < qp.stages.size(); ++k) {
    const OcpQpStage& st = qp.stages[k];
    const Eigen::VectorXd& u = s.u[k];
    const Eigen::VectorXd& x = s.x[k];
    f +=
        0.5 * u.dot(st.R * u) + u.dot(st.S * x) + 0.5 * x.dot(st.Q * x) + st.r.dot(u) + st.q.dot(x);
  }
  return f;
}

}  // namespace galileo::qp
