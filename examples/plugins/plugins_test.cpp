// The example plugins' own GoogleTest suite, on galileo::testing: the checks that galileo
// check-plugin prints, as assertions. Built when GoogleTest is found; `ctest` runs it.
#include <galileo/core/config.hpp>
#include <galileo/core/plugin_host.hpp>
#include <galileo/testing/gtest.hpp>

namespace {

using galileo::Config;
using galileo::ManifoldContext;
using galileo::testing::check_dynamics;
using galileo::testing::check_manifold;
using galileo::testing::ExpectPasses;

class ExamplePlugins : public ::testing::Test {
 protected:
  void SetUp() override {
    host_.load_library(CIRCLE_PLUGIN);
    host_.load_library(PENDULUM_PLUGIN);
  }
  galileo::PluginHost host_;
};

TEST_F(ExamplePlugins, CirclePassesTheManifoldChecks) {
  galileo::testing::CheckOptions options;
  options.radius = 3.0;                             // up to almost half a turn either way
  options.special_steps = {{3.14159}, {-3.14159}};  // where Log switches sign
  ExpectPasses(check_manifold(*host_.make_manifold("circle", Config::map()), options));
}

TEST_F(ExamplePlugins, PendulumsPassTheDynamicsChecks) {
  for (const char* name : {"pendulum", "circle_pendulum"}) {
    const auto dyn = host_.make_dynamics(name, Config::from_yaml_string("{length: 0.5}"));
    const auto man = host_.make_manifold(Config::from_yaml_string(dyn->default_manifold()),
                                         ManifoldContext{dyn->nx(), dyn->ndx()});
    ExpectPasses(check_dynamics(*dyn, *man));
  }
}

}  // namespace
