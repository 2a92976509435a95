#pragma once

// What the gait schedule's reader (gait_reader.cpp) and writer (gait.cpp) share.

#include <algorithm>
#include <vector>

#include "galileo/legged/gait.hpp"

namespace galileo::legged::detail {

inline std::vector<int> all_feet(int feet) {
  std::vector<int> all(feet);
  for (int i = 0; i < feet; ++i) all[i] = i;
  return all;
}

inline bool has_phases(const GaitRequest& r) {
  return (!r.gait.empty() && r.cycles > 0) || r.settle > 0 || r.finish > 0;
}

// The stance set the schedule starts in.
inline std::vector<int> first_stance(const GaitRequest& r, int feet) {
  return r.settle > 0 || r.gait.empty() ? all_feet(feet) : r.gait.front();
}

inline bool contains(const std::vector<int>& set, int i) {
  return std::find(set.begin(), set.end(), i) != set.end();
}

}  // namespace galileo::legged::detail
