#pragma once

// Constants every part of Galileo shares: an absent bound is kInfinity, an unset or
// undefined value is kNaN.

#include <limits>

namespace galileo {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace galileo
