#pragma once

#include <filesystem>

namespace galileo::app {

/// <prefix>/share/galileo beside <prefix>/bin/galileo: the build tree has the same layout
/// as an install, so this finds the bundled scripts and viewer files in both.
inline std::filesystem::path share_dir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path() / "share" /
         "galileo";
}

}  // namespace galileo::app
