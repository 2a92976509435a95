// The plugin host: discovery, refusal with reasons, and the lifetime of plugin objects.
#include "galileo/core/plugin_host.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/testing.hpp"

namespace galileo {
namespace {

const std::string kTestPlugins = GALILEO_TEST_PLUGIN_DIR;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(PluginHost, FindsTheInstalledPluginsAndTheBuiltIns) {
  PluginHost host;
  const auto plugins = host.list();
  auto has = [&](const std::string& kind, const std::string& name) {
    for (const auto& p : plugins)
      if (p.kind == kind && p.name == name) return true;
    return false;
  };
  EXPECT_TRUE(has("manifold", "euclidean"));
  EXPECT_TRUE(has("dynamics", "brachistochrone"));
  EXPECT_TRUE(has("dynamics", "double_integrator"));
  EXPECT_TRUE(has("dynamics", "bryson_denham"));
  EXPECT_TRUE(has("dynamics", "van_der_pol"));
  EXPECT_TRUE(has("backend", "ipopt"));
  EXPECT_TRUE(has("running_cost", "quadratic"));
  for (const auto& p : plugins) EXPECT_FALSE(p.version.empty()) << p.name;
}

TEST(PluginHost, UnknownNameListsWhatIsAvailable) {
  PluginHost host;
  try {
    host.make_dynamics("brachistochron", Config::map());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "unknown dynamics 'brachistochron'")) << e.what();
    EXPECT_TRUE(contains(e.what(), "did you mean 'brachistochrone'")) << e.what();
    EXPECT_TRUE(contains(e.what(), "van_der_pol")) << e.what();
  }
}

TEST(PluginHost, UnknownParameterIsAnError) {
  PluginHost host;
  const Config params = Config::from_yaml_string("{type: brachistochrone, gg: 9.8}", "p.yaml");
  params.find("type");
  try {
    host.make_dynamics("brachistochrone", params);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "unknown key 'gg'")) << e.what();
    EXPECT_TRUE(contains(e.what(), "did you mean 'g'")) << e.what();
    EXPECT_TRUE(contains(e.what(), "p.yaml:1:")) << e.what();
  }
}

TEST(PluginHost, RefusesAnotherAbiVersionWithAReason) {
  PluginHost host;
  try {
    host.load_library(kTestPlugins + "/test_wrong_abi.so");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "plugin ABI version 999")) << e.what();
    EXPECT_TRUE(contains(e.what(), "rebuild")) << e.what();
  }
}

TEST(PluginHost, RefusesALibraryThatIsNotAPlugin) {
  PluginHost host;
  EXPECT_THROW(host.load_library(kTestPlugins + "/test_not_a_plugin.so"), Error);
  EXPECT_THROW(host.load_library(testing::SourcePath("README.md")), Error);
  EXPECT_THROW(host.load_library(kTestPlugins + "/does_not_exist.so"), Error);
}

TEST(PluginHost, ScanReportsRefusedFilesButKeepsTheGoodOnes) {
  PluginHost host;
  host.prepend_search_path(kTestPlugins);
  EXPECT_TRUE(host.has(PluginKind::kDynamics, "nan_above"));
  const auto problems = host.problems();
  bool abi = false, not_plugin = false;
  for (const auto& p : problems) {
    abi = abi || contains(p, "test_wrong_abi.so");
    not_plugin = not_plugin || contains(p, "test_not_a_plugin.so");
  }
  EXPECT_TRUE(abi);
  EXPECT_TRUE(not_plugin);
}

TEST(PluginHost, ObjectsOutliveTheHostThatMadeThem) {
  std::shared_ptr<Dynamics> dyn;
  {
    PluginHost host;
    dyn = host.make_dynamics("van_der_pol", Config::map());
  }
  // The library stays mapped while the object lives: calling into it is safe.
  const double x[2] = {1.0, 2.0}, u[1] = {0.5};
  double xi[2];
  dyn->evaluate(0.0, x, u, xi, nullptr);
  EXPECT_DOUBLE_EQ(xi[0], 2.0);
  EXPECT_DOUBLE_EQ(xi[1], -1.0 + 0.5);
}

TEST(PluginHost, GalileoPluginPathIsSearched) {
  ::setenv("GALILEO_PLUGIN_PATH", kTestPlugins.c_str(), 1);
  PluginHost host;
  ::unsetenv("GALILEO_PLUGIN_PATH");
  EXPECT_TRUE(host.has(PluginKind::kDynamics, "nan_above"));
}

TEST(PluginHost, PluginPathsAreSearchedInTheirOrderBeforeTheEnvironment) {
  ::setenv("GALILEO_PLUGIN_PATH", kTestPlugins.c_str(), 1);
  PluginHost host;
  ::unsetenv("GALILEO_PLUGIN_PATH");
  testing::LoadProblem("plugin_paths: [first, second]\nphases:\n  - dynamics: brachistochrone\n",
                       host);
  const std::vector<std::string> path = host.search_path();
  ASSERT_EQ(path.size(), 4u);
  EXPECT_EQ(path[0], testing::SourcePath("tests/first"));
  EXPECT_EQ(path[1], testing::SourcePath("tests/second"));
  EXPECT_EQ(path[2], kTestPlugins);
  EXPECT_EQ(path[3], PluginHost::default_plugin_dir());
}

TEST(PluginHost, NonFiniteDynamicsAreReportedWithTheirPlace) {
  PluginHost host;
  host.prepend_search_path(kTestPlugins);
  const SolveResult r = testing::SolveYaml(testing::kNanRampPhases, host);
  EXPECT_FALSE(r.summary.converged());
  EXPECT_EQ(r.summary.status, SolverStatus::kEvaluationError) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "phase 'ramp'")) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "segment")) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "collocation point")) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "nan_above")) << r.summary.message;
}

// Every collocation point of the guess sits on the kink: the values are finite, the first
// derivative is not, and the message names the dynamics' row, not only the point.
TEST(PluginHost, ANonFiniteDerivativeAtAFiniteValueIsReportedWithItsPlace) {
  PluginHost host;
  host.prepend_search_path(kTestPlugins);
  const SolveResult r = testing::SolveYaml(R"(
phases:
  - name: kinked
    dynamics: {type: kink_at, at: 0.25}
    segments: 2
    degree: 3
    duration: 1.0
    initial_state: [0.25]
    final_state: [0.25]
    running_cost: {type: quadratic, control_weights: [1]}
)",
                                           host);
  EXPECT_EQ(r.summary.status, SolverStatus::kEvaluationError) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "non-finite derivative")) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "phase 'kinked'")) << r.summary.message;
  EXPECT_TRUE(contains(r.summary.message, "dynamics 'kink_at' (state rate 0)"))
      << r.summary.message;
}

}  // namespace
}  // namespace galileo
