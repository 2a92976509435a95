// Every dynamics plugin's AD Jacobian and Hessian against central finite differences of its
// double evaluation, at random states and controls. A new plugin joins with one line.
#include <gtest/gtest.h>

#include <random>

#include "testing/testing.hpp"

namespace galileo {
namespace {

struct DynamicsCase {
  std::string plugin;
  std::string params;    // YAML map
  double range;          // tangent states and controls sampled in [-range, range]
  std::string manifold;  // YAML spec; empty: the plugin's default
  friend void PrintTo(const DynamicsCase& c, std::ostream* os) {
    *os << c.plugin << " " << c.params;
  }
};

class DynamicsConformance : public ::testing::TestWithParam<DynamicsCase> {};

void ExpectConformance(PluginHost& host, const DynamicsCase& c) {
  const auto dyn = host.make_dynamics(c.plugin, Config::from_yaml_string(c.params));
  const std::string spec = c.manifold.empty() ? dyn->default_manifold() : c.manifold;
  const auto man =
      host.make_manifold(Config::from_yaml_string(spec), ManifoldContext{dyn->nx(), dyn->ndx()});
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> unif(-c.range, c.range);
  for (int sample = 0; sample < 10; ++sample) {
    // States on the manifold: e (+) r for a random tangent r.
    std::vector<double> e(dyn->nx()), r(dyn->ndx()), x(dyn->nx()), u(dyn->nu());
    man->identity(e.data());
    for (double& v : r) v = unif(rng);
    man->plus(e.data(), r.data(), x.data());
    for (double& v : u) v = unif(rng);
    testing::ExpectDynamicsDerivatives(*dyn, *man, x, u, 1e-6);
  }
}

TEST_P(DynamicsConformance, DerivativesMatchFiniteDifferences) {
  PluginHost host;
  ExpectConformance(host, GetParam());
}

// The example dynamics plugin (examples/plugins/pendulum.cpp); circle_pendulum's default
// manifold names the example manifold plugin, loaded alongside.
TEST(ExampleDynamicsConformance, Pendulums) {
  PluginHost host;
  host.load_library(std::string(GALILEO_EXAMPLE_PLUGIN_DIR) + "/pendulum.so");
  host.load_library(std::string(GALILEO_EXAMPLE_PLUGIN_DIR) + "/circle.so");
  ExpectConformance(host, DynamicsCase{"pendulum", "{g: 9.81, length: 0.5}", 3.0, ""});
  ExpectConformance(host, DynamicsCase{"circle_pendulum", "{g: 9.81, length: 0.5}", 3.0, ""});
}

INSTANTIATE_TEST_SUITE_P(
    Plugins, DynamicsConformance,
    ::testing::Values(
        DynamicsCase{"brachistochrone", "{g: 9.8}", 3.0, ""},
        DynamicsCase{"integrator", "{order: 3, dim: 2}", 2.0, ""},
        DynamicsCase{"double_integrator", "{dim: 2}", 2.0, ""},
        DynamicsCase{"bryson_denham", "{}", 2.0, ""},
        DynamicsCase{"van_der_pol", "{mu: 1.5}", 2.0, ""},
        DynamicsCase{"hypersensitive", "{}", 2.0, ""},
        DynamicsCase{"spherical_pendulum", "{length: 0.5}", 1.5, ""},
        DynamicsCase{"rigid_body_attitude", "{inertia: [1, 2, 3]}", 1.5, ""},
        DynamicsCase{"free_flyer", "{mass: 2, inertia: [1, 2, 3]}", 1.5, ""},
        DynamicsCase{"free_flyer", "{mass: 2, inertia: [1, 2, 3]}", 1.5,
                     "[r3xso3, {type: euclidean, dim: 6}]"},
        DynamicsCase{"centroidal",
                     "{model: " + testing::SourcePath("models/go1/go1.xml") +
                         ", feet: [{site: FR_foot, radius: 0.023}, {site: FL_foot, radius: 0.023},"
                         " {site: RR_foot, radius: 0.023}, {site: RL_foot, radius: 0.023}]}",
                     1.0, ""},
        DynamicsCase{"centroidal",
                     "{model: " + testing::SourcePath("models/humanoid/humanoid.xml") +
                         ", base: se3, feet: [{site: l_sole, type: flat, half_length: 0.13,"
                         " half_width: 0.064}, {site: r_sole, type: flat, half_length: 0.13,"
                         " half_width: 0.064}]}",
                     1.0, ""},
        DynamicsCase{"single_rigid_body",
                     "{model: " + testing::SourcePath("models/go1/go1.xml") +
                         ", feet: [FR_foot, FL_foot, RR_foot, RL_foot]}",
                     1.0, ""},
        DynamicsCase{"single_rigid_body",
                     "{model: " + testing::SourcePath("models/humanoid/humanoid.xml") +
                         ", base: se3, feet: [{site: l_sole, type: flat, half_length: 0.13,"
                         " half_width: 0.064}, {site: r_sole, type: flat, half_length: 0.13,"
                         " half_width: 0.064}]}",
                     1.0, ""}),
    [](const auto& info) {
      return info.param.plugin + (info.param.manifold.empty() ? "" : "_r3xso3") + "_" +
             std::to_string(info.index);
    });

}  // namespace
}  // namespace galileo
