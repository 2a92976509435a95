// Brachistochrone (Bernoulli 1696; the optimum is a cycloid): a bead slides without friction under
// gravity g; the control is the path angle theta from the vertical (y points down).
//   x' = v sin(theta),  y' = v cos(theta),  v' = g cos(theta)
#include <galileo/plugin/plugin.hpp>

#include <cmath>

namespace {

struct Brachistochrone {
  explicit Brachistochrone(const galileo::Config& p) : g(p.get("g", 9.81)) {}
  int nx() const { return 3; }
  int nu() const { return 1; }
  std::vector<std::string> state_names() const { return {"x", "y", "v"}; }
  std::vector<std::string> control_names() const { return {"theta"}; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    using std::cos;
    using std::sin;
    xdot[0] = x[2] * sin(u[0]);
    xdot[1] = x[2] * cos(u[0]);
    xdot[2] = g * cos(u[0]);
  }
  double g;
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_dynamics<Brachistochrone>("brachistochrone", GALILEO_VERSION,
                                          "bead on a wire under gravity; parameter g (9.81)");
}
