// galileo::testing (plugins/testing/): its checks find the faults of the deliberately broken
// test plugins (tests/core/test_plugins/broken.cpp), each in the check that names it and in
// no other, and pass their correct twin.
#include "galileo/testing/checks.hpp"

#include <gtest/gtest.h>

#include "galileo/core/config.hpp"
#include "testing/testing.hpp"

namespace galileo::testing {
namespace {

class Checks : public ::testing::Test {
 protected:
  void SetUp() override {
    host_.load_library(std::string(GALILEO_TEST_PLUGIN_DIR) + "/test_broken.so");
  }
  CheckReport manifold(const std::string& name) {
    return check_manifold(*host_.make_manifold(name, Config::map()));
  }
  // The names of the failed checks.
  static std::vector<std::string> failed(const CheckReport& r) {
    std::vector<std::string> out;
    for (const Check& c : r.checks)
      if (!c.passed) out.push_back(c.name);
    return out;
  }
  PluginHost host_;
};

TEST_F(Checks, PassACorrectManifoldThatIsNotAGroup) {
  const CheckReport r = manifold("warped_line");
  EXPECT_TRUE(r.passed()) << format_report(r);
  EXPECT_EQ(r.find("group law: x x^-1 = e, x (+) dx = x Exp(dx)"), nullptr) << "not a group";
  ASSERT_NE(r.find("tangent rate at the reference x (not at the identity)"), nullptr);
  EXPECT_EQ(r.find("tangent rate at the reference x (not at the identity)")->samples, 11);
}

TEST_F(Checks, FindATangentRateThatIgnoresTheReference) {
  const CheckReport r = manifold("blind_warped_line");
  EXPECT_EQ(failed(r),
            std::vector<std::string>{"tangent rate at the reference x (not at the identity)"})
      << format_report(r);
}

TEST_F(Checks, FindAWrongJacobian) {
  const CheckReport r = manifold("bad_jacobian_line");
  EXPECT_EQ(failed(r), std::vector<std::string>{"Jacobians of plus"}) << format_report(r);
  EXPECT_GT(r.find("Jacobians of plus")->worst, 0.1);
}

TEST_F(Checks, FindDualNumbersThatDisagreeWithTheDoubleEvaluation) {
  const auto dyn = host_.make_dynamics("half_derivative", Config::map());
  const auto man = host_.make_manifold(Config::from_yaml_string(dyn->default_manifold()),
                                       ManifoldContext{dyn->nx(), dyn->ndx()});
  const CheckReport r = check_dynamics(*dyn, *man);
  EXPECT_FALSE(r.passed());
  const Check* jac = r.find("Jacobian against differences");
  ASSERT_NE(jac, nullptr);
  EXPECT_FALSE(jac->passed);
  // d(x^2)/dx = 2x against the plugin's x: an error of one half, relative.
  EXPECT_NEAR(jac->worst, 0.5, 0.01);
}

TEST_F(Checks, PassEveryBundledManifoldAndDynamics) {
  for (const char* m : {"so3", "se3", "r3xso3", "s2"}) {
    const CheckReport r = manifold(m);
    EXPECT_TRUE(r.passed()) << format_report(r);
  }
  const auto dyn = host_.make_dynamics("free_flyer", Config::from_yaml_string("{mass: 2}"));
  const auto man = host_.make_manifold(Config::from_yaml_string(dyn->default_manifold()),
                                       ManifoldContext{dyn->nx(), dyn->ndx()});
  const CheckReport r = check_dynamics(*dyn, *man);
  EXPECT_TRUE(r.passed()) << format_report(r);
}

}  // namespace
}  // namespace galileo::testing
