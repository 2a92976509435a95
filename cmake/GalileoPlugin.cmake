# galileo_add_plugin(<target> SOURCES <files...> [LINK <targets...>])
#
# Builds a runtime-loaded Galileo plugin (a MODULE library) against galileo::plugin_sdk.
# Used in-tree and, after find_package(galileo), by out-of-tree plugins. In-tree plugins
# land in the build's plugin folder; out-of-tree ones in the caller's binary folder.
function(galileo_add_plugin target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET galileo::plugin_sdk)
    target_link_libraries(${target} PRIVATE galileo::plugin_sdk ${ARG_LINK})
  else()
    target_link_libraries(${target} PRIVATE galileo_plugin_sdk ${ARG_LINK})
  endif()
  # A symbol the plugin uses but nobody defines is a link error here, not a dlopen failure
  # when a user loads the plugin.
  # -Bsymbolic: the plugin's calls into code it carries (its static libraries, the template
  # instances it compiled, e.g. Eigen's kernels for its own instruction set) bind to its own
  # copies, never to a same-named symbol an application or library loaded earlier exports:
  # such a copy, built for another CPU, changed ocp_sqp's iterates.
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_options(${target} PRIVATE -Wl,--no-undefined -Wl,-Bsymbolic)
  endif()
  # Only the plugin's manifest symbols are exported: no clashes between plugins.
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED GALILEO_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY ${GALILEO_PLUGIN_OUTPUT_DIR}
      INSTALL_RPATH "$ORIGIN/../..")
    install(TARGETS ${target} LIBRARY DESTINATION ${GALILEO_PLUGIN_INSTALL_DIR})
    set_property(GLOBAL APPEND PROPERTY GALILEO_IN_TREE_PLUGINS ${target})
  endif()
endfunction()
