galileo_add_plugin(galileo_backend_ipopt SOURCES ipopt/ipopt_backend.cpp LINK PkgConfig::IPOPT)
galileo_warnings(galileo_backend_ipopt)

# NLopt's C++ build (libnlopt-cxx-dev) has its own CMake folder; plain find_package finds
# the C build.
find_package(NLopt CONFIG QUIET
  HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
if(TARGET NLopt::nlopt_cxx)
  galileo_add_plugin(galileo_backend_nlopt SOURCES nlopt/nlopt_backend.cpp LINK NLopt::nlopt_cxx)
  galileo_warnings(galileo_backend_nlopt)
else()
  message(WARNING "NLopt (C++) not found: the nlopt backend is not built")
endif()

# Ceres 2.1 (static, PIC) with SuiteSparse compiled in.
find_package(Ceres QUIET)
if(TARGET Ceres::ceres)
  galileo_add_plugin(galileo_backend_ceres
    SOURCES ceres/ceres_backend.cpp ceres/augmented_lagrangian.cpp ceres/al_model.cpp
            ceres/settings.cpp
    LINK Ceres::ceres)
  galileo_warnings(galileo_backend_ceres)
else()
  message(WARNING "Ceres not found: the ceres backend is not built")
endif()

# The structure-exploiting pieces of the ocp_sqp backend: the stage QP, its Riccati
# recursion, the interior-point solver and the condensing of an Nlp's stages into it. Static
# and PIC so that the plugin and the tests share them.
add_library(galileo_ocp_qp STATIC ocp_sqp/ocp_qp.cpp ocp_sqp/riccati.cpp ocp_sqp/ocp_ipm.cpp
                                  ocp_sqp/stage_condenser.cpp)
set_target_properties(galileo_ocp_qp PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(galileo_ocp_qp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/ocp_sqp)
target_link_libraries(galileo_ocp_qp PUBLIC Eigen3::Eigen galileo_core)
galileo_warnings(galileo_ocp_qp)
# PUBLIC: Eigen aligns heap blocks to the instruction set's vector width (64 bytes with
# AVX-512, 16 without), so everything that shares the QP's Eigen objects (the plugin, the
# tests) is built alike. The rest of Galileo shares only plain arrays with it. Not the whole
# build: with FMA's other rounding, Ipopt's path on the go1_pronk example took 500
# iterations instead of 37.
target_compile_options(galileo_ocp_qp PUBLIC ${GALILEO_ARCH_FLAGS})
# GCC 12 takes the deliberately undefined vector of _mm512_extractf64x4_pd
# (_mm256_undefined_pd, in its avx512fintrin.h) for an uninitialized one, in every use of
# Eigen's AVX-512 reductions: twenty false warnings a release build (maybe-uninitialized),
# over two hundred in the sanitizer build (uninitialized).
if(GALILEO_ARCH_FLAGS AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(galileo_ocp_qp PUBLIC -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
galileo_add_plugin(galileo_backend_ocp_sqp SOURCES ocp_sqp/ocp_sqp_backend.cpp LINK galileo_ocp_qp)
galileo_warnings(galileo_backend_ocp_sqp)
