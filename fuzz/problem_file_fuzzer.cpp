// libFuzzer target: a problem file's text through Config::from_yaml_string and load_problem,
// which makes the plugins and validates the problem but solves nothing. galileo::Error is
// the expected answer to bad input; anything else (a crash, a sanitizer report, another
// exception type escaping, an abort) is a bug.
#include <stdlib.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"
#include "galileo/core/plugin_host.hpp"
#include "galileo/core/problem_file.hpp"

namespace {

// As if the input were a file among the examples, so that their relative model paths
// (../models/go1/go1.xml) resolve.
const char* const kExamples = GALILEO_SOURCE_DIR "/examples";
const char* const kName = GALILEO_SOURCE_DIR "/examples/fuzz.yaml";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Problem files are short; long inputs only slow the search down (-1: not kept).
  if (size > 4096) return -1;
  // Problems estimated above half a gigabyte are refused before they are built, well inside
  // libFuzzer's -rss_limit_mb (scripts/fuzz: 2048).
  static const bool budget = ::setenv("GALILEO_MEMORY_LIMIT_GB", "0.5", 0) == 0;
  (void)budget;
  // One host for all inputs, as loading and scanning the plugins takes far longer than a file.
  static galileo::PluginHost host;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const galileo::Config root = galileo::Config::from_yaml_string(text, kName);
    // Libraries an input names would be loaded into this process and the host's search path
    // changed for all later inputs: those keys are not fuzzed.
    if (root.is_map() && (root.has("plugins") || root.has("plugin_paths"))) return -1;
    galileo::load_problem(root, host, kExamples);
  } catch (const galileo::Error&) {
    // The expected outcome for bad input.
  }
  return 0;
}
