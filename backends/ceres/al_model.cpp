#include "al_model.hpp"

#include <ceres/cost_function.h>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <map>
#include <numeric>

#include "galileo/core/error.hpp"

namespace galileo::ceres_backend {
namespace {

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Sparse structures

void SparseRows::build(int rows, int cols, const std::vector<int>& r, const std::vector<int>& c,
                       const std::string& what) {
  const int nnz = static_cast<int>(r.size());
  for (int k = 0; k < nnz; ++k)
    if (r[k] < 0 || r[k] >= rows || c[k] < 0 || c[k] >= cols)
      throw galileo::Error(what + " structure entry " + std::to_string(k) + " is out of range");
  std::vector<int> order(nnz);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return r[a] != r[b] ? r[a] < r[b] : c[a] < c[b]; });
  start.assign(rows + 1, 0);
  slot.assign(nnz, -1);
  vars.clear();
  for (int t = 0; t < nnz; ++t) {
    const int k = order[t];
    if (t == 0 || r[k] != r[order[t - 1]] || c[k] != c[order[t - 1]]) {
      vars.push_back(c[k]);
      ++start[r[k] + 1];
    }
    slot[k] = static_cast<int>(vars.size()) - 1;
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  values.assign(vars.size(), 0.0);
}

void SparseRows::gather(const std::vector<double>& raw) {
  std::fill(values.begin(), values.end(), 0.0);
  for (std::size_t k = 0; k < raw.size(); ++k) values[slot[k]] += raw[k];
}

void Curvature::build(int n, const std::vector<int>& hr, const std::vector<int>& hc,
                      const SparseRows& rjac) {
  std::map<std::int64_t, int> index;
  auto entry = [&](int i, int j) {
    if (i < j) std::swap(i, j);
    const auto key = static_cast<std::int64_t>(i) * n + j;
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    first.push_back(i);
    second.push_back(j);
    return index[key] = static_cast<int>(first.size()) - 1;
  };
  for (std::size_t k = 0; k < hr.size(); ++k) {
    if (hr[k] < 0 || hr[k] >= n || hc[k] < 0 || hc[k] >= n)
      throw galileo::Error("Hessian structure entry " + std::to_string(k) + " is out of range");
    hess_slot.push_back(entry(hr[k], hc[k]));
  }
  const int rows = static_cast<int>(rjac.start.size()) - 1;
  for (int row = 0; row < rows; ++row)
    for (int a = rjac.start[row]; a < rjac.start[row + 1]; ++a)
      for (int b = a; b < rjac.start[row + 1]; ++b) {
        gn_entry.push_back(entry(rjac.vars[a], rjac.vars[b]));
        gn_a.push_back(a);
        gn_b.push_back(b);
      }
  // Every coupled variable needs a diagonal entry to carry its share of the shift.
  const std::size_t coupled = first.size();
  for (std::size_t e = 0; e < coupled; ++e) {
    entry(first[e], first[e]);
    entry(second[e], second[e]);
  }
  value.assign(first.size(), 0.0);
  w_first.assign(first.size(), 0.0);
  w_second.assign(first.size(), 0.0);
}

void Curvature::update(int n, const std::vector<double>& hess, const SparseRows& rjac,
                       bool with_objective) {
  std::fill(value.begin(), value.end(), 0.0);
  for (std::size_t k = 0; k < hess.size(); ++k) value[hess_slot[k]] += hess[k];
  for (std::size_t t = 0; with_objective && t < gn_entry.size(); ++t)
    value[gn_entry[t]] -= rjac.values[gn_a[t]] * rjac.values[gn_b[t]];
  std::vector<double> diag(n, 0.0), load(n, 0.0);
  for (std::size_t e = 0; e < value.size(); ++e)
    if (first[e] == second[e]) diag[first[e]] = std::max(0.0, value[e]);
  for (std::size_t e = 0; e < value.size(); ++e) {
    if (first[e] == second[e]) continue;
    // Split |w_ij| between the two diagonals in proportion to their size (Gershgorin on the
    // diagonally scaled matrix): exact for any positive semidefinite 2x2 block.
    const double di = diag[first[e]], dj = diag[second[e]];
    const double t = di > 0 && dj > 0 ? std::min(1e2, std::max(1e-2, std::sqrt(di / dj))) : 1.0;
    const double a = std::fabs(value[e]);
    w_first[e] = std::sqrt(a * t);
    w_second[e] = (value[e] < 0 ? -1.0 : 1.0) * std::sqrt(a / t);
    load[first[e]] += a * t;
    load[second[e]] += a / t;
  }
  for (std::size_t e = 0; e < value.size(); ++e)
    if (first[e] == second[e]) w_first[e] = std::sqrt(std::max(0.0, value[e] - load[first[e]]));
}

// ---------------------------------------------------------------------------------------
// The NLP evaluated once per point

// An evaluation that throws counts as one that failed.
template <class F>
bool AlModel::guarded(const F& evaluate) {
  try {
    return evaluate();
  } catch (const std::exception& e) {
    exception_message_ = e.what();
  } catch (...) {
    exception_message_ = "unknown exception";
  }
  return false;
}

AlModel::AlModel(TimedNlp& nlp, bool lagrangian_curvature)
    : n(nlp.num_variables()),
      m(nlp.num_constraints()),
      nr(nlp.num_residuals()),
      use_curvature(lagrangian_curvature),
      nlp_(nlp) {
  if (n < 0 || m < 0 || nr < 0) throw galileo::Error("negative problem dimensions");
  xl.resize(n);
  xu.resize(n);
  gl.resize(m);
  gu.resize(m);
  nlp_.bounds(xl.data(), xu.data(), gl.data(), gu.data());
  check_bounds();
  build_rows();
  build_structures();
  z.assign(n + num_slacks_, 0.0);
  al_grad.assign(z.size(), 0.0);
  last_z_.assign(z.size(), galileo::kNaN);
  lambda.assign(row_.size(), 0.0);
  g.assign(m, 0.0);
  r.assign(nr, 0.0);
  grad.assign(n, 0.0);
  grad_rest.assign(n, 0.0);
  h.assign(row_.size(), 0.0);
  in_support_.assign(n, 0);
}

bool AlModel::start() {
  nlp_.initial_point(z.data());
  for (int i = 0; i < n; ++i) z[i] = clamp(z[i], xl[i], xu[i]);
  if (!guarded([this] { return evaluate_values(); })) return false;
  for (int t = 0; t < num_active_rows(); ++t)
    if (slack_[t] >= 0) z[slack_[t]] = clamp(g[row_[t]], gl[row_[t]], gu[row_[t]]);
  PrepareForEvaluation(true, true);
  if (!values_ok || !derivs_ok) return false;
  detect_support();
  return true;
}

// Ceres sets new_evaluation_point also when it evaluates the same point twice in a row (the
// projected line search ends where the candidate evaluation starts), so the point itself
// decides: when the flag is false the point is the one cached and nothing is recomputed.
void AlModel::PrepareForEvaluation(bool evaluate_jacobians, bool /*new_evaluation_point*/) {
  if (z != last_z_) {
    last_z_ = z;
    values_ok = guarded([this] { return evaluate_values(); });
    derivs_fresh = false;
    derivs_ok = false;
  }
  if (evaluate_jacobians && values_ok && !derivs_fresh) {
    derivs_fresh = true;
    derivs_ok = guarded([this] { return evaluate_derivatives(); });
    if (derivs_ok) {  // Ceres asks for derivatives only at its iterates
      accepted_z = z;
      accepted_f = f;
      accepted_violation = violation();
    }
  }
  if (evaluate_jacobians && !(values_ok && derivs_ok)) failed_with_jacobians = true;
}

double AlModel::violation() const {
  double v = 0;
  for (int j = 0; j < m; ++j) v = std::max({v, gl[j] - g[j], g[j] - gu[j]});
  return v;
}

double AlModel::max_abs_h() const {
  double v = 0;
  for (double x : h) v = std::max(v, std::fabs(x));
  return v;
}

void AlModel::adopt_pending_support() {
  for (int i : pending_) {
    in_support_[i] = 1;
    support_.push_back(i);
  }
  std::sort(support_.begin(), support_.end());
  pending_.clear();
}

double AlModel::projected_gradient() const {
  double v = 0;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (fixed(i)) continue;
    double gi = al_grad[i];
    if (at_lower(i)) gi = std::min(gi, 0.0);
    if (at_upper(i)) gi = std::max(gi, 0.0);
    v = std::max(v, std::fabs(gi));
  }
  return v;
}

