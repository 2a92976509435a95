#include "impl.hpp"

namespace galileo {

// Segment k on the LGR points of degree d + 1 (tau_0 = 0, tau_1..tau_M): with F_l the rate at
// the polynomial's state and control at tau_l, the grid's collocation equations
// D_{:,0} X_0 + D_{:,1:M} Xhat = h F give Xhat = D_{:,1:M}^{-1} (h F - D_{:,0} X_0), which the
// error compares with the polynomial's X(tau_l).
std::vector<std::vector<double>> LgrTranscription::mesh_errors(const double* x) const {
  const Impl& I = *impl_;
  std::vector<std::vector<double>> out;
  double t0 = I.problem.start_time;
  for (const PhaseData& pd : I.P) {
    const Phase& ph = *pd.ph;
    if (pd.form == TangentOde::kNormalized)
      throw Error("phase '" + ph.name + "': mesh errors need tangent_ode exact or first_order");
    const double T = pd.T_index >= 0 ? x[pd.T_index] : pd.T_fixed;
    const LgrSegment fine(pd.d + 1);
    const int M = pd.d + 1;
    const Eigen::PartialPivLU<MatrixXd> lu(fine.D.rightCols(M));
    const std::vector<double> taus(fine.nodes.begin() + 1, fine.nodes.end());
    const MatrixXd Es = interpolation_matrix(pd.seg.nodes, taus);
    const MatrixXd Eu = interpolation_matrix(pd.unodes, taus);
    std::vector<double> errors;
    std::vector<double> xs(pd.nx + I.npar + 1), xi(pd.ndx), us(pd.nu);
    std::copy(x + I.par_var, x + I.par_var + I.npar, xs.begin() + pd.nx);
    MatrixXd U;
    for (int k = 0; k < pd.N; ++k) {
      I.segment_controls(pd, x, k, &U);
      const double h = T * pd.frac[k];
      MatrixXd X(M, pd.nv), F(M, pd.nv);
      Eigen::VectorXd X0(pd.nv);
      for (int r = 0; r < pd.nv; ++r) X0(r) = x[pd.state_var[k * pd.d] + r];
      bool finite = true;
      for (int l = 0; l < M; ++l) {
        for (int r = 0; r < pd.nv; ++r) {
          double v = 0;
          for (int i = 0; i <= pd.d; ++i) v += Es(l, i) * x[pd.state_var[k * pd.d + i] + r];
          X(l, r) = v;
        }
        for (int r = 0; r < pd.nu; ++r) us[r] = Eu.row(l).dot(U.col(r));
        Eigen::VectorXd z = X.row(l).transpose();
        to_state(pd, z.data(), xs.data());
        const double t = t0 + T * (pd.cum[k] + pd.frac[k] * taus[l]);
        xs[pd.nx + I.npar] = t;
        ph.dynamics->evaluate(t, xs.data(), us.data(), xi.data(), pd.data.get());
        Eigen::VectorXd rate(pd.nv);
        if (pd.form == TangentOde::kExact)
          ph.manifold->tangent_rate(pd.x0.data(), z.data(), xi.data(), rate.data());
        else
          rate = Eigen::Map<const Eigen::VectorXd>(xi.data(), pd.ndx);
        F.row(l) = rate.transpose();
        finite = finite && rate.allFinite();
      }
      if (!finite) {
        errors.push_back(kNaN);
        continue;
      }
      const MatrixXd Xhat = lu.solve(h * F - fine.D.col(0) * X0.transpose());
      const double scale = 1.0 + std::max(X.cwiseAbs().maxCoeff(), X0.cwiseAbs().maxCoeff());
      errors.push_back((Xhat - X).cwiseAbs().maxCoeff() / scale);
    }
    out.push_back(std::move(errors));
    t0 += T;
  }
  return out;
}

}  // namespace galileo
