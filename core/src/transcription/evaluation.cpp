#include "impl.hpp"

namespace galileo {

// ---------------------------------------------------------------------------------------
// Evaluation.

namespace {

// The first entry of v[0..n) that is not finite, or n: a NaN or an infinity times 0 is NaN,
// so the common all-finite case costs a multiply-add per entry, on four independent sums
// (one sum waits on each add: 2.5x slower, 25 us for 20,000 entries).
std::size_t first_non_finite(const double* v, std::size_t n) {
  double p[4] = {0.0, 0.0, 0.0, 0.0};
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (int k = 0; k < 4; ++k) p[k] += v[i + k] * 0.0;
  for (; i < n; ++i) p[0] += v[i] * 0.0;
  if (p[0] + p[1] + p[2] + p[3] == 0.0) return n;
  for (i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return i;
  return n;
}

}  // namespace

// Every model output is checked where it is computed, but the NLP's values are products and
// sums with the phase durations and quadrature weights, which overflow on their own (a
// duration of 1e308): an evaluation whose result is not finite fails, naming the entry, and
// no backend is handed an infinity (Ipopt 3.11 aborts on one at its first point).
template <class Where>
bool LgrTranscription::Impl::finite_result(const double* v, std::size_t n, const char* what,
                                           const Where& where) {
  const std::size_t bad = first_non_finite(v, n);
  if (bad == n) return true;
  std::ostringstream os;
  os << "non-finite " << what << " (" << v[bad] << ") at " << where(bad)
     << "; the phase durations are";
  for (const PhaseData& pd : P) os << ' ' << pd.T;
  failure = os.str();
  return false;
}

void LgrTranscription::Impl::refresh_times(const double* x) {
  double t = problem.start_time;
  for (auto& pd : P) {
    pd.t0 = t;
    pd.T = pd.T_index >= 0 ? x[pd.T_index] : pd.T_fixed;
    t += pd.T;
  }
}

void LgrTranscription::Impl::load_z(Block& b, const double* x) const {
  const int nv = static_cast<int>(b.vars.size());
  if (b.identity_z) {
    for (int i = 0; i < b.nz; ++i) b.z[i] = x[b.vars[i]];
  } else {
    for (int i = 0; i < b.nz; ++i) {
      double s = 0;
      for (int c = 0; c < nv; ++c) s += b.Z(i, c) * x[b.vars[c]];
      b.z[i] = s;
    }
  }
  // A fixed duration enters the terminal block as a constant.
  if (b.kind == BlockKind::kTerminal && P[b.phase].T_index < 0)
    b.z[P[b.phase].nv] = P[b.phase].T_fixed;
  if (b.kind == BlockKind::kBoundary) {
    const std::vector<EventPoint>& points = problem.boundary[b.other].points;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (P[points[k].phase].T_index < 0) b.z[b.t_z + k] = P[points[k].phase].T_fixed;
  }
}

std::string LgrTranscription::Impl::describe_block(const Block& b, int output, bool row) const {
  const PhaseData& pd = P[b.phase];
  const Phase& ph = *pd.ph;
  std::ostringstream os;
  switch (b.kind) {
    case BlockKind::kCollocation: {
      // An integral's row is the whole phase's; its integrand is this point's.
      const bool integral = output >= pd.off_int;
      if (integral && row)
        os << pd.label << ": ";
      else
        os << pd.label << ", segment " << b.segment << ", collocation point " << b.point
           << " (t = " << point_time(pd, b.segment, pd.seg.nodes[b.point]) << "): ";
      if (integral) {
        int o = output - pd.off_int;
        for (const auto& c : ph.integral_constraints) {
          if (o < c.term->size()) {
            os << (row ? "" : "integrand of ") << "integral constraint '" << c.name << "' row "
               << o;
            break;
          }
          o -= c.term->size();
        }
      } else if (output < 0)
        os << "evaluation";
      else if (output < pd.nv) {
        os << "dynamics '" << (ph.dynamics_name.empty() ? std::string("?") : ph.dynamics_name)
           << "' (state rate " << output;
        // Where rates and coordinates correspond, the rate's state by name.
        if (ph.dynamics && ph.dynamics->nx() == pd.nv)
          os << ", of '" << ph.dynamics->state_names()[output] << "'";
        os << ")";
      } else if (output == pd.nv)
        os << "running cost";
      else if (output >= pd.off_res)
        os << "running cost residual " << output - pd.off_res;
      else if (output >= pd.off_amb)
        os << "manifold equality " << output - pd.off_amb;
      else {
        int o = output - pd.nv - 1;
        for (const auto& c : ph.path_constraints) {
          if (o < c.term->size()) {
            os << "path constraint '" << c.name << "' row " << o;
            const std::string row = c.term->row_names()[o];
            if (row != "row " + std::to_string(o)) os << " (" << row << ")";
            break;
          }
          o -= c.term->size();
        }
      }
      break;
    }
    case BlockKind::kStartPath:
      os << pd.label << ", start (t = " << pd.t0 << "): path constraint row " << output;
      break;
    case BlockKind::kTerminal:
      os << pd.label << ", end: terminal cost";
      break;
    case BlockKind::kLinkage:
      os << pd.label << " -> " << P[b.other].label << ": jump/linkage row " << output;
      break;
    case BlockKind::kBoundary:
      os << "boundary constraint '" << problem.boundary[b.other].name << "' row " << output;
      break;
  }
  return os.str();
}

bool LgrTranscription::Impl::ensure_values(const double* x) {
  if (values_valid && std::memcmp(values_x.data(), x, sizeof(double) * n) == 0) return values_ok;
  values_x.assign(x, x + n);
  // Valid only once every block has been evaluated: a model that throws halfway leaves
  // nothing cached for x.
  values_valid = false;
  refresh_times(x);
  for (Block& b : blocks) {
    load_z(b, x);
    eval(b, b.z.data(), b.Fv.data());
    for (int r = 0; r < b.nout; ++r) {
      if (!std::isfinite(b.Fv[r])) {
        failure = "non-finite value at " + describe_block(b, r);
        values_valid = true;
        values_ok = false;
        return false;
      }
    }
  }
  values_valid = values_ok = true;
  return true;
}

bool LgrTranscription::Impl::ensure_first(const double* x) {
  if (first_valid && std::memcmp(first_x.data(), x, sizeof(double) * n) == 0) return first_ok;
  first_x.assign(x, x + n);
  first_valid = false;  // as in ensure_values
  refresh_times(x);
  // The blocks' kept recordings are at x already (the layout's check at the initial point).
  const bool recorded = kept_valid && kept_x.size() == static_cast<std::size_t>(n) &&
                        std::memcmp(kept_x.data(), x, sizeof(double) * n) == 0;
  kept_valid = false;
  for (Block& b : blocks) {
    load_z(b, x);
    if (!block_first(b, recorded)) {
      first_valid = true;
      first_ok = false;
      return false;
    }
  }
  first_valid = first_ok = true;
  if (keep_tapes) {
    kept_x.assign(x, x + n);
    kept_valid = true;
  }
  // The values at x are now known too.
  for (Block& b : blocks) b.Fv = b.F1;
  values_x = first_x;
  values_valid = true;
  values_ok = true;
  return true;
}

bool LgrTranscription::objective(const double* x, double* f) {
  Impl& I = *impl_;
  if (!I.ensure_values(x)) return false;
  I.refresh_times(x);
  double sum = 0;
  for (const Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    if (b.kind == BlockKind::kCollocation)
      sum += pd.T * pd.frac[b.segment] * pd.seg.weights[b.point - 1] * b.Fv[pd.nv];
    else if (b.kind == BlockKind::kTerminal)
      sum += b.Fv[0];
  }
  *f = sum;
  return I.finite_result(f, 1, "objective", [](std::size_t) { return std::string("the sum"); });
}

bool LgrTranscription::gradient(const double* x, double* grad) {
  Impl& I = *impl_;
  if (!I.ensure_first(x)) return false;
  I.refresh_times(x);
  std::fill(grad, grad + I.n, 0.0);
  for (const Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    if (b.kind == BlockKind::kCollocation) {
      const double wq = pd.frac[b.segment] * pd.seg.weights[b.point - 1];
      for (int c = 0; c < nv; ++c) grad[b.vars[c]] += pd.T * wq * b.Jv[pd.nv * nv + c];
      if (pd.T_index >= 0) grad[pd.T_index] += wq * b.F1[pd.nv];
    } else if (b.kind == BlockKind::kTerminal) {
      for (int c = 0; c < nv; ++c) grad[b.vars[c]] += b.Jv[c];
    }
  }
  return I.finite_result(grad, I.n, "gradient entry",
                         [this](std::size_t i) { return variable_name(static_cast<int>(i)); });
}

bool LgrTranscription::constraints(const double* x, double* g) {
  Impl& I = *impl_;
  if (!I.ensure_values(x)) return false;
  I.refresh_times(x);
  for (const PhaseData& pd : I.P) std::fill(g + pd.int_row, g + pd.int_row + pd.n_int, 0.0);
  for (const Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    switch (b.kind) {
      case BlockKind::kCollocation: {
        const double h = pd.T * pd.frac[b.segment];
        for (int r = 0; r < pd.nv; ++r) {
          double s = -h * b.Fv[r];
          for (int i = 0; i <= pd.d; ++i)
            s += pd.seg.D(b.point - 1, i) * x[pd.state_var[b.segment * pd.d + i] + r];
          g[b.row[r]] = s;
        }
        for (int q = pd.nv + 1; q < pd.off_int; ++q)
          if (b.row[q] >= 0) g[b.row[q]] = b.Fv[q];
        const double hw = h * pd.seg.weights[b.point - 1];
        for (int q = pd.off_int; q < b.nout; ++q) g[b.row[q]] += hw * b.Fv[q];
        break;
      }
      case BlockKind::kTerminal:
        break;
      case BlockKind::kLinkage: {
        const PhaseData& next = I.P[b.other];
        for (int r = 0; r < b.nout; ++r) g[b.row[r]] = b.Fv[r] - x[next.state_var[0] + r];
        break;
      }
      default:
        for (int r = 0; r < b.nout; ++r) g[b.row[r]] = b.Fv[r];
    }
  }
  return I.finite_result(g, I.m, "constraint value",
                         [this](std::size_t j) { return constraint_name(static_cast<int>(j)); });
}

int LgrTranscription::jacobian_nonzeros() const { return static_cast<int>(impl_->jac.size()); }

void LgrTranscription::jacobian_structure(int* rows, int* cols) const {
  std::copy(impl_->jac.rows().begin(), impl_->jac.rows().end(), rows);
  std::copy(impl_->jac.cols().begin(), impl_->jac.cols().end(), cols);
}

bool LgrTranscription::jacobian(const double* x, double* values) {
  Impl& I = *impl_;
  if (!I.ensure_first(x)) return false;
  I.refresh_times(x);
  std::fill(values, values + I.jac.size(), 0.0);
  for (const Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    const Block::Index& ix = *b.ix;
    double scale = 1.0, integral_scale = 1.0;
    if (b.kind == BlockKind::kCollocation) {
      const double fw = pd.frac[b.segment] * pd.seg.weights[b.point - 1];
      scale = -pd.T * pd.frac[b.segment];
      integral_scale = pd.T * fw;
      for (int i = 0; i <= pd.d; ++i)
        for (int r = 0; r < pd.nv; ++r)
          values[ix.jac_extra[i * pd.nv + r]] += pd.seg.D(b.point - 1, i);
      for (std::size_t r = 0; r < ix.jac_T.size(); ++r)
        values[ix.jac_T[r]] += -pd.frac[b.segment] * b.F1[r];
      for (std::size_t i = 0; i < ix.jac_T_integral.size(); ++i)
        values[ix.jac_T_integral[i]] += fw * b.F1[pd.off_int + i];
    } else if (b.kind == BlockKind::kLinkage) {
      for (int idx : ix.jac_extra) values[idx] += -1.0;
    }
    const int entries = static_cast<int>(ix.jac_src.size());
    for (int e = 0; e < ix.jac_scaled; ++e) values[ix.jac_dst[e]] += scale * b.Jv[ix.jac_src[e]];
    for (int e = ix.jac_scaled; e < ix.jac_integral; ++e)
      values[ix.jac_dst[e]] += b.Jv[ix.jac_src[e]];
    for (int e = ix.jac_integral; e < entries; ++e)
      values[ix.jac_dst[e]] += integral_scale * b.Jv[ix.jac_src[e]];
  }
  return I.finite_result(values, I.jac.size(), "Jacobian entry", [this, &I](std::size_t e) {
    return constraint_name(I.jac.rows()[e]) + ", " + variable_name(I.jac.cols()[e]);
  });
}

int LgrTranscription::hessian_nonzeros() const { return static_cast<int>(impl_->hess.size()); }

void LgrTranscription::hessian_structure(int* rows, int* cols) const {
  std::copy(impl_->hess.rows().begin(), impl_->hess.rows().end(), rows);
  std::copy(impl_->hess.cols().begin(), impl_->hess.cols().end(), cols);
}

bool LgrTranscription::hessian(const double* x, double sigma, const double* lambda,
                               double* values) {
  Impl& I = *impl_;
  if (!I.ensure_first(x)) return false;
  I.refresh_times(x);
  std::fill(values, values + I.hess.size(), 0.0);
  for (Block& b : I.blocks) {
    const PhaseData& pd = I.P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    I.w_buf.assign(b.nout, 0.0);
    double* w = I.w_buf.data();
    if (b.kind == BlockKind::kCollocation) {
      const double h = pd.T * pd.frac[b.segment];
      const double wq = pd.seg.weights[b.point - 1];
      for (int r = 0; r < pd.nv; ++r) w[r] = -h * lambda[b.row[r]];
      w[pd.nv] = sigma * h * wq;
      for (int q = pd.nv + 1; q < pd.off_int; ++q) w[q] = b.row[q] >= 0 ? lambda[b.row[q]] : 0.0;
      for (int q = pd.off_int; q < b.nout; ++q) w[q] = h * wq * lambda[b.row[q]];
      // d^2/dT d(var) of T F(z): F_var, for the defects, the cost and the integrals (linear
      // in T = h / frac apart from F); on the diagonal, when t and so F depend on T too,
      // d^2 (T F) / dT^2 = 2 F_T + T F_TT, the block's Hessian giving T F_TT.
      for (int c = 0; c < static_cast<int>(b.ix->hess_T.size()); ++c) {
        double s = sigma * wq * b.Jv[pd.nv * nv + c];
        for (int r = 0; r < pd.nv; ++r) s -= lambda[b.row[r]] * b.Jv[r * nv + c];
        for (int q = pd.off_int; q < b.nout; ++q) s += wq * lambda[b.row[q]] * b.Jv[q * nv + c];
        values[b.ix->hess_T[c]] += (c == b.ix->T_column ? 2.0 : 1.0) * pd.frac[b.segment] * s;
      }
    } else if (b.kind == BlockKind::kTerminal) {
      w[0] = sigma;
    } else {
      for (int r = 0; r < b.nout; ++r) w[r] = lambda[b.row[r]];
    }
    bool any = false;
    for (int r = 0; r < b.nout; ++r) any = any || w[r] != 0.0;
    if (!any) continue;
    I.load_z(b, x);
    if (!I.block_hessian(b, w)) return false;
    // Hv = Z^T Hz Z into preallocated buffers (no allocation per evaluation once warm); with
    // Z the identity, Hv is Hz.
    if (!b.identity_z) {
      I.hzz_buf.resize(static_cast<std::size_t>(b.nz) * nv);
      I.hv_buf.resize(static_cast<std::size_t>(nv) * nv);
      Eigen::Map<const MatrixXd> Hz(I.hz_buf.data(), b.nz, b.nz);
      Eigen::Map<MatrixXd> HzZ(I.hzz_buf.data(), b.nz, nv);
      Eigen::Map<MatrixXd> Hv(I.hv_buf.data(), nv, nv);
      HzZ.noalias() = Hz * b.Z;
      Hv.noalias() = b.Z.transpose() * HzZ;
    }
    const double* Hb = b.identity_z ? I.hz_buf.data() : I.hv_buf.data();  // nv x nv, column-major
    const Block::Index& ix = *b.ix;
    for (std::size_t e = 0; e < ix.hess_src.size(); ++e)
      values[ix.hess_dst[e]] += Hb[ix.hess_src[e]];
  }
  return I.finite_result(values, I.hess.size(), "Hessian entry", [this, &I](std::size_t e) {
    return variable_name(I.hess.rows()[e]) + " and " + variable_name(I.hess.cols()[e]);
  });
}

int LgrTranscription::num_residuals() const { return impl_->n_res; }

// Collocation residuals carry the quadrature weight: sqrt(h_k w_j) r, h_k = T f_k.
bool LgrTranscription::residuals(const double* x, double* r) {
  Impl& I = *impl_;
  if (!I.ensure_values(x)) return false;
  I.refresh_times(x);
  for (const Block& b : I.blocks) {
    if (b.n_res == 0) continue;
    const PhaseData& pd = I.P[b.phase];
    const double scale = b.kind == BlockKind::kCollocation
                             ? std::sqrt(pd.T * pd.frac[b.segment] * pd.seg.weights[b.point - 1])
                             : 1.0;
    for (int i = 0; i < b.n_res; ++i) r[b.ix->res_begin + i] = scale * b.Fv[b.res_out + i];
  }
  return I.finite_result(r, static_cast<std::size_t>(I.n_res), "least-squares residual",
                         [](std::size_t i) { return "residual " + std::to_string(i); });
}

int LgrTranscription::residual_jacobian_nonzeros() const {
  return static_cast<int>(impl_->res_jac.size());
}

void LgrTranscription::residual_jacobian_structure(int* rows, int* cols) const {
  std::copy(impl_->res_jac.rows().begin(), impl_->res_jac.rows().end(), rows);
  std::copy(impl_->res_jac.cols().begin(), impl_->res_jac.cols().end(), cols);
}

bool LgrTranscription::residual_jacobian(const double* x, double* values) {
  Impl& I = *impl_;
  if (!I.ensure_first(x)) return false;
  I.refresh_times(x);
  std::fill(values, values + I.res_jac.size(), 0.0);
  for (const Block& b : I.blocks) {
    if (b.n_res == 0) continue;
    const PhaseData& pd = I.P[b.phase];
    const int nv = static_cast<int>(b.vars.size());
    const bool colloc = b.kind == BlockKind::kCollocation;
    const double fw = colloc ? pd.frac[b.segment] * pd.seg.weights[b.point - 1] : 1.0;
    const double scale = colloc ? std::sqrt(pd.T * fw) : 1.0;
    for (int i = 0; i < b.n_res; ++i)
      for (int c = 0; c < nv; ++c) {
        const int idx = b.ix->res_jac_idx[i * nv + c];
        if (idx >= 0) values[idx] += scale * b.Jv[(b.res_out + i) * nv + c];
      }
    if (colloc && pd.T_index >= 0) {
      // d/dT sqrt(T f w) r = sqrt(f w) / (2 sqrt(T)) r
      const double dscale = 0.5 * std::sqrt(fw / pd.T);
      for (int i = 0; i < b.n_res; ++i)
        values[b.ix->res_jac_idx[b.n_res * nv + i]] += dscale * b.F1[b.res_out + i];
    }
  }
  return I.finite_result(values, I.res_jac.size(), "residual Jacobian entry",
                         [this, &I](std::size_t e) {
                           return "residual " + std::to_string(I.res_jac.rows()[e]) + ", " +
                                  variable_name(I.res_jac.cols()[e]);
                         });
}

}  // namespace galileo