void AlModel::check_bounds() const {
  for (int i = 0; i < n; ++i)
    if (std::isnan(xl[i]) || std::isnan(xu[i]) || xl[i] > xu[i])
      throw galileo::Error("variable bounds of " + nlp_.variable_name(i) + " are empty or NaN");
  for (int j = 0; j < m; ++j)
    if (std::isnan(gl[j]) || std::isnan(gu[j]) || gl[j] > gu[j] ||
        (gl[j] == gu[j] && !has_bound(gl[j])))
      throw galileo::Error("constraint bounds of " + nlp_.constraint_name(j) + " are empty or NaN");
}

void AlModel::build_rows() {
  zl_ = xl;
  zu_ = xu;
  for (int j = 0; j < m; ++j) {
    const bool lo = has_bound(gl[j]), hi = has_bound(gu[j]);
    if (!lo && !hi) continue;
    row_.push_back(j);
    const bool equality = lo && hi && gl[j] == gu[j];
    slack_.push_back(equality ? -1 : n + num_slacks_++);
    if (equality) continue;
    zl_.push_back(gl[j]);
    zu_.push_back(gu[j]);
  }
}

void AlModel::build_structures() {
  std::vector<int> rows(nlp_.jacobian_nonzeros()), cols(rows.size());
  if (!rows.empty()) nlp_.jacobian_structure(rows.data(), cols.data());
  jac_.build(m, n, rows, cols, "Jacobian");
  jac_raw_.assign(rows.size(), 0.0);
  rows.assign(nr > 0 ? nlp_.residual_jacobian_nonzeros() : 0, 0);
  cols.assign(rows.size(), 0);
  if (!rows.empty()) nlp_.residual_jacobian_structure(rows.data(), cols.data());
  rjac_.build(nr, n, rows, cols, "residual Jacobian");
  rjac_raw_.assign(rows.size(), 0.0);
  if (!use_curvature) return;
  rows.assign(nlp_.hessian_nonzeros(), 0);
  cols.assign(rows.size(), 0);
  if (!rows.empty()) nlp_.hessian_structure(rows.data(), cols.data());
  curv_.build(n, rows, cols, rjac_);
  hess_raw_.assign(rows.size(), 0.0);
  mu_.assign(m, 0.0);
}

