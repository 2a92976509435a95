#pragma once

/// Galileo's release.
#define GALILEO_VERSION "0.1.0"

/// Version of the binary interface between libgalileo_core and plugins: the layout of the
/// interfaces, the AD scalar types and the registrar. Bumped on any change to them; a plugin
/// built against another value is refused when loaded.
#define GALILEO_PLUGIN_ABI_VERSION 13
