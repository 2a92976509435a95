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

# galileo::qp: Galileo's QP solvers, the stage-structured QP of optimal control (its Riccati
# recursion, the interior-point solver, the condensing of an Nlp's stages into it: ocp_sqp's
# subproblem) and the dense active-set QP (the whole-body controller's). Built for the
# building machine's CPU (docs/backends.md has the measurements); not the whole build: with
# FMA's other rounding, Ipopt's path on the go1_pronk example took 500 iterations instead
# of 37.
galileo_library(qp INCLUDE qp/include NATIVE
                SOURCES qp/ocp_qp.cpp qp/riccati.cpp qp/ocp_ipm.cpp qp/stage_condenser.cpp qp/fixed_variables.cpp
                        qp/ocp_qp_file.cpp
                        qp/dense_qp.cpp
                PUBLIC galileo_core Eigen3::Eigen)
galileo_add_plugin(galileo_backend_ocp_sqp SOURCES ocp_sqp/ocp_sqp_backend.cpp ocp_sqp/settings.cpp
                   LINK galileo_qp)
galileo_warnings(galileo_backend_ocp_sqp)
# Its SQP steps' vector code, as the QP's.
galileo_native(galileo_backend_ocp_sqp)
