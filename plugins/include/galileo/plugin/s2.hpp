#pragma once

// The tangent coordinates of the `s2` manifold (unit vectors n in R^3, docs/manifolds.md),
// for dynamics plugins whose state has a unit vector: such a model returns its velocity as
// coordinates in the basis B(n) = [b1 b2] of the tangent plane at n,
//
//   xi = B(n)^T ndot        (galileo::s2::coordinates(n, ndot, xi)),
//
// and the manifold moves n by n (+) v = cos|v| n + sin|v| / |v| B(n) v. S^2 has no smooth
// frame field, so B(n) is smooth on each hemisphere and switches at the equator: on n_z >= 0
// it is the first two columns of the smallest rotation taking e_z to n, on n_z < 0 that of
// diag(1, -1, -1) times the one taking e_z to diag(1, -1, -1) n. The transcription only uses
// B(n) B(n)^T (the tangent projector, smooth everywhere), so the switch is invisible to the
// solver as long as model and manifold use the same B.
//
// Every function takes double or an AD scalar and assumes |n| = 1.

namespace galileo::s2 {

/// b1, b2 (3 entries each): an orthonormal basis of the tangent plane at n with
/// b1 x b2 = n.
template <class T>
void basis(const T* n, T* b1, T* b2) {
  if (n[2] >= 0.0) {
    const T k = 1.0 / (1.0 + n[2]);
    b1[0] = 1.0 - k * n[0] * n[0];
    b1[1] = -k * n[0] * n[1];
    b1[2] = -n[0];
    b2[0] = -k * n[0] * n[1];
    b2[1] = 1.0 - k * n[1] * n[1];
    b2[2] = -n[1];
  } else {
    const T k = 1.0 / (1.0 - n[2]);
    b1[0] = 1.0 - k * n[0] * n[0];
    b1[1] = -k * n[0] * n[1];
    b1[2] = n[0];
    b2[0] = k * n[0] * n[1];
    b2[1] = k * n[1] * n[1] - 1.0;
    b2[2] = -n[1];
  }
}

/// xi = B(n)^T w (2 entries): the tangent coordinates of an ambient vector w (its component
/// along n is dropped).
template <class N, class W, class R>
void coordinates(const N* n, const W* w, R* xi) {
  N b1[3], b2[3];
  basis(n, b1, b2);
  xi[0] = b1[0] * w[0] + b1[1] * w[1] + b1[2] * w[2];
  xi[1] = b2[0] * w[0] + b2[1] * w[1] + b2[2] * w[2];
}

/// w = B(n) v (3 entries): the ambient vector of tangent coordinates v at n.
template <class N, class V, class W>
void ambient(const N* n, const V* v, W* w) {
  N b1[3], b2[3];
  basis(n, b1, b2);
  for (int i = 0; i < 3; ++i) w[i] = b1[i] * v[0] + b2[i] * v[1];
}

}  // namespace galileo::s2
