// A torque-driven pendulum: theta' = omega, omega' = -(g / l) sin(theta) + u.
#include <galileo/plugin/plugin.hpp>

namespace {

struct Pendulum {
  explicit Pendulum(const galileo::Config& p) : g(p.get("g", 9.81)), l(p.get("length", 1.0)) {}
  int nx() const { return 2; }
  int nu() const { return 1; }
  std::vector<std::string> state_names() const { return {"theta", "omega"}; }
  std::vector<std::string> control_names() const { return {"torque"}; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    using std::sin;
    xdot[0] = x[1];
    xdot[1] = -(g / l) * sin(x[0]) + u[0];
  }
  double g, l;
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_dynamics<Pendulum>("pendulum", "1.0.0", "out-of-tree test: a pendulum");
}
