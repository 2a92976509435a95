// Hypersensitive problem (Rao and Mease 2000): x' = -x^3 + u.
#include <galileo/plugin/plugin.hpp>

namespace {

struct Hypersensitive {
  explicit Hypersensitive(const galileo::Config&) {}
  int nx() const { return 1; }
  int nu() const { return 1; }
  std::vector<std::string> state_names() const { return {"x"}; }
  std::vector<std::string> control_names() const { return {"u"}; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    xdot[0] = -x[0] * x[0] * x[0] + u[0];
  }
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_dynamics<Hypersensitive>("hypersensitive", GALILEO_VERSION,
                                         "x' = -x^3 + u (Rao and Mease's hypersensitive problem)");
}