bool AlModel::evaluate_values() {
  const double* x = z.data();
  if (!nlp_.objective(x, &f) || !std::isfinite(f)) return false;
  if (m > 0 && !nlp_.constraints(x, g.data())) return false;
  if (nr > 0 && !nlp_.residuals(x, r.data())) return false;
  double half_r2 = 0;
  for (double v : r) half_r2 += 0.5 * v * v;
  f_rest = f - half_r2;
  for (int t = 0; t < num_active_rows(); ++t) {
    const int j = row_[t];
    h[t] = g[j] - (slack_[t] >= 0 ? z[slack_[t]] : gl[j]);
  }
  return std::isfinite(f_rest) && all_finite(g) && all_finite(r);
}

bool AlModel::evaluate_derivatives() {
  const double* x = z.data();
  if (!nlp_.gradient(x, grad.data())) return false;
  if (!jac_raw_.empty() && !nlp_.jacobian(x, jac_raw_.data())) return false;
  if (!rjac_raw_.empty() && !nlp_.residual_jacobian(x, rjac_raw_.data())) return false;
  jac_.gather(jac_raw_);
  rjac_.gather(rjac_raw_);
  grad_rest = grad;
  for (int k = 0; k < nr; ++k)
    for (int p = rjac_.start[k]; p < rjac_.start[k + 1]; ++p)
      grad_rest[rjac_.vars[p]] -= rjac_.values[p] * r[k];
  note_support_growth();
  if (!all_finite(grad_rest) || !all_finite(jac_.values) || !all_finite(rjac_.values)) return false;
  update_al_gradient();
  if (!use_curvature) return true;
  for (int t = 0; t < num_active_rows(); ++t) mu_[row_[t]] = lambda[t] + rho * h[t];
  // A pure least-squares objective keeps plain Gauss-Newton curvature (often better than
  // Newton's on small residuals); otherwise grad^2 f_rest cannot be separated from the
  // residuals' second-order terms, and both join.
  const bool with_objective = nr == 0 || !support_.empty() || !support_detected_;
  const double sigma = with_objective ? 1.0 : 0.0;
  if (!hess_raw_.empty() && !nlp_.hessian(x, sigma, mu_.data(), hess_raw_.data())) return false;
  if (!all_finite(hess_raw_)) return false;
  curv_.update(n, hess_raw_, rjac_, with_objective);
  return true;
}

