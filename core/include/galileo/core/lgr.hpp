#pragma once

// Legendre-Gauss-Radau collocation on one segment, tau in [0, 1] (docs/architecture.md,
// "The transcribed NLP").

#include <Eigen/Core>
#include <vector>

#include "galileo/core/export.hpp"

namespace galileo {

/// The d flipped LGR points on (0, 1]: tau_j = (1 + s_j) / 2 with s_j the roots of
/// P_{d-1}(s) - P_d(s); the last point is 1. These are the Radau IIA abscissae.
GALILEO_API std::vector<double> flipped_radau_points(int d);

/// Quadrature weights of the flipped LGR points on [0, 1]: exact for polynomials of degree
/// <= 2d - 2; the weight of tau_d = 1 is 1 / d^2.
GALILEO_API std::vector<double> flipped_radau_weights(int d);

/// Barycentric weights b_i = 1 / prod_{k != i} (t_i - t_k) (Berrut and Trefethen 2004, eq. 3.2).
GALILEO_API std::vector<double> barycentric_weights(const std::vector<double>& nodes);

/// Matrix E with E(r, i) = l_i(at[r]) for the Lagrange basis l_i on `nodes`, by the second
/// (true) barycentric formula (Berrut and Trefethen 2004, eq. 4.2). A point that coincides
/// with a node gives an exact unit row.
GALILEO_API Eigen::MatrixXd interpolation_matrix(const std::vector<double>& nodes,
                                                 const std::vector<double>& at);

/// Derivative matrix D(i, k) = l_k'(nodes[i]) (Berrut and Trefethen 2004, eq. 9.4), with the
/// diagonal from the negative row sum so that constants differentiate to exactly zero.
GALILEO_API Eigen::MatrixXd differentiation_matrix(const std::vector<double>& nodes);

/// Everything the transcription needs for a segment of state degree d.
struct GALILEO_API LgrSegment {
  explicit LgrSegment(int d);
  int degree;
  std::vector<double> nodes;    ///< d + 1 values: 0, then the flipped LGR points.
  std::vector<double> weights;  ///< d quadrature weights of nodes[1..d].
  Eigen::MatrixXd D;            ///< d x (d + 1): rows of the derivative matrix at nodes[1..d].
};

/// Control nodes of degree d_u: 0, then the d_u flipped LGR points of degree d_u.
GALILEO_API std::vector<double> control_nodes(int du);

}  // namespace galileo
