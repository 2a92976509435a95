// Bryson-Denham (Bryson and Ho 1975) in Mayer form: the double integrator with the running cost
// as a third state, x1' = x2, x2' = u, x3' = u^2 / 2, so that J = x3(1). The state
// constraint x1 <= l is a state bound in the problem file.
#include <galileo/plugin/plugin.hpp>

namespace {

struct BrysonDenham {
  explicit BrysonDenham(const galileo::Config&) {}
  int nx() const { return 3; }
  int nu() const { return 1; }
  std::vector<std::string> state_names() const { return {"x1", "x2", "cost"}; }
  std::vector<std::string> control_names() const { return {"u"}; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = u[0];
    xdot[2] = 0.5 * u[0] * u[0];
  }
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_dynamics<BrysonDenham>("bryson_denham", GALILEO_VERSION,
                                       "double integrator with the cost 1/2 int u^2 as a state");
}
