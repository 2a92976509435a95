// libFuzzer target: a `galileo mpc` scenario's text through Config::from_yaml_string,
// read_scenario and the unknown-key check, as `galileo mpc` reads it before it builds the
// simulation (which is not built here: MuJoCo and the MPC take far too long per input).
// galileo::Error is the expected answer to bad input; anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "galileo/core/config.hpp"
#include "galileo/core/error.hpp"
#include "galileo/sim/scenario_file.hpp"

namespace {

// As if the input were a file among the example scenarios.
const char* const kName = GALILEO_SOURCE_DIR "/examples/scenarios/fuzz.yaml";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return -1;  // scenarios are short; -1: not kept
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const galileo::Config root = galileo::Config::from_yaml_string(text, kName);
    galileo::sim::read_scenario(kName, root);
    // The MPC reads the planner's keys when it writes its first problem; not here.
    if (root.is_map())
      if (const galileo::Config* p = root.find("planner")) p->mark_used();
    root.check_all_used();
  } catch (const galileo::Error&) {
    // The expected outcome for bad input.
  }
  return 0;
}