// grad f + J^T (lambda + rho h) over x, -(lambda + rho h) over the slacks.
void AlModel::update_al_gradient() {
  std::copy(grad.begin(), grad.end(), al_grad.begin());
  for (int t = 0; t < num_active_rows(); ++t) {
    const double mu = lambda[t] + rho * h[t];
    const int j = row_[t];
    for (int p = jac_.start[j]; p < jac_.start[j + 1]; ++p)
      al_grad[jac_.vars[p]] += mu * jac_.values[p];
    if (slack_[t] >= 0) al_grad[slack_[t]] = -mu;
  }
}

// What counts as a nonzero of grad f_rest (f_rest = f - 1/2|r|^2 cancels to roundoff).
double AlModel::support_threshold() const {
  double scale = 1.0;
  for (double v : grad) scale = std::max(scale, std::fabs(v));
  return 1e-12 * scale;
}

void AlModel::note_support_growth() {
  if (!support_detected_) return;
  const double tiny = support_threshold();
  for (int i = 0; i < n; ++i)
    if (!in_support_[i] && std::fabs(grad_rest[i]) > tiny &&
        std::find(pending_.begin(), pending_.end(), i) == pending_.end())
      pending_.push_back(i);
}

// The support of grad f_rest: its nonzeros at the start and at a deterministic perturbation
// of it (a zero at one point is rarely a zero at both).
void AlModel::detect_support() {
  mark_support();
  const std::vector<double> z0 = z;
  unsigned state = 12345u;
  for (int i = 0; i < n; ++i) {
    state = state * 1103515245u + 12345u;
    const double sign = (state >> 16) & 1u ? 1.0 : -1.0;
    z[i] = clamp(z0[i] + sign * 1e-3 * (1.0 + std::fabs(z0[i])), zl_[i], zu_[i]);
  }
  PrepareForEvaluation(true, true);
  if (values_ok && derivs_ok) mark_support();
  z = z0;
  PrepareForEvaluation(true, true);
  support_.clear();
  for (int i = 0; i < n; ++i)
    if (in_support_[i]) support_.push_back(i);
  support_detected_ = true;
}

void AlModel::mark_support() {
  const double tiny = support_threshold();
  for (int i = 0; i < n; ++i)
    if (std::fabs(grad_rest[i]) > tiny) in_support_[i] = 1;
}

// ---------------------------------------------------------------------------------------
// Residual blocks: each copies its row from the model's cache

namespace {

class RowCost : public ceres::CostFunction {
 protected:
  RowCost(const AlModel& model, int blocks) : model_(model) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->assign(blocks, 1);
  }
  // Cache state for this call: values needed always, derivatives when asked for.
  bool ready(double** jacobians) const {
    return model_.values_ok && (jacobians == nullptr || model_.derivs_ok);
  }
  static void put(double** jacobians, int block, double value) {
    if (jacobians[block] != nullptr) jacobians[block][0] = value;
  }
  const AlModel& model_;
};

// sqrt(rho) (h_t + lambda_t / rho): the row's variables, then its slack if any.
class PenaltyCost final : public RowCost {
 public:
  PenaltyCost(const AlModel& model, int t, int blocks) : RowCost(model, blocks), t_(t) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    if (!ready(jacobians)) return false;
    const double sr = std::sqrt(model_.rho);
    residuals[0] = sr * (model_.h[t_] + model_.lambda[t_] / model_.rho);
    if (jacobians == nullptr) return true;
    const SparseRows& J = model_.jacobian();
    const int j = model_.nlp_row(t_);
    int block = 0;
    for (int p = J.start[j]; p < J.start[j + 1]; ++p) put(jacobians, block++, sr * J.values[p]);
    if (model_.slack(t_) >= 0) put(jacobians, block, -sr);
    return true;
  }

 private:
  int t_;
};

