// Two torque-driven pendulums, theta'' = -(g / l) sin(theta) + u, theta = 0 hanging down:
//
//   pendulum:         x = (theta, omega) on R^2 (the default manifold, euclidean)
//   circle_pendulum:  x = (cos theta, sin theta, omega) on circle x R, the circle from the
//                     separate manifold plugin circle.cpp, found by name at run time
//
// Both return xi, the velocity in the tangent space at x: (omega, omega') in both cases.
#include <galileo/plugin/plugin.hpp>

namespace {

struct PendulumParameters {
  explicit PendulumParameters(const galileo::Config& p)
      : g(p.get("g", 9.81)), l(p.get("length", 1.0)) {
    if (!(l > 0)) p.at("length").fail("length must be positive");
  }
  double g, l;
};

struct Pendulum : PendulumParameters {
  using PendulumParameters::PendulumParameters;
  int nx() const { return 2; }
  int nu() const { return 1; }
  std::vector<std::string> state_names() const { return {"theta", "omega"}; }
  std::vector<std::string> control_names() const { return {"torque"}; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xi) const {
    using std::sin;  // unqualified sin: T may be a dual number
    xi[0] = x[1];
    xi[1] = -(g / l) * sin(x[0]) + u[0];
  }
};

struct CirclePendulum : PendulumParameters {
  using PendulumParameters::PendulumParameters;
  int nx() const { return 3; }
  int ndx() const { return 2; }
  int nu() const { return 1; }
  std::string default_manifold() const { return "[circle, {type: euclidean, dim: 1}]"; }
  std::vector<std::string> state_names() const { return {"cos_theta", "sin_theta", "omega"}; }
  std::vector<std::string> control_names() const { return {"torque"}; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xi) const {
    xi[0] = x[2];
    xi[1] = -(g / l) * x[1] + u[0];
  }
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_dynamics<Pendulum>("pendulum", "1.0.0", "example: a pendulum, angle on R");
  registrar.add_dynamics<CirclePendulum>("circle_pendulum", "1.0.0",
                                         "example: a pendulum, angle on the circle plugin");
}
