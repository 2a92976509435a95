#pragma once

#include <string>

namespace galileo::app {

struct CheckPluginArgs {
  std::string target;    ///< a plugin name, or a library file (every plugin in it)
  std::string kind;      ///< only plugins of this kind ("running_cost", ...); empty: all
  std::string params;    ///< YAML map: the plugin's parameters
  std::string manifold;  ///< YAML manifold spec for dynamics (default: its own) and terms
  std::string dynamics;  ///< YAML dynamics spec giving a term its phase
  int samples = 10;
  double radius = 1.0;
  double tolerance = 1e-6;
  bool json = false;
};

/// `galileo check-plugin`: galileo::testing's checks of manifolds, dynamics, running and
/// terminal costs and path constraints, as a pass/fail table (or JSON). Returns 0 when every
/// check of every plugin passed, 1 otherwise; throws Error for bad input (an unknown plugin,
/// a library that does not load, a malformed spec).
int run_check_plugin(const CheckPluginArgs& args);

}  // namespace galileo::app
