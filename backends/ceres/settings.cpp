#include "settings.hpp"

#include <algorithm>
#include <vector>

#include "galileo/core/backend_base.hpp"
#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"

namespace galileo::ceres_backend {
namespace {

const std::vector<std::string>& option_names() {
  static const std::vector<std::string> names = {
      "max_outer_iterations", "initial_penalty",     "penalty_growth",
      "max_penalty",          "violation_reduction", "acceptable_violation",
      "inner_max_iterations", "linear_solver",       "curvature",
      "gradient_tolerance",   "function_tolerance",  "parameter_tolerance"};
  return names;
}

double positive(const Config& v, const std::string& key) {
  const double d = v.as_double();
  if (!(d > 0)) v.fail("ceres option '" + key + "' must be positive");
  return d;
}

int at_least_one(const Config& v, const std::string& key) {
  const int i = v.as_int();
  if (i < 1) v.fail("ceres option '" + key + "' must be at least 1");
  return i;
}

std::string one_of(const Config& v, const std::string& key,
                   const std::vector<std::string>& allowed) {
  const std::string s = v.as_string();
  if (std::find(allowed.begin(), allowed.end(), s) != allowed.end()) return s;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  v.fail("'" + s + "' is not a valid value of ceres option '" + key + "' (valid: " + list + ")" +
         galileo::did_you_mean(s, allowed));
}

void apply_option(const std::string& key, const Config& v, Settings* s) {
  if (key == "max_outer_iterations") {
    s->max_outer_iterations = at_least_one(v, key);
  } else if (key == "initial_penalty") {
    s->initial_penalty = positive(v, key);
  } else if (key == "penalty_growth") {
    s->penalty_growth = v.as_double();
    if (!(s->penalty_growth > 1)) v.fail("ceres option 'penalty_growth' must be greater than 1");
  } else if (key == "max_penalty") {
    s->max_penalty = positive(v, key);
  } else if (key == "violation_reduction") {
    s->violation_reduction = v.as_double();
    if (!(s->violation_reduction > 0 && s->violation_reduction < 1))
      v.fail("ceres option 'violation_reduction' must be in (0, 1)");
  } else if (key == "acceptable_violation") {
    s->acceptable_violation = positive(v, key);
  } else if (key == "inner_max_iterations") {
    s->inner_max_iterations = at_least_one(v, key);
  } else if (key == "linear_solver") {
    const std::string ls =
        one_of(v, key, {"sparse_normal_cholesky", "dense_qr", "dense_normal_cholesky"});
    s->linear_solver = ls == "dense_qr"                ? ceres::DENSE_QR
                       : ls == "dense_normal_cholesky" ? ceres::DENSE_NORMAL_CHOLESKY
                                                       : ceres::SPARSE_NORMAL_CHOLESKY;
    ceres::SparseLinearAlgebraLibraryType lib;
    if (s->linear_solver == ceres::SPARSE_NORMAL_CHOLESKY && !sparse_library(&lib))
      v.fail("this Ceres has no sparse linear algebra library; use dense_qr");
  } else if (key == "curvature") {
    s->lagrangian_curvature = one_of(v, key, {"lagrangian", "gauss_newton"}) == "lagrangian";
  } else if (key == "gradient_tolerance") {
    s->gradient_tolerance = positive(v, key);
  } else if (key == "function_tolerance") {
    s->function_tolerance = positive(v, key);
  } else if (key == "parameter_tolerance") {
    s->parameter_tolerance = positive(v, key);
  } else {
    v.fail("unknown ceres option '" + key + "'" + galileo::did_you_mean(key, option_names()));
  }
}

}  // namespace

bool sparse_library(ceres::SparseLinearAlgebraLibraryType* library) {
  for (auto lib : {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE}) {
    if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(lib)) {
      *library = lib;
      return true;
    }
  }
  return false;
}

bool parse_settings(const SolverOptions& options, Settings* s, std::string* error) {
  if (options.hessian != galileo::HessianStrategy::kExact) {
    *error = "ceres chooses its curvature itself: solver.hessian must be exact, not " +
             galileo::to_string(options.hessian) +
             " (backend_options: {curvature: gauss_newton} drops the Lagrangian's)";
    return false;
  }
  const Config& bo = options.backend_options;
  return galileo::read_backend_options(
      options, [&](const std::string& key, const Config& v) { apply_option(key, v, s); }, error,
      [&] {
        if (s->max_penalty < s->initial_penalty)
          bo.fail("ceres option 'max_penalty' must be at least initial_penalty");
      });
}

}  // namespace galileo::ceres_backend
