#include "galileo/core/error.hpp"

#include <algorithm>

namespace galileo {

std::string SourceLocation::to_string() const {
  std::string out;
  if (!file.empty()) {
    out = file;
    if (line > 0) {
      out += ":" + std::to_string(line);
      if (column > 0) out += ":" + std::to_string(column);
    }
  }
  if (!path.empty()) out += (out.empty() ? "" : ": ") + path;
  return out;
}

Error::Error(const std::string& message) : std::runtime_error(message) {}

Error::Error(const SourceLocation& where, const std::string& message)
    : std::runtime_error(where.to_string().empty() ? message : where.to_string() + ": " + message) {
}

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int substitute = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, substitute});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string* best = nullptr;
  int best_distance = 0;
  for (const auto& c : candidates) {
    const int dist = edit_distance(word, c);
    if (best == nullptr || dist < best_distance) {
      best = &c;
      best_distance = dist;
    }
  }
  // Accept up to a third of the word mistyped (at least 2 edits): a hint, never noise.
  const int limit = std::max(2, static_cast<int>(word.size()) / 3);
  if (best == nullptr || best_distance > limit) return "";
  return " (did you mean '" + *best + "'?)";
}

}  // namespace galileo
