// Loading a problem: phases given one dynamics node (as a schedule writes them) share the
// objects made from it, and phases with specs of their own do not.
#include "galileo/core/problem_file.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include "galileo/core/error.hpp"
#include "galileo/core/transcription.hpp"
#include "testing/cli.hpp"
#include "testing/testing.hpp"

namespace galileo {
namespace {

// A tree as a schedule writes it: every phase given the same dynamics node.
Config phases_sharing(const Config& dynamics, int count) {
  Config root = Config::map(), phases = Config::sequence();
  for (int p = 0; p < count; ++p) {
    Config ph = Config::map();
    ph.set("name", "p" + std::to_string(p));
    ph.set("dynamics", dynamics);
    ph.set("duration", 0.5);
    if (p == 0) ph.set("initial_state", std::vector<double>{0.0, 0.0});
    phases.push_back(ph);
  }
  root.set("phases", phases);
  return root;
}

TEST(ProblemFile, PhasesOfOneDynamicsNodeShareItsObjects) {
  PluginHost host;
  const Config dynamics = Config::from_yaml_string("{type: double_integrator}", "dynamics.yaml");
  const ProblemFile pf = load_problem(phases_sharing(dynamics, 3), host, ".");
  const std::vector<Phase>& phases = pf.problem.phases;
  ASSERT_EQ(phases.size(), 3u);
  for (const Phase& ph : phases) {
    EXPECT_EQ(ph.dynamics.get(), phases.front().dynamics.get()) << ph.name;
    EXPECT_EQ(ph.manifold.get(), phases.front().manifold.get()) << ph.name;
    EXPECT_EQ(ph.dynamics_name, "double_integrator");
  }
  // Shared, they still transcribe and evaluate: each phase has its own data.
  LgrTranscription nlp(pf.problem);
  std::vector<double> x(nlp.num_variables()), g(nlp.num_constraints());
  nlp.initial_point(x.data());
  EXPECT_TRUE(nlp.constraints(x.data(), g.data())) << nlp.failure_message();
  // An unknown key in the shared spec is still reported, once, at its place.
  const Config typo =
      Config::from_yaml_string("{type: double_integrator, dimm: 2}", "dynamics.yaml");
  try {
    load_problem(phases_sharing(typo, 2), host, ".");
    ADD_FAILURE() << "the unknown key went unreported";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dimm"), std::string::npos) << e.what();
  }
}

// An MPC's next cycle (load_problem's reuse): a dynamics node of the same content from the
// same file shares the last load's objects; another value, or the same text in another file
// (whose relative paths would be its own), gets new ones.
TEST(ProblemFile, ALaterLoadSharesTheObjectsOfADynamicsNodeOfTheSameContent) {
  PluginHost host;
  auto dynamics = [](const std::string& mu, const std::string& file) {
    return Config::from_yaml_string("{type: van_der_pol, mu: " + mu + "}", file);
  };
  const ProblemFile first = load_problem(phases_sharing(dynamics("0.7", "d.yaml"), 2), host, ".");
  const ProblemFile again =
      load_problem(phases_sharing(dynamics("0.7", "d.yaml"), 3), host, ".", &first);
  for (const Phase& ph : again.problem.phases) {
    EXPECT_EQ(ph.dynamics.get(), first.problem.phases[0].dynamics.get()) << ph.name;
    EXPECT_EQ(ph.manifold.get(), first.problem.phases[0].manifold.get()) << ph.name;
  }
  const ProblemFile other =
      load_problem(phases_sharing(dynamics("0.8", "d.yaml"), 2), host, ".", &again);
  EXPECT_NE(other.problem.phases[0].dynamics.get(), first.problem.phases[0].dynamics.get());
  // Its own mu: the rate of the second state differs at the same point.
  const std::vector<double> x = {0.5, 1.0}, u = {0.0};
  std::vector<double> f7(2), f8(2);
  auto data7 = first.problem.phases[0].dynamics->create_data();
  auto data8 = other.problem.phases[0].dynamics->create_data();
  first.problem.phases[0].dynamics->evaluate(0.0, x.data(), u.data(), f7.data(), data7.get());
  other.problem.phases[0].dynamics->evaluate(0.0, x.data(), u.data(), f8.data(), data8.get());
  EXPECT_NE(f7[1], f8[1]);
  const ProblemFile elsewhere =
      load_problem(phases_sharing(dynamics("0.7", "e.yaml"), 2), host, ".", &first);
  EXPECT_NE(elsewhere.problem.phases[0].dynamics.get(), first.problem.phases[0].dynamics.get());
}

TEST(ProblemFile, PhasesWithSpecsOfTheirOwnGetObjectsOfTheirOwn) {
  PluginHost host;
  const ProblemFile pf = testing::LoadProblem(R"(
phases:
  - {name: a, dynamics: double_integrator, duration: 1, initial_state: [0, 0]}
  - {name: b, dynamics: double_integrator, duration: 1, final_state: [1, 0]}
)",
                                              host);
  ASSERT_EQ(pf.problem.phases.size(), 2u);
  EXPECT_NE(pf.problem.phases[0].dynamics.get(), pf.problem.phases[1].dynamics.get());
}

// solver.derivatives takes the three names; another is refused at its place with the
// nearest one, and the transcription a solve makes follows the choice.
TEST(ProblemFile, UnknownDerivativeStrategyIsLocated) {
  PluginHost host;
  const std::string text = R"(
solver: {derivatives: dense_forwad}
phases:
  - dynamics: {type: integrator}
    duration: 1.0
    initial_state: [0]
    final_state: [1]
    running_cost: {type: quadratic, control_weights: [1]}
)";
  try {
    testing::LoadProblem(text, host);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.yaml:2:"), std::string::npos) << what;
    EXPECT_NE(what.find("solver.derivatives"), std::string::npos) << what;
    EXPECT_NE(what.find("did you mean 'dense_forward'"), std::string::npos) << what;
  }
  const ProblemFile pf =
      testing::LoadProblem(testing::Replaced(text, "dense_forwad", "dense_forward"), host);
  EXPECT_EQ(pf.solver.derivatives, DerivativeStrategy::kDenseForward);
  auto backend = host.make_backend("ipopt", Config::map());
  const SolveResult r = solve_problem(pf.problem, *backend, pf.solver, 2);
  EXPECT_TRUE(r.summary.converged());
  EXPECT_EQ(r.derivatives, DerivativeStrategy::kDenseForward);
}

