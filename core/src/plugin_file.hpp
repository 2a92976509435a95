#pragma once

// What a plugin file says about itself before any of its code runs: the host reads the ELF
// headers and the dynamic symbol table itself, so a truncated file (which dlopen would map
// past its end, SIGBUS), a library for another machine, a library that is not a plugin or a
// plugin of another ABI is refused without being loaded (dlopen runs its initializers).

#include <optional>
#include <string>

namespace galileo::detail {

struct PluginFileCheck {
  /// Empty when the file may be loaded; otherwise why not, in words (no file name).
  std::string refusal;
  /// The value of galileo_plugin_abi_version read from the file, when it could be read
  /// without loading it (a file without section headers leaves it to dlopen).
  std::optional<int> abi_version;
};

/// Checks `path` as a plugin for this process's machine: an ELF shared object whose
/// segments lie within the file and which exports galileo_plugin_abi_version and
/// galileo_register_plugins.
PluginFileCheck check_plugin_file(const std::string& path);

}  // namespace galileo::detail
