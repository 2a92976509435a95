# galileo_library(<name> INCLUDE <dir> SOURCES <files...> [PUBLIC <targets...>] [PRIVATE <targets...>]
#                 [NATIVE])
#
# One of Galileo's installed libraries: the shared library galileo_<name>, exported as
# galileo::<name>, its public headers under <dir>/galileo/ (installed beside core's), C++17
# for its users too.
#
# NATIVE: built for the building machine's instruction set (GALILEO_ARCH_FLAGS), its users
# not (galileo::core makes the two one Eigen ABI). It exports only galileo::<name>'s symbols:
# the template instances it compiled (Eigen's kernels for its vector width) neither replace
# an application's portable ones nor are replaced by them.
function(galileo_library name)
  cmake_parse_arguments(ARG "NATIVE" "INCLUDE" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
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
  if(ARG_NATIVE)
    galileo_native(${target})
    if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
      set(map ${CMAKE_CURRENT_BINARY_DIR}/${target}.map)
      set(ns "galileo::${name}::*")
      file(WRITE ${map} "{\n  global: extern \"C++\" {\n    ${ns};\n    \"typeinfo for ${ns}\";\n"
                        "    \"typeinfo name for ${ns}\";\n    \"vtable for ${ns}\";\n  };\n  local: *;\n};\n")
      target_link_options(${target} PRIVATE -Wl,--version-script=${map})
      set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${map})
    endif()
  endif()
  install(TARGETS ${target} EXPORT galileoTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${ARG_INCLUDE}/galileo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# galileo_native(<target>): <target>'s own sources built for the building machine's
# instruction set (GALILEO_ARCH_FLAGS, the root CMakeLists.txt).
function(galileo_native target)
  target_compile_options(${target} PRIVATE ${GALILEO_ARCH_FLAGS})
  # GCC 12 takes the deliberately undefined vector of _mm512_extractf64x4_pd
  # (_mm256_undefined_pd, in its avx512fintrin.h) for an uninitialized one, in every use of
  # Eigen's AVX-512 reductions: twenty false warnings a release build (maybe-uninitialized),
  # over two hundred in the sanitizer build (uninitialized).
  if(GALILEO_ARCH_FLAGS AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
endfunction()
