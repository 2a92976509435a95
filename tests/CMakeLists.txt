find_package(GTest REQUIRED)
include(GoogleTest)

# Shared test helpers (derivative conformance, problem fixtures).
add_library(galileo_test_helpers STATIC testing/testing.cpp testing/test_nlps.cpp testing/cli.cpp)
target_include_directories(galileo_test_helpers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(galileo_test_helpers PUBLIC galileo_core galileo_testing GTest::gtest)
target_compile_definitions(galileo_test_helpers PUBLIC
  GALILEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GALILEO_BINARY_DIR="${PROJECT_BINARY_DIR}")

# The tests scripts/test also runs under ASan and UBSan (scripts/sanitize --subset, label
# `sanitize`): parsers, plugin host, transcription and the workspace that rebinds it, every
# backend and the QP solvers, which a sanitizer build of only what they need can finish
# within CI's time.
set(GALILEO_SANITIZE_SUBSET core_config_test core_expression_compiler_test core_problem_overrides_test
    core_dense_check_test core_transcription_costates_test core_transcription_integral_constraints_test
    core_transcription_static_parameters_test core_transcription_free_time_test
    core_expression_program_test core_expression_terms_test core_lgr_test core_plugin_host_test core_problem_file_test
    core_transcription_test core_solve_test core_gauss_newton_test manifolds_manifold_invariants_test
    manifolds_lie_groups_test backends_backend_conformance_test backends_qp_riccati_test
    backends_qp_ocp_ipm_test backends_qp_stage_condenser_test backends_qp_fixed_variables_test
    backends_qp_ocp_qp_file_test
    backends_ocp_sqp_ocp_sqp_backend_test backends_qp_dense_qp_test)

# galileo_test(<dir/name_test.cpp> [LABELS ...]): one test file, one executable.
function(galileo_test source)
  cmake_parse_arguments(ARG "" "" "LABELS" ${ARGN})
  get_filename_component(name ${source} NAME_WE)
  get_filename_component(dir ${source} DIRECTORY)
  string(REPLACE "/" "_" dir ${dir})
  set(target ${dir}_${name})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE galileo_test_helpers GTest::gtest_main)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  gtest_discover_tests(${target} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
  # A second label cannot pass through the discovery script (it flattens the list), so the
  # subset's label is set on the discovered tests (${target}_TESTS) after they are read.
  if(target IN_LIST GALILEO_SANITIZE_SUBSET)
    set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_sanitize_label.cmake)
    file(WRITE ${labels_file} "if(${target}_TESTS)\n  set_tests_properties(\${${target}_TESTS} PROPERTIES LABELS \"${ARG_LABELS};sanitize\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
  endif()
endfunction()

# galileo_test_skipped(<reason> <dir/name_test.cpp>...): tests this build cannot make (a
# dependency is missing) are listed by CTest as not run, with the reason in their command,
# never silently absent.
function(galileo_test_skipped reason)
  foreach(source ${ARGN})
    get_filename_component(name ${source} NAME_WE)
    get_filename_component(dir ${source} DIRECTORY)
    string(REPLACE "/" "_" dir ${dir})
    add_test(NAME ${dir}_${name}.skipped COMMAND ${CMAKE_COMMAND} -E echo "skipped: ${reason}")
    set_tests_properties(${dir}_${name}.skipped PROPERTIES DISABLED TRUE)
  endforeach()
endfunction()

galileo_test(core/lgr_test.cpp)
galileo_test(core/eigen_abi_test.cpp)
target_sources(core_eigen_abi_test PRIVATE core/eigen_abi_native.cpp)
set_source_files_properties(core/eigen_abi_native.cpp PROPERTIES COMPILE_OPTIONS "${GALILEO_ARCH_FLAGS}")
galileo_test(core/tape_test.cpp)
galileo_test(accuracy/classic_problems_test.cpp LABELS accuracy)
galileo_test(accuracy/expression_examples_test.cpp LABELS accuracy)
galileo_test(accuracy/spectral_convergence_test.cpp LABELS accuracy)
galileo_test(accuracy/determinism_test.cpp LABELS accuracy)
galileo_test(accuracy/derivative_strategies_test.cpp LABELS accuracy)
galileo_test(core/transcription_test.cpp)
galileo_test(core/transcription/costates_test.cpp)
galileo_test(core/transcription/integral_constraints_test.cpp)
galileo_test(core/transcription/free_time_test.cpp)
galileo_test(core/transcription/static_parameters_test.cpp)
galileo_test(core/transcription_derivatives_test.cpp LABELS accuracy)
galileo_test(core/solve_test.cpp)
galileo_test(core/scaling_test.cpp)
galileo_test(core/dense_check_test.cpp)
galileo_test(core/mesh_refinement_test.cpp)
galileo_test(core/backend_base_test.cpp)
galileo_test(core/problem_file_test.cpp)
galileo_test(core/problem_overrides_test.cpp)
galileo_test(core/gauss_newton_test.cpp)
galileo_test(manifolds/manifold_invariants_test.cpp)
galileo_test(dynamics/dynamics_conformance_test.cpp)

# Libraries the plugin-host tests load: a valid test plugin, a wrong ABI, not a plugin.
set(GALILEO_TEST_PLUGIN_DIR ${PROJECT_BINARY_DIR}/tests/plugins)
add_library(test_nan_dynamics MODULE core/test_plugins/nan_dynamics.cpp)
target_link_libraries(test_nan_dynamics PRIVATE galileo_plugin_sdk)
add_library(test_wrong_abi MODULE core/test_plugins/wrong_abi.cpp)
target_link_libraries(test_wrong_abi PRIVATE Boost::headers)
add_library(test_not_a_plugin MODULE core/test_plugins/not_a_plugin.cpp)
add_library(test_throws_int MODULE core/test_plugins/throws_int.cpp)
target_link_libraries(test_throws_int PRIVATE galileo_plugin_sdk)
add_library(test_broken MODULE core/test_plugins/broken.cpp)
target_link_libraries(test_broken PRIVATE galileo_plugin_sdk)
add_library(test_two_files MODULE core/test_plugins/two_files_a.cpp core/test_plugins/two_files_b.cpp)
target_link_libraries(test_two_files PRIVATE galileo_plugin_sdk)
foreach(t test_nan_dynamics test_wrong_abi test_not_a_plugin test_throws_int test_broken test_two_files)
  set_target_properties(${t} PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${GALILEO_TEST_PLUGIN_DIR})
endforeach()
target_compile_definitions(galileo_test_helpers PUBLIC GALILEO_TEST_PLUGIN_DIR="${GALILEO_TEST_PLUGIN_DIR}")
galileo_test(plugins/testing/checks_test.cpp)
add_dependencies(plugins_testing_checks_test test_broken)

# The example plugins (examples/plugins), built here too so that the shared manifold and
# dynamics tests check them; Install.OutOfTreePlugin builds them against an install.
set(GALILEO_EXAMPLE_PLUGIN_DIR ${PROJECT_BINARY_DIR}/tests/example_plugins)
foreach(p pendulum circle)
  add_library(example_${p} MODULE ${PROJECT_SOURCE_DIR}/examples/plugins/${p}.cpp)
  target_link_libraries(example_${p} PRIVATE galileo_plugin_sdk)
  galileo_warnings(example_${p})
  set_target_properties(example_${p} PROPERTIES PREFIX "" OUTPUT_NAME ${p}
    LIBRARY_OUTPUT_DIRECTORY ${GALILEO_EXAMPLE_PLUGIN_DIR}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endforeach()
foreach(t manifolds_manifold_invariants_test dynamics_dynamics_conformance_test)
  target_compile_definitions(${t} PRIVATE GALILEO_EXAMPLE_PLUGIN_DIR="${GALILEO_EXAMPLE_PLUGIN_DIR}")
  add_dependencies(${t} example_pendulum example_circle)
endforeach()

galileo_test(core/plugin_host_test.cpp)
add_test(NAME Plugins.BindTheirOwnSymbols
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cmake/galileo_plugin_test.sh ${GALILEO_PLUGIN_OUTPUT_DIR})
set_tests_properties(Plugins.BindTheirOwnSymbols PROPERTIES LABELS unit)
galileo_test(core/config_test.cpp)
galileo_test(core/expression/compiler_test.cpp)
galileo_test(core/expression/program_test.cpp)
galileo_test(core/expression/terms_test.cpp)
galileo_test(core/output_test.cpp)
# The fuzz targets' seeds and the inputs they crashed on (fuzz/, docs/fuzzing.md).
galileo_test(core/fuzz_regressions_test.cpp)
if(TARGET galileo_sim)
  target_link_libraries(core_fuzz_regressions_test PRIVATE galileo_sim)
  target_compile_definitions(core_fuzz_regressions_test PRIVATE GALILEO_HAVE_SCENARIO=1)
endif()
galileo_test(docs/errors_table_test.cpp)
# The source tree's own rules: its size limits and its format.
add_test(NAME Lint.SourceLimits COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/source_limits_test.sh ${PROJECT_SOURCE_DIR})
add_test(NAME Lint.Format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/format_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(Lint.SourceLimits Lint.Format PROPERTIES LABELS unit)
galileo_test(apps/galileo_cli_test.cpp)
if(GALILEO_HAVE_MUJOCO)
  target_compile_definitions(apps_galileo_cli_test PRIVATE GALILEO_HAVE_MPC=1)
endif()
if(GALILEO_HAVE_MUJOCO)
  galileo_test(apps/galileo_check_robot_test.cpp)
  target_link_libraries(apps_galileo_check_robot_test PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(apps_galileo_check_robot_test galileo)
else()
  galileo_test_skipped("MuJoCo not found: no check-robot" apps/galileo_check_robot_test.cpp)
endif()
if(TARGET galileo_dynamics_centroidal)
  galileo_test(apps/mpc/mpc_test.cpp)
  target_link_libraries(apps_mpc_mpc_test PRIVATE galileo_mpc mujoco::mujoco)
  galileo_test(apps/sim/closed_loop_test.cpp LABELS scenario)
  target_link_libraries(apps_sim_closed_loop_test PRIVATE galileo_sim mujoco::mujoco)
else()
  galileo_test_skipped("MuJoCo not found: no legged plugin" apps/mpc/mpc_test.cpp apps/sim/closed_loop_test.cpp)
endif()
target_link_libraries(apps_galileo_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(apps_galileo_cli_test galileo galileo_examples)
galileo_test(apps/galileo_check_plugin_test.cpp)
target_link_libraries(apps_galileo_check_plugin_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(apps_galileo_check_plugin_test galileo test_broken)
galileo_test(apps/galileo_cli_outputs_test.cpp)
target_link_libraries(apps_galileo_cli_outputs_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(apps_galileo_cli_outputs_test galileo galileo_examples)
if(GALILEO_HAVE_MUJOCO)
  target_compile_definitions(apps_galileo_cli_outputs_test PRIVATE GALILEO_HAVE_MPC=1)
endif()
galileo_test(apps/galileo_batch_test.cpp)
target_link_libraries(apps_galileo_batch_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(apps_galileo_batch_test galileo galileo_examples)
if(GALILEO_HAVE_MPI)
  target_compile_definitions(apps_galileo_batch_test PRIVATE GALILEO_HAVE_MPI=1
                             GALILEO_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
galileo_test(apps/galileo_plot_test.cpp)
add_dependencies(apps_galileo_plot_test galileo galileo_examples)
if(GALILEO_HAVE_MUJOCO)
  target_compile_definitions(apps_galileo_plot_test PRIVATE GALILEO_HAVE_MPC=1)
  galileo_test(apps/galileo_view_test.cpp)
  target_link_libraries(apps_galileo_view_test PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(apps_galileo_view_test galileo galileo_examples galileo_viewer_files)
  # The replay in headless Chromium; it skips (77) only where Chromium is missing or cannot start.
  find_program(GALILEO_NODE node)
  if(NOT GALILEO_NODE)
    set(GALILEO_NODE node)
  endif()
  add_test(NAME Browser.ViewerReplay
    COMMAND ${GALILEO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/apps/viewer_browser_test.mjs $<TARGET_FILE:galileo>
            mpc ${PROJECT_SOURCE_DIR}/examples/scenarios/go1_trot_turn.yaml ${GALILEO_NPM_DIR}
            ${PROJECT_BINARY_DIR}/tests/viewer_browser_scratch)
  add_test(NAME Browser.ViewerOfflineReplay
    COMMAND ${GALILEO_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/apps/viewer_browser_test.mjs $<TARGET_FILE:galileo>
            solve ${PROJECT_SOURCE_DIR}/examples/go1_trot_in_place.yaml ${GALILEO_NPM_DIR}
            ${PROJECT_BINARY_DIR}/tests/viewer_browser_offline_scratch)
  set_tests_properties(Browser.ViewerReplay Browser.ViewerOfflineReplay PROPERTIES
                       LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 120)
else()
  galileo_test_skipped("MuJoCo not found: no viewer" apps/galileo_view_test.cpp)
endif()
galileo_test(backends/ipopt_backend_test.cpp)

# find_package(galileo) from an install, used by the out-of-tree plugin example it ships.
add_test(NAME Install.OutOfTreePlugin
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_BINARY_DIR}/tests/install_scratch $<$<BOOL:${GALILEO_HAVE_PYTHON}>:${Python3_EXECUTABLE}>)
set_tests_properties(Install.OutOfTreePlugin PROPERTIES LABELS install TIMEOUT 300)
# And from an install, a program of one's own on galileo::sim; without MuJoCo, skipped.
if(TARGET galileo_sim)
  add_test(NAME Install.OutOfTreeProgram
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_sim_test.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_BINARY_DIR}/tests/install_sim_scratch)
  add_test(NAME Install.BuildTreeProgram
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_sim_test.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_BINARY_DIR}/tests/build_tree_sim_scratch --build-tree)
  set_tests_properties(Install.BuildTreeProgram PROPERTIES LABELS install TIMEOUT 300)
else()
  add_test(NAME Install.OutOfTreeProgram
    COMMAND ${CMAKE_COMMAND} -E echo "skipped: galileo::sim is not built (MuJoCo not found)")
  set_tests_properties(Install.OutOfTreeProgram PROPERTIES DISABLED TRUE)
endif()
set_tests_properties(Install.OutOfTreeProgram PROPERTIES LABELS install TIMEOUT 300)
galileo_test(manifolds/lie_groups_test.cpp)
if(GALILEO_HAVE_MUJOCO)
  galileo_test(manifolds/so3_mujoco_test.cpp)
  target_link_libraries(manifolds_so3_mujoco_test PRIVATE mujoco::mujoco)
else()
  galileo_test_skipped("MuJoCo not found" manifolds/so3_mujoco_test.cpp)
endif()
galileo_test(accuracy/rigid_body_test.cpp LABELS accuracy)
galileo_test(accuracy/spherical_pendulum_test.cpp LABELS accuracy)
galileo_test(backends/backend_conformance_test.cpp)
if(TARGET galileo_backend_nlopt)
  galileo_test(backends/nlopt_backend_test.cpp)
else()
  galileo_test_skipped("NLopt (C++) not found" backends/nlopt_backend_test.cpp)
endif()
if(TARGET galileo_backend_ceres)
  galileo_test(backends/ceres_backend_test.cpp)
else()
  galileo_test_skipped("Ceres not found" backends/ceres_backend_test.cpp)
endif()
# galileo::qp; the Riccati test factorizes densely with LAPACK's dsytrf.
find_package(LAPACK REQUIRED)
galileo_test(backends/qp/ocp_qp_test.cpp)
target_link_libraries(backends_qp_ocp_qp_test PRIVATE galileo_qp)
galileo_test(backends/qp/riccati_test.cpp)
target_link_libraries(backends_qp_riccati_test PRIVATE galileo_qp LAPACK::LAPACK)
galileo_test(backends/qp/ocp_ipm_test.cpp)
target_link_libraries(backends_qp_ocp_ipm_test PRIVATE galileo_qp)
galileo_test(backends/qp/stage_condenser_test.cpp)
target_link_libraries(backends_qp_stage_condenser_test PRIVATE galileo_qp)
galileo_test(backends/qp/fixed_variables_test.cpp)
target_link_libraries(backends_qp_fixed_variables_test PRIVATE galileo_qp)
galileo_test(backends/qp/ocp_qp_file_test.cpp)
target_link_libraries(backends_qp_ocp_qp_file_test PRIVATE galileo_qp)
galileo_test(backends/qp/dense_qp_test.cpp)
target_link_libraries(backends_qp_dense_qp_test PRIVATE galileo_qp)
galileo_test(backends/ocp_sqp/ocp_sqp_backend_test.cpp)
target_link_libraries(backends_ocp_sqp_ocp_sqp_backend_test PRIVATE galileo_qp)
# No allocation inside an iteration: the backend's sources (the plugin's too) compiled into
# the test with EIGEN_RUNTIME_NO_MALLOC, whose heap check is an assertion (so no NDEBUG).
galileo_test(backends/ocp_sqp/no_allocation_test.cpp)
set(qp_dir ${PROJECT_SOURCE_DIR}/backends/qp)
target_sources(backends_ocp_sqp_no_allocation_test PRIVATE ${qp_dir}/ocp_qp.cpp
  ${qp_dir}/riccati.cpp ${qp_dir}/ocp_ipm.cpp ${qp_dir}/stage_condenser.cpp ${qp_dir}/fixed_variables.cpp
  ${qp_dir}/ocp_qp_file.cpp ${PROJECT_SOURCE_DIR}/backends/ocp_sqp/ocp_sqp_backend.cpp
  ${PROJECT_SOURCE_DIR}/backends/ocp_sqp/settings.cpp)
target_include_directories(backends_ocp_sqp_no_allocation_test PRIVATE ${qp_dir}/include)
target_link_libraries(backends_ocp_sqp_no_allocation_test PRIVATE galileo_plugin_sdk)
target_compile_definitions(backends_ocp_sqp_no_allocation_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
# Built for the CPU the plugin is built for (backends/CMakeLists.txt): the code it checks.
target_compile_options(backends_ocp_sqp_no_allocation_test PRIVATE ${GALILEO_ARCH_FLAGS}
  $<IF:$<CXX_COMPILER_ID:MSVC>,/UNDEBUG,-UNDEBUG>)
if(GALILEO_HAVE_MUJOCO)
  galileo_test(apps/sim/wbc_test.cpp)
  target_link_libraries(apps_sim_wbc_test PRIVATE galileo_sim mujoco::mujoco)
  galileo_test(models/robot_models_test.cpp)
  target_link_libraries(models_robot_models_test PRIVATE mujoco::mujoco)
else()
  galileo_test_skipped("MuJoCo not found" apps/sim/wbc_test.cpp models/robot_models_test.cpp)
endif()
if(TARGET galileo_legged)
  galileo_test(dynamics/legged_kinematics_test.cpp)
  target_link_libraries(dynamics_legged_kinematics_test PRIVATE galileo_legged mujoco::mujoco)
  galileo_test(dynamics/terrain_test.cpp)
  target_link_libraries(dynamics_terrain_test PRIVATE galileo_legged)
  galileo_test(dynamics/legged/gait_request_test.cpp)
  target_link_libraries(dynamics_legged_gait_request_test PRIVATE galileo_legged)
  galileo_test(dynamics/legged/robot_check_test.cpp)
  target_link_libraries(dynamics_legged_robot_check_test PRIVATE galileo_legged)
else()
  galileo_test_skipped("MuJoCo not found: no legged library" dynamics/legged_kinematics_test.cpp
                       dynamics/terrain_test.cpp dynamics/legged/gait_request_test.cpp
                       dynamics/legged/robot_check_test.cpp)
endif()
if(TARGET galileo_dynamics_centroidal)
  galileo_test(dynamics/centroidal_test.cpp)
  galileo_test(dynamics/single_rigid_body_test.cpp)
  galileo_test(dynamics/gait_schedule_test.cpp)
  target_link_libraries(dynamics_single_rigid_body_test PRIVATE galileo_legged)
  if(GALILEO_HAVE_MUJOCO)
    galileo_test(dynamics/legged_terms_test.cpp)
    target_link_libraries(dynamics_legged_terms_test PRIVATE mujoco::mujoco)
  endif()
  galileo_test(accuracy/legged_offline_test.cpp LABELS legged)
  target_link_libraries(accuracy_legged_offline_test PRIVATE galileo_legged)
else()
  galileo_test_skipped("MuJoCo not found: no legged plugin" dynamics/centroidal_test.cpp
                       dynamics/single_rigid_body_test.cpp dynamics/gait_schedule_test.cpp
                       dynamics/legged_terms_test.cpp accuracy/legged_offline_test.cpp)
endif()

# galileo_pytest(<python/test_name.py>): one pytest file of the Python package's tests, one
# CTest test (Python.test_name), run on the build tree's package (docs/python.md).
set(GALILEO_HAVE_PYTEST OFF)
if(GALILEO_HAVE_PYTHON)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE pytest_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(pytest_rc EQUAL 0)
    set(GALILEO_HAVE_PYTEST ON)
  endif()
endif()
function(galileo_pytest source)
  if(NOT GALILEO_HAVE_PYTEST)
    galileo_test_skipped("needs the Python package and pytest (pybind11-dev, python3-numpy, python3-pytest; not in sanitizer or fuzz builds)" ${source})
    return()
  endif()
  get_filename_component(name ${source} NAME_WE)
  add_test(NAME Python.${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  set_tests_properties(Python.${name} PROPERTIES LABELS unit TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;GALILEO_BIN=$<TARGET_FILE:galileo>;GALILEO_SOURCE_DIR=${PROJECT_SOURCE_DIR};GALILEO_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()
galileo_pytest(python/test_solve.py)
galileo_pytest(python/test_problem.py)
galileo_pytest(python/test_plugins.py)
galileo_pytest(python/test_interrupt.py)
galileo_pytest(python/test_examples.py)
galileo_pytest(python/test_stubs.py)
if(TARGET galileo_sim)
  galileo_pytest(python/test_mpc.py)
else()
  galileo_test_skipped("MuJoCo not found: no galileo.mpc" python/test_mpc.py)
endif()

# What the sanitize subset needs: its tests, the plugins they load, the test plugins.
get_property(galileo_plugins GLOBAL PROPERTY GALILEO_IN_TREE_PLUGINS)
# No test of the subset loads the legged model, the slowest plugin to build.
list(REMOVE_ITEM galileo_plugins galileo_dynamics_centroidal)
add_custom_target(galileo_sanitize_subset)
foreach(t ${GALILEO_SANITIZE_SUBSET})
  if(NOT TARGET ${t})
    message(FATAL_ERROR "GALILEO_SANITIZE_SUBSET names ${t}, which is no test target")
  endif()
  add_dependencies(galileo_sanitize_subset ${t})
endforeach()
add_dependencies(galileo_sanitize_subset ${galileo_plugins} test_nan_dynamics test_wrong_abi
                 test_not_a_plugin test_throws_int test_two_files example_pendulum example_circle)
