# The plugin SDK: what a plugin author includes and links (the export macro, the ABI
# version and the registrar come with galileo::core).
add_library(galileo_plugin_sdk INTERFACE)
add_library(galileo::plugin_sdk ALIAS galileo_plugin_sdk)
set_target_properties(galileo_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)
target_include_directories(galileo_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(galileo_plugin_sdk INTERFACE galileo_core Boost::headers)
target_compile_features(galileo_plugin_sdk INTERFACE cxx_std_17)
install(TARGETS galileo_plugin_sdk EXPORT galileoTargets)
install(DIRECTORY include/galileo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# galileo::testing: the checks of galileo check-plugin, for plugin authors' own test suites
# (galileo/testing/checks.hpp; GoogleTest assertions in galileo/testing/gtest.hpp).
galileo_library(testing INCLUDE include
                SOURCES testing/manifold_checks.cpp testing/derivative_checks.cpp
                PUBLIC galileo_core Eigen3::Eigen)
