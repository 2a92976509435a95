// `galileo batch` without MPI: one process solves the cases one after another.
#include "batch_command.hpp"

namespace galileo::app {

int batch_rank() { return 0; }
int batch_size() { return 1; }
void abort_batch(int) {}

bool run_cases(const std::vector<std::size_t>& todo, const CaseHooks& hooks,
               const std::atomic<bool>* interrupt) {
  return run_cases_here(todo, hooks, interrupt);
}

}  // namespace galileo::app
