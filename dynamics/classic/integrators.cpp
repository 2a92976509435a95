// Chains of integrators: q^(k) = u with q in R^dim. `integrator` has order k (default 1),
// `double_integrator` order 2. State: [q, q', ..., q^(k-1)], control: u (dim).
#include <galileo/plugin/plugin.hpp>

#include "galileo/core/error.hpp"

namespace {

struct Integrator {
  Integrator(const galileo::Config& p, int default_order)
      : order(p.get("order", default_order)), dim(p.get("dim", 1)) {
    if (order < 1) p.at("order").fail("order must be at least 1");
    if (dim < 1) p.at("dim").fail("dim must be at least 1");
  }
  int nx() const { return order * dim; }
  int nu() const { return dim; }
  std::vector<std::string> state_names() const {
    static const char* const kNames[] = {"q", "v", "a", "j"};
    std::vector<std::string> out;
    for (int k = 0; k < order; ++k)
      for (int i = 0; i < dim; ++i) {
        std::string base = k < 4 ? kNames[k] : "d" + std::to_string(k) + "q";
        out.push_back(dim == 1 ? base : base + std::to_string(i));
      }
    return out;
  }
  std::vector<std::string> control_names() const {
    std::vector<std::string> out;
    for (int i = 0; i < dim; ++i) out.push_back(dim == 1 ? "u" : "u" + std::to_string(i));
    return out;
  }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    const int n = order * dim;
    for (int i = 0; i + dim < n; ++i) xdot[i] = x[i + dim];
    for (int i = 0; i < dim; ++i) xdot[n - dim + i] = u[i];
  }
  int order;
  int dim;
};

struct SingleIntegrator : Integrator {
  explicit SingleIntegrator(const galileo::Config& p) : Integrator(p, 1) {}
};

struct DoubleIntegrator : Integrator {
  explicit DoubleIntegrator(const galileo::Config& p) : Integrator(p, 2) {}
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_dynamics<SingleIntegrator>("integrator", GALILEO_VERSION,
                                           "q^(order) = u; parameters order (1), dim (1)");
  registrar.add_dynamics<DoubleIntegrator>("double_integrator", GALILEO_VERSION,
                                           "q'' = u; parameters dim (1), order (2)");
}
