# galileo_library(<name> INCLUDE <dir> SOURCES <files...> [PUBLIC <targets...>] [PRIVATE <targets...>])
#
# One of Galileo's installed libraries: the shared library galileo_<name>, exported as
# galileo::<name>, its public headers under <dir>/galileo/ (installed beside core's), C++17
# for its users too.
function(galileo_library name)
  cmake_parse_arguments(ARG "" "INCLUDE" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target galileo_${name})
  add_library(${target} SHARED ${ARG_SOURCES})
  add_library(galileo::${name} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${ARG_INCLUDE}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} VERSION ${PROJECT_VERSION})
  galileo_warnings(${target})
  install(TARGETS ${target} EXPORT galileoTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${ARG_INCLUDE}/galileo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