// Sets GALILEO_MEMORY_LIMIT_GB for one test: the budget then does not depend on the machine.
class MemoryLimit {
 public:
  explicit MemoryLimit(const char* gb) { ::setenv("GALILEO_MEMORY_LIMIT_GB", gb, 1); }
  ~MemoryLimit() { ::unsetenv("GALILEO_MEMORY_LIMIT_GB"); }
};

std::string load_error(const std::string& text, PluginHost& host) {
  try {
    testing::LoadProblem(text, host);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The start is the antipode of the reference on s2: refused at the start's key.
TEST(ProblemFile, AStateTheReferenceCannotReachIsLocated) {
  PluginHost host;
  const std::string text = R"(
phases:
  - dynamics: {type: spherical_pendulum}
    duration: 1.0
    reference: [0, 0, 1, 0, 0, 0]
    initial_state: [0, 0, -1, 0, 0, 0]
    running_cost: {type: quadratic, control_weights: [1, 1, 1]}
)";
  try {
    testing::LoadProblem(text, host);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.yaml:6:"), std::string::npos) << what;
    EXPECT_NE(what.find("initial_state is out of the reach of the phase's reference on s2"),
              std::string::npos)
        << what;
  }
  testing::LoadProblem(testing::Replaced(text, "[0, 0, 1, 0, 0, 0]", "[1, 0, 0, 0, 0, 0]"), host);
}

TEST(ProblemFile, AProblemLargerThanTheMemoryBudgetIsRefusedAtItsKeyBeforeItIsBuilt) {
  const MemoryLimit limit("16");
  PluginHost host;
  const std::string base = testing::ReadFile(testing::SourcePath("examples/brachistochrone.yaml"));
  // 8e6 collocation points: 24 GB and 100 s before the process was killed.
  std::string e = load_error(testing::Replaced(base, "segments: 4", "segments: 1000000"), host);
  EXPECT_NE(e.find("test.yaml:11:15: phases[0].segments: the problem would have 8000000 "
                   "collocation points"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("more than the 16 GB this process may use"), std::string::npos) << e;
  e = load_error(base + "output: {dense_samples: 100000000}\n", host);
  EXPECT_NE(e.find("output.dense_samples: the dense trajectory"), std::string::npos) << e;
  EXPECT_EQ(load_error(base, host), "");  // the example itself fits
}

TEST(ProblemFile, AMalformedMemoryLimitIsAnError) {
  const MemoryLimit limit("lots");
  PluginHost host;
  const std::string e =
      load_error(testing::ReadFile(testing::SourcePath("examples/brachistochrone.yaml")), host);
  EXPECT_NE(e.find("GALILEO_MEMORY_LIMIT_GB must be a positive number of GB, got 'lots'"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace galileo
