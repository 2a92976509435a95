#pragma once

// The ceres backend's own options (SolverOptions::backend_options) and their parsing:
// max_outer_iterations (100), initial_penalty (10), penalty_growth (10), max_penalty
// (1e10), violation_reduction (0.25), acceptable_violation (1e-6), inner_max_iterations
// (500, per Ceres solve), linear_solver (sparse_normal_cholesky with SuiteSparse | dense_qr
// | dense_normal_cholesky), curvature (lagrangian | gauss_newton), and the inner Ceres
// tolerances gradient_tolerance (default SolverOptions::tolerance), function_tolerance
// (default max(tolerance^2, 1e-15)) and parameter_tolerance (default max(tolerance / 100,
// 1e-15)). Unknown keys are refused naming the nearest, bad values with their location.

#include <ceres/types.h>

#include <string>

#include "galileo/core/backend.hpp"
#include "galileo/core/constants.hpp"

namespace galileo::ceres_backend {

struct Settings {
  int max_outer_iterations = 100;
  double initial_penalty = 10.0;
  double penalty_growth = 10.0;
  double max_penalty = 1e10;
  double violation_reduction = 0.25;
  double acceptable_violation = 1e-6;
  int inner_max_iterations = 500;
  ceres::LinearSolverType linear_solver = ceres::SPARSE_NORMAL_CHOLESKY;
  bool lagrangian_curvature = true;
  double gradient_tolerance = galileo::kNaN;  // NaN: derived from SolverOptions::tolerance
  double function_tolerance = galileo::kNaN;
  double parameter_tolerance = galileo::kNaN;
};

// Reads backend_options (the generic options are checked already); false with a located
// reason on the first bad entry.
bool parse_settings(const SolverOptions& options, Settings* s, std::string* error);

// The sparse linear algebra library of this Ceres (SuiteSparse first); false without one.
bool sparse_library(ceres::SparseLinearAlgebraLibraryType* library);

}  // namespace galileo::ceres_backend
