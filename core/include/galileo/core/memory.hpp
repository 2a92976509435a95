#pragma once

// The memory Galileo lets itself estimate it will use: problems and buffers whose estimated
// size exceeds it are refused before anything is allocated (docs/errors.md, "Budgets").

#include <string>

#include "galileo/core/export.hpp"

namespace galileo {

/// Bytes this process may use: the machine's physical memory, or less under a cgroup limit
/// (a container, a Slurm job); GALILEO_MEMORY_LIMIT_GB (a positive number) replaces it.
/// Throws Error for a malformed GALILEO_MEMORY_LIMIT_GB.
GALILEO_API double memory_limit_bytes();

/// "1.5 GB", "340 MB", "12 kB": for messages.
GALILEO_API std::string format_bytes(double bytes);

}  // namespace galileo
