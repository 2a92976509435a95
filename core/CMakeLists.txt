# libgalileo_core: the public API, the LGR transcription, the plugin host and the built-in
# terms. Shared, so that plugins and the host share one copy of its types.
add_library(galileo_core SHARED
  src/backend.cpp
  src/backend_base.cpp
  src/builtin_terms.cpp
  src/config.cpp
  src/config_yaml.cpp
  src/dense_check.cpp
  src/dynamics.cpp
  src/error.cpp
  src/expression/compiler.cpp
  src/expression/program.cpp
  src/expression/terms.cpp
  src/gauss_newton.cpp
  src/lgr.cpp
  src/nlp.cpp
  src/output.cpp
  src/memory.cpp
  src/mesh_refinement.cpp
  src/plugin_file.cpp
  src/plugin_host.cpp
  src/plugin_registry.cpp
  src/problem.cpp
  src/problem_file.cpp
  src/problem_overrides.cpp
  src/product_manifold.cpp
  src/scaling.cpp
  src/solve.cpp
  src/solve_file.cpp
  src/solve_file_outputs.cpp
  src/tape_derivatives.cpp
  src/transcription/block_eval.cpp
  src/transcription/costates.cpp
  src/transcription/derivatives.cpp
  src/transcription/evaluation.cpp
  src/transcription/layout.cpp
  src/transcription/mesh_error.cpp
  src/transcription/sampling.cpp
  src/transcription/stage_structure.cpp
  src/transcription/transcription.cpp
  src/transcription/values.cpp)
add_library(galileo::core ALIAS galileo_core)
set_target_properties(galileo_core PROPERTIES
  OUTPUT_NAME galileo_core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME core)
target_include_directories(galileo_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(galileo_core
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json Boost::filesystem ${CMAKE_DL_LIBS})
# One Eigen ABI for every instruction set: Eigen sizes the alignment of heap blocks and of
# fixed-size types by the vector width it is compiled for (16 bytes portable, 64 with
# AVX-512), so a block allocated by portable code and read with aligned loads, or freed, by
# native code (ocp_sqp's kernels, the tape's sweeps, a user's -march=native plugin) breaks.
# Fixed here for everything built against galileo::core; 64 is the widest x86-64 vector.
target_compile_definitions(galileo_core PUBLIC EIGEN_MAX_ALIGN_BYTES=64 EIGEN_MAX_STATIC_ALIGN_BYTES=64)
# Consumers of the installed headers need C++17 too (find_package users set no standard).
target_compile_features(galileo_core PUBLIC cxx_std_17)
galileo_warnings(galileo_core)

install(TARGETS galileo_core EXPORT galileoTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/galileo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The tape's sweeps for the building machine's instruction set, as ocp_sqp's kernels (the
# root CMakeLists.txt, GALILEO_NATIVE_ARCH): their loops over the seeds are vector code.
set_source_files_properties(src/tape_derivatives.cpp PROPERTIES COMPILE_OPTIONS "${GALILEO_ARCH_FLAGS}")
