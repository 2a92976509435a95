// Every manifold plugin against the shared invariants; a new manifold joins with one line.
#include <gtest/gtest.h>

#include <cmath>

#include "testing/testing.hpp"

namespace galileo {
namespace {

struct ManifoldCase {
  std::string name;
  std::string spec;                          // YAML: a name, {type: ..., ...} or a list (a product)
  double radius;                             // sample tangent vectors within this norm
  std::vector<std::vector<double>> special;  // extra tangent steps: tiny, near pi, ...
  friend void PrintTo(const ManifoldCase& c, std::ostream* os) { *os << c.name; }
};

// Rotation vectors of norm pi - 1e-6 and 1e-9 (both Taylor and closed-form branches).
const std::vector<double> kNearPi = {0.0, (M_PI - 1e-6) * 0.6, (M_PI - 1e-6) * 0.8};
const std::vector<double> kTiny = {1e-9, -2e-9, 0.5e-9};
const std::vector<double> kAtBranch = {0.0, 0.0999999, 0.0};  // |theta|^2 ~ 0.01: the switch

std::vector<double> cat(std::initializer_list<std::vector<double>> parts) {
  std::vector<double> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

class ManifoldInvariants : public ::testing::TestWithParam<ManifoldCase> {};

TEST_P(ManifoldInvariants, Hold) {
  PluginHost host;
  const ManifoldCase& c = GetParam();
  const auto m = host.make_manifold(Config::from_yaml_string(c.spec), ManifoldContext{});
  testing::ExpectManifoldInvariants(*m, 20, c.radius, 1e-6, c.special);
}

const std::vector<double> kTranslation = {0.3, -1.2, 2.0};

INSTANTIATE_TEST_SUITE_P(
    Plugins, ManifoldInvariants,
    ::testing::Values(
        ManifoldCase{"euclidean1", "{type: euclidean, dim: 1}", 2.0, {}},
        ManifoldCase{"euclidean5", "{type: euclidean, dim: 5}", 10.0, {}},
        ManifoldCase{"so3", "so3", 3.0, {kNearPi, kTiny, kAtBranch}},
        ManifoldCase{"se3",
                     "se3",
                     3.0,
                     {cat({kTranslation, kNearPi}), cat({kTranslation, kTiny}),
                      cat({kTranslation, kAtBranch})}},
        ManifoldCase{
            "r3xso3", "r3xso3", 3.0, {cat({kTranslation, kNearPi}), cat({kTranslation, kTiny})}},
        ManifoldCase{
            "so3_x_r3", "[so3, {type: euclidean, dim: 3}]", 3.0, {cat({kNearPi, kTranslation})}},
        // Not a group: steps near a half turn, tiny, at the series switches of plus
        // (|v| = 0.1) and minus (sin theta = 0.01).
        ManifoldCase{"s2", "s2", 2.5, {{1.8, -2.2}, {1e-9, -2e-9}, {0.0999999, 0}, {0, 0.01}}},
        ManifoldCase{"s2_x_r3", "[s2, {type: euclidean, dim: 3}]", 2.5, {{2.0, 1.0, 1, 2, 3}}},
        ManifoldCase{"r6_x_se3_x_r12",
                     "[{type: euclidean, dim: 6}, se3, {type: euclidean, dim: 12}]",
                     2.5,
                     {}}),
    [](const auto& info) { return info.param.name; });

// The example manifold plugin (examples/plugins/circle.cpp), alone and in the product its
// example dynamics uses; steps near half a turn, where Log switches sign.
TEST(ExampleManifoldInvariants, Circle) {
  PluginHost host;
  host.load_library(std::string(GALILEO_EXAMPLE_PLUGIN_DIR) + "/circle.so");
  const auto circle = host.make_manifold(Config::from_yaml_string("circle"), ManifoldContext{});
  EXPECT_EQ(circle->nx(), 2);
  EXPECT_EQ(circle->ndx(), 1);
  testing::ExpectManifoldInvariants(*circle, 20, 3.0, 1e-6,
                                    {{M_PI - 1e-6}, {-(M_PI - 1e-6)}, {1e-9}});
  const auto product = host.make_manifold(
      Config::from_yaml_string("[circle, {type: euclidean, dim: 1}]"), ManifoldContext{});
  testing::ExpectManifoldInvariants(*product, 20, 3.0, 1e-6, {{M_PI - 1e-6, 2.0}});
}

}  // namespace
}  // namespace galileo
