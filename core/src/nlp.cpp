#include "galileo/core/nlp.hpp"

#include <atomic>

namespace galileo {

std::uint64_t Nlp::new_structure_id() {
  static std::atomic<std::uint64_t> last{0};
  return ++last;
}

}  // namespace galileo