// One least-squares residual r_k of the objective.
class ResidualCost final : public RowCost {
 public:
  ResidualCost(const AlModel& model, int k, int blocks) : RowCost(model, blocks), k_(k) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    if (!ready(jacobians)) return false;
    residuals[0] = model_.r[k_];
    if (jacobians == nullptr) return true;
    const SparseRows& J = model_.residual_jacobian();
    int block = 0;
    for (int p = J.start[k_]; p < J.start[k_ + 1]; ++p) put(jacobians, block++, J.values[p]);
    return true;
  }

 private:
  int k_;
};

// r0 = sqrt(2 (f_rest - shift)); fails (Ceres rejects the step) at or below the shift.
class ObjectiveCost final : public RowCost {
 public:
  explicit ObjectiveCost(const AlModel& model)
      : RowCost(model, static_cast<int>(model.objective_support().size())) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    if (!ready(jacobians)) return false;
    const double gap = model_.f_rest - model_.shift;
    if (!(gap > 0)) return false;
    const double r0 = std::sqrt(2.0 * gap);
    residuals[0] = r0;
    if (jacobians == nullptr) return true;
    int block = 0;
    for (int i : model_.objective_support()) put(jacobians, block++, model_.grad_rest[i] / r0);
    return true;
  }
};

// A zero-valued row carrying one rank-one factor of the missing curvature.
class CurvatureCost final : public RowCost {
 public:
  CurvatureCost(const AlModel& model, int e, int blocks) : RowCost(model, blocks), e_(e) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    if (!ready(jacobians)) return false;
    residuals[0] = 0.0;
    if (jacobians == nullptr) return true;
    const Curvature& c = model_.curvature();
    put(jacobians, 0, c.w_first[e_]);
    if (c.first[e_] != c.second[e_]) put(jacobians, 1, c.w_second[e_]);
    return true;
  }

 private:
  int e_;
};

}  // namespace

std::unique_ptr<ceres::Problem> make_problem(AlModel& model, int* residual_blocks) {
  ceres::Problem::Options po;
  po.evaluation_callback = &model;
  auto problem = std::make_unique<ceres::Problem>(po);
  std::vector<double>& z = model.z;
  for (std::size_t i = 0; i < z.size(); ++i) problem->AddParameterBlock(&z[i], 1);
  double b;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (model.fixed(i)) {
      problem->SetParameterBlockConstant(&z[i]);
      continue;
    }
    if (model.lower(i, &b)) problem->SetParameterLowerBound(&z[i], 0, b);
    if (model.upper(i, &b)) problem->SetParameterUpperBound(&z[i], 0, b);
  }
  *residual_blocks = 0;
  auto add = [&](ceres::CostFunction* cost, std::vector<double*>& blocks) {
    if (blocks.empty()) {
      delete cost;  // a constant row changes nothing in the minimization
      return;
    }
    problem->AddResidualBlock(cost, nullptr, blocks);
    ++*residual_blocks;
  };
  std::vector<double*> blocks;
  const SparseRows& J = model.jacobian();
  for (int t = 0; t < model.num_active_rows(); ++t) {
    const int j = model.nlp_row(t), s = model.slack(t);
    blocks.clear();
    for (int p = J.start[j]; p < J.start[j + 1]; ++p) blocks.push_back(&z[J.vars[p]]);
    if (s >= 0) blocks.push_back(&z[s]);
    add(new PenaltyCost(model, t, static_cast<int>(blocks.size())), blocks);
  }
  const SparseRows& R = model.residual_jacobian();
  for (int k = 0; k < model.nr; ++k) {
    blocks.clear();
    for (int p = R.start[k]; p < R.start[k + 1]; ++p) blocks.push_back(&z[R.vars[p]]);
    add(new ResidualCost(model, k, static_cast<int>(blocks.size())), blocks);
  }
  blocks.clear();
  for (int i : model.objective_support()) blocks.push_back(&z[i]);
  add(new ObjectiveCost(model), blocks);
  if (!model.use_curvature) return problem;
  const Curvature& c = model.curvature();
  for (std::size_t e = 0; e < c.first.size(); ++e) {
    blocks.assign(1, &z[c.first[e]]);
    if (c.first[e] != c.second[e]) blocks.push_back(&z[c.second[e]]);
    add(new CurvatureCost(model, static_cast<int>(e), static_cast<int>(blocks.size())), blocks);
  }
  return problem;
}

}  // namespace galileo::ceres_backend
