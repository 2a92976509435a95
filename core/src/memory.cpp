#include "galileo/core/memory.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "galileo/core/error.hpp"

namespace galileo {
namespace {

// A cgroup's limit file holds a byte count, or "max" (v2) or a huge number (v1) for none.
double cgroup_limit(const char* path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text)) return INFINITY;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  return errno == 0 && end != text.c_str() && *end == '\0' && v > 0 ? v : INFINITY;
}

}  // namespace

double memory_limit_bytes() {
  if (const char* env = std::getenv("GALILEO_MEMORY_LIMIT_GB"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const double gb = std::strtod(env, &end);
    if (end == env || *end != '\0' || !(gb > 0) || !std::isfinite(gb))
      throw Error(std::string("GALILEO_MEMORY_LIMIT_GB must be a positive number of GB, got '") +
                  env + "'");
    return gb * 1e9;
  }
  // Read once: every problem load asks, and an MPC loads one each cycle.
  static const double machine = [] {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    double limit = pages > 0 && page > 0 ? static_cast<double>(pages) * page : INFINITY;
    limit = std::fmin(limit, cgroup_limit("/sys/fs/cgroup/memory.max"));
    return std::fmin(limit, cgroup_limit("/sys/fs/cgroup/memory/memory.limit_in_bytes"));
  }();
  return machine;
}

std::string format_bytes(double bytes) {
  char buf[32];
  if (bytes >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3g GB", bytes / 1e9);
  else if (bytes >= 1e6)
    std::snprintf(buf, sizeof buf, "%.3g MB", bytes / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.3g kB", bytes / 1e3);
  return buf;
}

}  // namespace galileo
