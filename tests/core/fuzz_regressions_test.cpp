// The fuzz targets' code paths (fuzz/, docs/fuzzing.md) in the ordinary test suite: every
// seed of fuzz/corpus/ and every input a fuzzer once crashed on
// (tests/core/data/fuzz_regressions/) loads or throws galileo::Error, never anything else.
// A regression file's first line is "# expect: <part of the message>".
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"
#ifdef GALILEO_HAVE_SCENARIO
#include "galileo/sim/scenario_file.hpp"
#endif

namespace galileo {
namespace {

namespace fs = std::filesystem;

const std::string kSource = GALILEO_SOURCE_DIR;

// As in the fuzz targets: problems estimated above half a gigabyte are refused, whatever the
// machine (an 8e6-point problem must be refused here too).
const bool kBudget = ::setenv("GALILEO_MEMORY_LIMIT_GB", "0.5", 0) == 0;

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// What the fuzz targets do with an input. An exception that is not a galileo::Error escapes
// and fails the test, as it fails the fuzzer.
void load_as_problem(const std::string& text) {
  // One host for all inputs, as in the fuzz target.
  static PluginHost host;
  const Config root = Config::from_yaml_string(text, kSource + "/examples/fuzz.yaml");
  load_problem(root, host, kSource + "/examples");
}

#ifdef GALILEO_HAVE_SCENARIO
void load_as_scenario(const std::string& text) {
  const std::string name = kSource + "/examples/scenarios/fuzz.yaml";
  const Config root = Config::from_yaml_string(text, name);
  sim::read_scenario(name, root);
  if (root.is_map())
    if (const Config* p = root.find("planner")) p->mark_used();
  root.check_all_used();
}
#endif

// "" if it loaded, else the Error's message.
template <class Load>
std::string outcome(Load load, const std::string& text) {
  try {
    load(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The seeds: fuzz/corpus/<kind> and the bundled examples, which the fuzz script adds.
template <class Load>
void check_seeds(Load load, const std::string& kind, const std::string& examples) {
  std::vector<fs::path> seeds = files_in(kSource + "/fuzz/corpus/" + kind);
  ASSERT_FALSE(seeds.empty());
  std::vector<fs::path> bundled;
  for (const fs::path& p : files_in(kSource + "/" + examples))
    if (p.extension() == ".yaml") bundled.push_back(p);
  ASSERT_FALSE(bundled.empty());
  seeds.insert(seeds.end(), bundled.begin(), bundled.end());
  for (const fs::path& p : seeds) {
    SCOPED_TRACE(p.string());
    const std::string e = outcome(load, read(p));
    // The examples and good seeds load; the bad_ seeds are refused with a message.
    if (p.filename().string().rfind("bad_", 0) == 0)
      EXPECT_NE(e, "") << "loaded";
    else
      EXPECT_EQ(e, "");
  }
}

template <class Load>
void check_regressions(Load load, const std::string& kind) {
  for (const fs::path& p : files_in(kSource + "/tests/core/data/fuzz_regressions/" + kind)) {
    SCOPED_TRACE(p.string());
    const std::string text = read(p);
    const std::string tag = "# expect: ";
    ASSERT_EQ(text.rfind(tag, 0), 0u) << "the first line must be '" << tag << "...'";
    const std::string expected = text.substr(tag.size(), text.find('\n') - tag.size());
    const std::string e = outcome(load, text);
    EXPECT_NE(e.find(expected), std::string::npos) << "got: '" << e << "'";
  }
}

TEST(FuzzRegressions, ProblemSeedsLoadOrAreRefused) {
  check_seeds(load_as_problem, "problem", "examples");
}
TEST(FuzzRegressions, ProblemCrashesAreErrors) { check_regressions(load_as_problem, "problem"); }

#ifdef GALILEO_HAVE_SCENARIO
TEST(FuzzRegressions, ScenarioSeedsLoadOrAreRefused) {
  check_seeds(load_as_scenario, "scenario", "examples/scenarios");
}
TEST(FuzzRegressions, ScenarioCrashesAreErrors) { check_regressions(load_as_scenario, "scenario"); }
#endif

}  // namespace
}  // namespace galileo
