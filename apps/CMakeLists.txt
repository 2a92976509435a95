# galileo::mpc: the receding-horizon MPC on a legged model. It writes each horizon with
# galileo::legged's gait schedule (whose types its header names), which needs MuJoCo.
if(GALILEO_HAVE_MUJOCO)
  galileo_library(mpc INCLUDE mpc/include SOURCES mpc/mpc.cpp
                  PUBLIC galileo_core galileo_legged Eigen3::Eigen)
endif()

# galileo::sim: the whole-body controller, the closed loop in MuJoCo and the scenario reader
# (which the fuzz target and the tests use without simulating). MuJoCo stays private: the
# headers name its types only (galileo/sim/mujoco_fwd.hpp).
if(GALILEO_HAVE_MUJOCO)
  galileo_library(sim INCLUDE sim/include
                  SOURCES sim/wbc.cpp sim/legged_simulation.cpp sim/steps.cpp sim/scenario_file.cpp sim/scenario_run.cpp
                  PUBLIC galileo_mpc galileo_qp PRIVATE mujoco::mujoco)
endif()

add_executable(galileo galileo/main.cpp galileo/bench.cpp galileo/bench_derivatives.cpp galileo/bench_ocp_qp.cpp galileo/plot_command.cpp
                       galileo/check_plugin_command.cpp galileo/batch_command.cpp)
# `galileo batch` hands its cases out over MPI when OpenMPI is there (scripts/setup installs
# it), else it runs them in one process.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_sources(galileo PRIVATE galileo/batch_mpi.cpp)
  target_link_libraries(galileo PRIVATE MPI::MPI_CXX)
  set(GALILEO_HAVE_MPI ON PARENT_SCOPE)
else()
  target_sources(galileo PRIVATE galileo/batch_local.cpp)
  set(GALILEO_HAVE_MPI OFF PARENT_SCOPE)
endif()
if(GALILEO_HAVE_MUJOCO)
  target_sources(galileo PRIVATE galileo/mpc_command.cpp galileo/view_command.cpp galileo/bench_mpc.cpp
                                 galileo/check_robot_command.cpp)
  target_compile_definitions(galileo PRIVATE GALILEO_HAVE_MPC=1)
  target_link_libraries(galileo PRIVATE galileo_sim galileo_mpc mujoco::mujoco)
endif()
target_link_libraries(galileo PRIVATE galileo_core galileo_qp galileo_testing CLI11::CLI11 nlohmann_json::nlohmann_json)
galileo_warnings(galileo)
install(TARGETS galileo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The bundled problem files and the robot models they name (../models from examples/), where
# `galileo bench` finds them in the build and install trees.
add_custom_target(galileo_examples ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/examples
          ${PROJECT_BINARY_DIR}/share/galileo/examples
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/models
          ${PROJECT_BINARY_DIR}/share/galileo/models
  COMMENT "Copying examples and models")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/galileo/examples
        FILES_MATCHING PATTERN "*.yaml")
# The out-of-tree plugin example whole (sources, CMakeLists.txt, README.md): it builds
# against the install it ships with.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/plugins/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/galileo/examples/plugins)
# The Python package's example scripts (docs/python.md).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/python/ DESTINATION ${CMAKE_INSTALL_DATADIR}/galileo/examples/python
        FILES_MATCHING PATTERN "*.py")
# The out-of-tree program on galileo::sim, likewise.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/sim/ DESTINATION ${CMAKE_INSTALL_DATADIR}/galileo/examples/sim)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/galileo/models
        FILES_MATCHING PATTERN "*.xml")

# `galileo plot` runs share/galileo/plot/galileo_plot.py, found beside bin/ in both trees.
set(GALILEO_SHARE_OUTPUT_DIR ${PROJECT_BINARY_DIR}/share/galileo)
configure_file(galileo/plot/galileo_plot.py ${GALILEO_SHARE_OUTPUT_DIR}/plot/galileo_plot.py COPYONLY)
install(FILES galileo/plot/galileo_plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/galileo/plot)

# `galileo view` inlines share/galileo/viewer/{viewer.html, three.js}; three.js comes from npm
# (apps/galileo/view/package.json, installed into GALILEO_NPM_DIR by scripts/setup).
set(GALILEO_NPM_DIR ${PROJECT_BINARY_DIR}/npm CACHE PATH "node_modules of apps/galileo/view/package.json")
add_custom_target(galileo_viewer_files ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/galileo/view -DNPM_DIR=${GALILEO_NPM_DIR}
          -DOUT_DIR=${GALILEO_SHARE_OUTPUT_DIR}/viewer -P ${CMAKE_CURRENT_SOURCE_DIR}/galileo/view/copy_assets.cmake
  COMMENT "Copying the viewer's page and three.js")
install(DIRECTORY ${GALILEO_SHARE_OUTPUT_DIR}/viewer/ DESTINATION ${CMAKE_INSTALL_DATADIR}/galileo/viewer)
