#include "impl.hpp"

namespace galileo {

LgrTranscription::Counts LgrTranscription::counts() const {
  Counts c;
  for (const PhaseData& pd : impl_->P) {
    c.state_variables += pd.nv * (pd.N * pd.d + 1);
    c.control_variables += pd.nu * (pd.N * pd.du + (pd.has_initial_control ? 1 : 0));
    c.duration_variables += pd.T_index >= 0 ? 1 : 0;
    c.normal_velocity_variables += pd.N * pd.d * pd.n_amb;
    c.defect_constraints += pd.N * pd.d * pd.nv;

    c.path_constraints += pd.N * pd.d * pd.n_path + pd.n_path_start;
    c.integral_constraints += pd.n_int;
  }
  c.parameter_variables = impl_->npar;
  for (const Block& b : impl_->blocks) {
    if (b.kind == BlockKind::kLinkage) c.linkage_constraints += b.nout;
    if (b.kind == BlockKind::kBoundary) c.boundary_constraints += b.nout;
    if (b.kind == BlockKind::kCollocation) {
      const PhaseData& pd = impl_->P[b.phase];
      for (int q = pd.off_amb; q < pd.off_amb + pd.n_amb; ++q)
        c.manifold_constraints += b.row[q] >= 0;
    }
  }
  return c;
}

LgrTranscription::ScalingGroups LgrTranscription::scaling_groups() const {
  const Impl& I = *impl_;
  ScalingGroups g;
  g.variables.assign(I.n, -1);
  g.rows.assign(I.m, -1);
  std::vector<int> first;  // per phase: its first group, then states, controls, mu, T
  int next = 0;
  for (const PhaseData& pd : I.P) {
    first.push_back(next);
    auto assign = [&](int begin, int count, int group) {
      if (begin < 0) return;
      for (int i = 0; i < count; ++i) g.variables[begin + i] = group + i;
    };
    for (int s : pd.state_var) assign(s, pd.nv, next);
    for (int c : pd.control_var) assign(c, pd.nu, next + pd.nv);
    for (int mu : pd.mu_var) assign(mu, pd.n_amb, next + pd.nv + pd.nu);
    assign(pd.T_index, 1, next + pd.nv + pd.nu + pd.n_amb);
    next += pd.nv + pd.nu + pd.n_amb + 1;
  }
  for (int i = 0; i < I.npar; ++i) g.variables[I.par_var + i] = next++;
  for (const Block& b : I.blocks) {
    if (b.kind == BlockKind::kCollocation)
      for (int r = 0; r < I.P[b.phase].nv; ++r) g.rows[b.row[r]] = first[b.phase] + r;
    else if (b.kind == BlockKind::kLinkage)
      for (int r = 0; r < b.nout; ++r) g.rows[b.row[r]] = first[b.other] + r;
  }
  return g;
}

std::vector<double> LgrTranscription::durations(const double* x) const {
  std::vector<double> out;
  for (const PhaseData& pd : impl_->P) out.push_back(pd.T_index >= 0 ? x[pd.T_index] : pd.T_fixed);
  return out;
}

std::vector<double> LgrTranscription::parameters(const double* x) const {
  return std::vector<double>(x + impl_->par_var, x + impl_->par_var + impl_->npar);
}

void LgrTranscription::Impl::segment_controls(const PhaseData& pd, const double* x, int k,
                                              MatrixXd* U) const {
  U->resize(pd.du + 1, pd.nu);
  for (int i = 0; i <= pd.du; ++i) {
    const int node = k * pd.du + i;
    if (pd.control_var[node] >= 0) {
      for (int r = 0; r < pd.nu; ++r) (*U)(i, r) = x[pd.control_var[node] + r];
    } else {
      for (int r = 0; r < pd.nu; ++r) {
        double s = 0;
        for (const auto& [nd, coef] : pd.start_ctrl) s += coef * x[pd.control_var[nd] + r];
        (*U)(i, r) = s;
      }
    }
  }
}

PhaseTrajectory LgrTranscription::Impl::sample(int p, const double* x, bool dense,
                                               int samples) const {
  const PhaseData& pd = P[p];
  const Phase& ph = *pd.ph;
  PhaseTrajectory out;
  out.name = ph.name;
  out.state_names = ph.dynamics->state_names();
  out.control_names = ph.dynamics->control_names();
  double t0 = problem.start_time;
  for (int q = 0; q < p; ++q) t0 += P[q].T_index >= 0 ? x[P[q].T_index] : P[q].T_fixed;
  const double T = pd.T_index >= 0 ? x[pd.T_index] : pd.T_fixed;
  std::vector<double> xs(pd.nx), dx(pd.nv), us(pd.nu);
  MatrixXd U;
  auto emit = [&](double t) {
    out.t.push_back(t);
    out.x.push_back(xs);
    out.u.push_back(us);
  };
  for (int k = 0; k < pd.N; ++k) {
    segment_controls(pd, x, k, &U);
    std::vector<double> taus;
    if (dense) {
      const int count = samples + (k == pd.N - 1 ? 1 : 0);
      for (int s = 0; s < count; ++s) taus.push_back(static_cast<double>(s) / samples);
    } else {
      if (k == 0) taus.push_back(0.0);
      for (int j = 1; j <= pd.d; ++j) taus.push_back(pd.seg.nodes[j]);
    }
    const MatrixXd Es = interpolation_matrix(pd.seg.nodes, taus);
    const MatrixXd Eu = interpolation_matrix(pd.unodes, taus);
    for (std::size_t s = 0; s < taus.size(); ++s) {
      for (int r = 0; r < pd.nv; ++r) {
        double v = 0;
        for (int i = 0; i <= pd.d; ++i) v += Es(s, i) * x[pd.state_var[k * pd.d + i] + r];
        dx[r] = v;
      }
      to_state(pd, dx.data(), xs.data());
      for (int r = 0; r < pd.nu; ++r) us[r] = Eu.row(s).dot(U.col(r));
      emit(t0 + T * (pd.cum[k] + pd.frac[k] * taus[s]));
    }
  }
  return out;
}

Trajectory LgrTranscription::collocation_trajectory(const double* x) const {
  Trajectory t;
  for (int p = 0; p < static_cast<int>(impl_->P.size()); ++p)
    t.phases.push_back(impl_->sample(p, x, false, 0));
  t.parameters = parameters(x);
  return t;
}

Trajectory LgrTranscription::dense_trajectory(const double* x, int samples_per_segment) const {
  if (samples_per_segment < 1) throw Error("dense samples per segment must be at least 1");
  Trajectory t;
  for (int p = 0; p < static_cast<int>(impl_->P.size()); ++p)
    t.phases.push_back(impl_->sample(p, x, true, samples_per_segment));
  t.parameters = parameters(x);
  return t;
}

}  // namespace galileo
