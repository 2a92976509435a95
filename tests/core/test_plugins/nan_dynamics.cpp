// x' = u, but NaN once x exceeds a threshold; and x' = u + |x - at| written as a square root,
// finite there but with a non-finite derivative (0.5 / 0 times 0). They exercise the
// transcription's report of where a model went non-finite. branch_above switches on the
// value of x between x' = 1.5 u and another expression: 0.5 u + u (other operations, the
// same sparsity) or u x (x' then depends on x, and u on x in second derivatives).
#include <galileo/plugin/plugin.hpp>

#include <cmath>
#include <limits>
#include <galileo/core/constants.hpp>

namespace {

struct NanAbove {
  explicit NanAbove(const galileo::Config& p) : threshold(p.get("threshold", 0.5)) {}
  int nx() const { return 1; }
  int nu() const { return 1; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    xdot[0] = x[0] > threshold ? T(galileo::kNaN) : u[0];
  }
  double threshold;
};

struct KinkAt {
  explicit KinkAt(const galileo::Config& p) : at(p.get("at", 0.25)) {}
  int nx() const { return 1; }
  int nu() const { return 1; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    using std::sqrt;
    const T d = x[0] - T(at);
    xdot[0] = u[0] + sqrt(d * d);
  }
  double at;
};

struct BranchAbove {
  explicit BranchAbove(const galileo::Config& p)
      : threshold(p.get("threshold", 5.0)), same(p.get("same_sparsity", false)) {}
  int nx() const { return 1; }
  int nu() const { return 1; }
  template <class T>
  void operator()(double, const T* x, const T* u, T* xdot) const {
    if (!(x[0] > threshold))
      xdot[0] = 1.5 * u[0];
    else
      xdot[0] = same ? 0.5 * u[0] + u[0] : u[0] * x[0];
  }
  double threshold;
  bool same;
};

}  // namespace

GALILEO_PLUGIN(registrar) {
  registrar.add_dynamics<BranchAbove>("branch_above", "0.0.1", "test: a branch on a value");
  registrar.add_dynamics<NanAbove>("nan_above", "0.0.1", "test: NaN above a threshold");
  registrar.add_dynamics<KinkAt>("kink_at", "0.0.1",
                                 "test: a non-finite derivative at a finite value");
}
