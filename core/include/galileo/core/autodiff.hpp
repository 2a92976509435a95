#pragma once

// Forward-mode automatic differentiation on small dense blocks (docs/derivatives.md).
//
// Models, costs and constraints are written once as templates on the scalar and are
// evaluated on three scalar types: double (values), Jet1 (first derivatives) and Jet2 =
// Dual<Jet1> (second derivatives, forward over forward; see galileo/core/dual.hpp). Blocks wider
// than kJetWidth are differentiated in chunks of kJetWidth directions, so a block of any size works
// with the same compiled scalar types. These types are part of the plugin ABI.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "galileo/core/dual.hpp"
#include "galileo/core/tape.hpp"

namespace galileo {

inline constexpr int kJetWidth = 8;
using Jet1 = Dual<double, kJetWidth>;
using Jet2 = Dual<Jet1, kJetWidth>;

/// True when the value and every derivative component are finite.
inline bool all_finite(double x) { return std::isfinite(x); }
inline bool all_finite(const Jet1& x) { return isfinite(x); }
inline bool all_finite(const Jet2& x) { return isfinite(x); }

/// A per-thread buffer of n values of T, grown on demand and then reused, so that generic
/// code needs no heap allocation once warm. Each call site uses its own Slot: buffers of the
/// same (T, Slot) alias.
template <class T, int Slot>
T* thread_scratch(std::size_t n) {
  thread_local std::vector<T> buffer;
  if (buffer.size() < n) buffer.resize(n);
  return buffer.data();
}

/// Preallocated buffers for the block evaluators below: sized once, reused (no allocation
/// in evaluation once warm).
struct AdScratch {
  std::vector<Jet1> z1, out1;
  std::vector<Jet2> z2, out2;
  void reserve(int n_z, int n_out) {
    if (static_cast<int>(z1.size()) < n_z) {
      z1.resize(n_z);
      z2.resize(n_z);
    }
    if (static_cast<int>(out1.size()) < n_out) {
      out1.resize(n_out);
      out2.resize(n_out);
    }
  }
};

/// out = F(z) and its dense Jacobian J (n_out x n_z, column-major: J[r + c * n_out]; with
/// row_major, J[r * n_z + c]). F is callable as f(const T* z, T* out) for T in {double, Jet1,
/// Jet2}. Returns false when a value or derivative is not finite.
template <class F>
bool ad_jacobian(const F& f, int n_z, int n_out, const double* z, double* out, double* J,
                 AdScratch& s, bool row_major = false) {
  s.reserve(n_z, n_out);
  bool finite = true;
  if (n_z == 0) {
    f(z, out);
    for (int r = 0; r < n_out; ++r) finite = finite && std::isfinite(out[r]);
    return finite;
  }
  for (int c0 = 0; c0 < n_z; c0 += kJetWidth) {
    const int width = std::min(kJetWidth, n_z - c0);
    for (int i = 0; i < n_z; ++i) {
      s.z1[i] = Jet1(z[i]);
      if (i >= c0 && i < c0 + width) s.z1[i].v[i - c0] = 1.0;
    }
    f(s.z1.data(), s.out1.data());
    for (int r = 0; r < n_out; ++r) {
      const Jet1& o = s.out1[r];
      if (c0 == 0) out[r] = o.a;
      if (row_major)
        for (int k = 0; k < width; ++k) J[r * n_z + c0 + k] = o.v[k];
      else
        for (int k = 0; k < width; ++k) J[r + (c0 + k) * n_out] = o.v[k];
      finite = finite && all_finite(o);
    }
  }
  return finite;
}

/// H = d^2/dz^2 (sum_r w_r F_r(z)) as a full symmetric n_z x n_z column-major matrix, by
/// forward-over-forward passes over pairs of direction chunks (upper pairs only).
template <class F>
bool ad_hessian(const F& f, int n_z, int n_out, const double* z, const double* w, double* H,
                AdScratch& s) {
  s.reserve(n_z, n_out);
  bool finite = true;
  for (int a0 = 0; a0 < n_z; a0 += kJetWidth) {
    const int wa = std::min(kJetWidth, n_z - a0);
    for (int b0 = a0; b0 < n_z; b0 += kJetWidth) {
      const int wb = std::min(kJetWidth, n_z - b0);
      for (int i = 0; i < n_z; ++i) {
        Jet1 inner(z[i]);
        if (i >= b0 && i < b0 + wb) inner.v[i - b0] = 1.0;
        s.z2[i] = Jet2(inner);
        if (i >= a0 && i < a0 + wa) s.z2[i].v[i - a0] = Jet1(1.0);
      }
      f(s.z2.data(), s.out2.data());
      for (int ia = 0; ia < wa; ++ia) {
        for (int ib = 0; ib < wb; ++ib) {
          double h = 0.0;
          for (int r = 0; r < n_out; ++r) h += w[r] * s.out2[r].v[ia].v[ib];
          H[(a0 + ia) + (b0 + ib) * n_z] = h;
          H[(b0 + ib) + (a0 + ia) * n_z] = h;
        }
      }
      for (int r = 0; r < n_out; ++r) finite = finite && (w[r] == 0.0 || all_finite(s.out2[r]));
    }
  }
  return finite;
}

}  // namespace galileo
