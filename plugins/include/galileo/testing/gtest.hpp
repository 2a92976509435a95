#pragma once

// galileo::testing's checks as GoogleTest assertions, for a plugin's own test suite (link
// galileo::testing and GTest):
//
//   TEST(MyManifold, Conforms) {
//     galileo::testing::ExpectPasses(galileo::testing::check_manifold(MyManifold{}));
//   }

#include <gtest/gtest.h>

#include "galileo/testing/checks.hpp"

namespace galileo::testing {

/// A test failure for every failed check of the report, with its worst error and where.
inline void ExpectPasses(const CheckReport& report) {
  for (const Check& c : report.checks)
    if (!c.passed)
      ADD_FAILURE() << report.subject << ": " << c.name << ": worst error " << c.worst << " ("
                    << c.samples << " samples), at " << c.detail;
}

}  // namespace galileo::testing
