// A spherical pendulum of length l with its direction on the unit sphere s2, driven by a
// force per unit mass u on the bob (gravity g along -z):
//
//   x = (n, v) on s2 x R^3: n the unit direction of the rod, v = n' (3, tangent to the sphere)
//   n'' = P(n) (g_vec + u) / l - |v|^2 n,   P(n) = I - n n^T   (the rod's tension removed)
//   xi  = (B(n)^T v, n'')                                      (galileo/plugin/s2.hpp)
//
// With n . v = 0 at the start it stays 0: d(n . v)/dt = -(n . v)^2. The component of u along
// the rod does nothing; a cost on |u| sets it to zero.
#include <galileo/plugin/plugin.hpp>
#include <galileo/plugin/s2.hpp>

#include <cmath>

namespace {

struct SphericalPendulum {
  explicit SphericalPendulum(const galileo::Config& p)
      : g(p.get("g", 9.81)), l(p.get("length", 1.0)) {
    if (!(l > 0)) p.at("length").fail("length must be positive");
    if (!std::isfinite(g)) p.at("g").fail("g must be finite");
  }
  int nx() const { return 6; }
  int ndx() const { return 5; }
  int nu() const { return 3; }
  std::string default_manifold() const { return "[s2, {type: euclidean, dim: 3}]"; }
  std::vector<std::string> state_names() const { return {"nx", "ny", "nz", "vx", "vy", "vz"}; }
  std::vector<std::string> control_names() const { return {"ux", "uy", "uz"}; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xi) const {
    const T* n = x;
    const T* v = x + 3;
    galileo::s2::coordinates(n, v, xi);
    T a[3] = {u[0] / l, u[1] / l, (u[2] - g) / l};
    const T an = a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
    const T vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    for (int i = 0; i < 3; ++i) xi[2 + i] = a[i] - (an + vv) * n[i];
  }
  double g, l;
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_dynamics<SphericalPendulum>(
      "spherical_pendulum", GALILEO_VERSION,
      "direction on s2 and its rate, force per unit mass on the bob; parameters g (9.81), "
      "length (1)");
}
