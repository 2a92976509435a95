#include "impl.hpp"

namespace galileo {

// ---------------------------------------------------------------------------------------
// Block evaluation: one templated function for every scalar type.

template <class T>
void LgrTranscription::Impl::eval(const Block& b, const T* z, T* out) {
  std::vector<T>& buf = pool<T>();
  const PhaseData& pd = P[b.phase];
  const Phase& ph = *pd.ph;
  switch (b.kind) {
    case BlockKind::kCollocation: {
      // Outputs: the state rate the defect needs (nv), L, path constraints, for the
      // normalized baseline the manifold's equalities, residuals and integrands.
      T* x = buf.data();
      T* xi = x + pd.nx + npar + 1;
      const T* u = z + pd.nv;
      const double s = pd.cum[b.segment] + pd.frac[b.segment] * pd.seg.nodes[b.point];
      const double t = pd.t0 + pd.T * s;
      to_state(pd, z, x);
      put_parameters(b, npar, z, x + pd.nx);
      x[pd.nx + npar] = active_time(pd, b, z, s, t);
      ph.dynamics->evaluate(t, x, u, xi, pd.data.get());
      switch (pd.form) {
        case TangentOde::kExact:  // d(dx)/dt, J_r(dx)^-1 xi on a Lie group
          ph.manifold->tangent_rate(pd.x0.data(), z, xi, out);
          break;
        case TangentOde::kFirstOrder:  // d(dx)/dt ~= xi
          std::copy(xi, xi + pd.ndx, out);
          break;
        case TangentOde::kNormalized: {  // dx/dt = v(x, xi) + G(x)^T mu, ambient
          T* normal = xi + pd.ndx;
          ph.manifold->ambient_velocity(x, xi, out);
          ph.manifold->ambient_normals_times(x, u + pd.nu, normal);
          for (int i = 0; i < pd.nx; ++i) out[i] += normal[i];
          break;
        }
      }
      T L(0.0);
      for (const auto& c : ph.running_costs) L += c.term->evaluate(t, x, u);
      out[pd.nv] = L;
      int o = pd.nv + 1;
      for (const auto& c : ph.path_constraints) {
        c.term->evaluate(t, x, u, out + o);
        o += c.term->size();
      }
      if (pd.n_amb > 0) ph.manifold->ambient_constraints(x, out + o);
      o = pd.off_res;
      for (const auto& c : ph.running_costs) {
        const int k = c.term->num_residuals();
        if (k == 0) continue;
        c.term->residuals(t, x, u, out + o);
        o += k;
      }
      for (const auto& c : ph.integral_constraints) {
        c.term->evaluate(t, x, u, out + o);
        o += c.term->size();
      }
      break;
    }
    case BlockKind::kStartPath: {
      T* x = buf.data();
      to_state(pd, z, x);
      put_parameters(b, npar, z, x + pd.nx);
      x[pd.nx + npar] = active_time(pd, b, z, 0.0, pd.t0);
      const T* u = z + pd.nv;
      int o = 0;
      for (const auto& c : ph.path_constraints) {
        if (!c.include_start) continue;
        c.term->evaluate(pd.t0, x, u, out + o);
        o += c.term->size();
      }
      break;
    }
    case BlockKind::kTerminal: {
      T* x = buf.data();
      to_state(pd, z, x);
      put_parameters(b, npar, z, x + pd.nx);
      T phi(0.0);
      for (const auto& c : ph.terminal_costs) phi += c.term->evaluate(x, z[pd.nv]);
      out[0] = phi;
      int o = 1;
      for (const auto& c : ph.terminal_costs) {
        const int k = c.term->num_residuals();
        if (k == 0) continue;
        c.term->residuals(x, z[pd.nv], out + o);
        o += k;
      }
      break;
    }
    case BlockKind::kLinkage: {
      const PhaseData& next = P[b.other];
      T* x = buf.data();
      T* y = x + pd.nx + npar;
      to_state(pd, z, x);
      put_parameters(b, npar, z, x + pd.nx);
      if (ph.jump)
        ph.jump->evaluate(x, y);
      else
        for (int i = 0; i < pd.nx; ++i) y[i] = x[i];
      from_state(next, y, out);
      break;
    }
    case BlockKind::kBoundary: {
      const BoundaryEntry& be = problem.boundary[b.other];
      std::vector<const T*>& pts = ptrs<T>();
      pts.resize(be.points.size() + 1);
      // Past the last point: the parameters, then each point's phase duration.
      pts.back() = z + (b.par_z >= 0 ? b.par_z : b.t_z);
      T* x = buf.data();
      const T* zk = z;
      for (std::size_t k = 0; k < be.points.size(); ++k) {
        const PhaseData& pk = P[be.points[k].phase];
        to_state(pk, zk, x);
        pts[k] = x;
        zk += pk.nv;
        x += pk.nx;
      }
      be.term->evaluate(pts.data(), out);
      break;
    }
  }
}

template void LgrTranscription::Impl::eval(const Block&, const double*, double*);
template void LgrTranscription::Impl::eval(const Block&, const Jet1*, Jet1*);
template void LgrTranscription::Impl::eval(const Block&, const Jet2*, Jet2*);
template void LgrTranscription::Impl::eval(const Block&, const Taped*, Taped*);

}  // namespace galileo
