#pragma once

#include <string>

namespace galileo::app {

struct PlotArgs {
  std::string dir;  ///< a `galileo solve --out` or `galileo mpc --out` folder
  std::string out;  ///< figures' folder; empty: DIR/plots
  std::string format = "svg,png";
};

/// `galileo plot`: runs the bundled matplotlib script (share/galileo/plot/galileo_plot.py)
/// on a run's outputs. 0 when the figures are written; throws Error for bad input or a
/// missing python3 or matplotlib.
int run_plot(const PlotArgs& args);

}  // namespace galileo::app
