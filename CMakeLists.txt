cmake_minimum_required(VERSION 3.18)
project(galileo VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "LGR pseudospectral trajectory optimization on manifolds")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GALILEO_BUILD_TESTS "Build the test suite" ON)
# scripts/sanitize builds with this on, in a build folder of its own.
option(GALILEO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(GALILEO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# scripts/fuzz builds with this on, with clang, in a build folder of its own: the libFuzzer
# targets of fuzz/, all code instrumented for coverage and under ASan and UBSan.
option(GALILEO_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(GALILEO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GALILEO_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # clang links the sanitizer runtime into executables only: the plugins find its symbols in
  # the fuzz executable when loaded, so their link's --no-undefined cannot hold. This flag
  # comes after it on CMake's link line for shared libraries and modules, and wins.
  string(APPEND CMAKE_SHARED_LIBRARY_CREATE_CXX_FLAGS " -Wl,-z,undefs")
endif()
# The building machine's instruction set (AVX2, AVX-512 where it has them) for the dense
# kernels of the ocp_sqp backend, its Riccati recursion and condensing (the targets that set
# GALILEO_ARCH_FLAGS: backends/CMakeLists.txt; docs/backends.md has the measurements). Off
# for binaries that must run on other x86-64 machines.
option(GALILEO_NATIVE_ARCH "Build ocp_sqp's kernels for the building machine's CPU (-march=native)" ON)
set(GALILEO_ARCH_FLAGS "")
if(GALILEO_NATIVE_ARCH)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native GALILEO_HAS_MARCH_NATIVE)
  if(GALILEO_HAS_MARCH_NATIVE)
    set(GALILEO_ARCH_FLAGS -march=native)
  else()
    message(STATUS "the compiler does not take -march=native: ocp_sqp is built for its default CPU")
  endif()
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(GNUInstallDirs)
# Build tree mirrors the install tree, so the plugin host finds plugins relative to
# libgalileo_core in both: <prefix>/lib/galileo/plugins.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(GALILEO_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/galileo/plugins)
set(GALILEO_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/galileo/plugins)
set(GALILEO_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/galileo)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

include(cmake/GalileoPlugin.cmake)
include(cmake/GalileoMujoco.cmake)
include(cmake/GalileoWarnings.cmake)
include(cmake/GalileoLibrary.cmake)

add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(manifolds)
add_subdirectory(dynamics)
add_subdirectory(backends)
add_subdirectory(apps)
# The Python package (python/, docs/python.md), where pybind11 and an interpreter with NumPy
# are found: scripts/setup installs Debian's and names their interpreter (Python3_EXECUTABLE).
option(GALILEO_PYTHON "Build the Python package galileo" ON)
set(GALILEO_HAVE_PYTHON OFF)
# Not under the sanitizers: an instrumented extension does not load into an interpreter
# that is not.
if(GALILEO_PYTHON AND (GALILEO_SANITIZE OR GALILEO_FUZZ))
  message(STATUS "Python package not built: a sanitizer or fuzz build")
elseif(GALILEO_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
  if(Python3_FOUND AND Python3_NumPy_FOUND)
    find_package(pybind11 2.6 CONFIG)
  endif()
  if(pybind11_FOUND)
    set(GALILEO_HAVE_PYTHON ON)
    add_subdirectory(python)
  else()
    message(STATUS "Python package not built: needs pybind11 and Python 3 with NumPy (pybind11-dev, python3-numpy)")
  endif()
endif()
if(GALILEO_FUZZ)
  add_subdirectory(fuzz)
endif()

if(GALILEO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# CMake package: find_package(galileo) gives galileo::core, plugin_sdk, legged, mpc and sim.
include(CMakePackageConfigHelpers)
install(EXPORT galileoTargets NAMESPACE galileo:: DESTINATION ${GALILEO_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/galileoConfig.cmake.in
  ${PROJECT_BINARY_DIR}/install-config/galileoConfig.cmake
  INSTALL_DESTINATION ${GALILEO_CMAKE_INSTALL_DIR}
  PATH_VARS GALILEO_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/galileoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/install-config/galileoConfig.cmake
              ${PROJECT_BINARY_DIR}/galileoConfigVersion.cmake
              cmake/GalileoPlugin.cmake
        DESTINATION ${GALILEO_CMAKE_INSTALL_DIR})
# The same package from the build tree, which mirrors the install tree (plugins in
# lib/galileo/plugins): -DCMAKE_PREFIX_PATH=<build> works without installing.
export(EXPORT galileoTargets NAMESPACE galileo:: FILE ${PROJECT_BINARY_DIR}/galileoTargets.cmake)
configure_package_config_file(cmake/galileoConfig.cmake.in
  ${PROJECT_BINARY_DIR}/galileoConfig.cmake
  INSTALL_DESTINATION .
  INSTALL_PREFIX ${PROJECT_BINARY_DIR}
  PATH_VARS GALILEO_PLUGIN_INSTALL_DIR)
configure_file(cmake/GalileoPlugin.cmake ${PROJECT_BINARY_DIR}/GalileoPlugin.cmake COPYONLY)
