// A library that claims another plugin ABI version: the host must refuse it before calling
// anything in it, and before loading it (its initializer aborts).
#include <boost/config.hpp>
#include <boost/dll/alias.hpp>
#include <cstdlib>

[[maybe_unused]] static const bool kLoaded = (std::abort(), true);

extern "C" BOOST_SYMBOL_EXPORT const int galileo_plugin_abi_version;
extern "C" const int galileo_plugin_abi_version = 999;

static void galileo_register_plugins_impl(void*) { __builtin_trap(); }
BOOST_DLL_ALIAS(galileo_register_plugins_impl, galileo_register_plugins)
