#pragma once

// What a Galileo plugin includes. A plugin is a shared library built with
// galileo_add_plugin() (CMake) whose one registration function lists what it provides:
//
//   #include <galileo/plugin/plugin.hpp>
//
//   GALILEO_PLUGIN(registrar) {
//     registrar.add_dynamics<MyModel>("my_model", "1.0.0", "what it models");
//   }
//
// The macro also exports the plugin ABI version this library was built against, which the
// host checks before calling anything else (docs/writing-plugins.md).

#include <boost/config.hpp>
#include <boost/dll/alias.hpp>

#include "galileo/core/dynamics.hpp"
#include "galileo/core/manifold.hpp"
#include "galileo/core/plugin_registry.hpp"
#include "galileo/core/terms.hpp"
#include "galileo/core/version.hpp"

#define GALILEO_PLUGIN(registrar_name)                                                   \
  extern "C" BOOST_SYMBOL_EXPORT const int galileo_plugin_abi_version;                   \
  extern "C" const int galileo_plugin_abi_version = GALILEO_PLUGIN_ABI_VERSION;          \
  static void galileo_register_plugins_impl(::galileo::PluginRegistrar& registrar_name); \
  BOOST_DLL_ALIAS(galileo_register_plugins_impl, galileo_register_plugins)               \
  static void galileo_register_plugins_impl(::galileo::PluginRegistrar& registrar_name)
