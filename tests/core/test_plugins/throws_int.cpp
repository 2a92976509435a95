// A plugin whose registration throws something that is not a std::exception: the host must
// refuse it with a reason and go on, not terminate.
#include <galileo/plugin/plugin.hpp>

GALILEO_PLUGIN(registrar) {
  (void)registrar;
  throw 42;
}
