# libFuzzer targets (GALILEO_FUZZ=ON, clang; scripts/fuzz builds and runs them, docs/fuzzing.md).
# The rest of the build is instrumented by the root CMakeLists.txt; these link libFuzzer's main.

# The plugins a problem file can name: the dynamics and manifolds (backends are only named
# by a problem file, not made, so they are left out of this build).
set(fuzz_plugins "")
foreach(dir dynamics manifolds)
  get_property(targets DIRECTORY ${PROJECT_SOURCE_DIR}/${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "MODULE_LIBRARY")
      list(APPEND fuzz_plugins ${t})
    endif()
  endforeach()
endforeach()

function(galileo_fuzzer target source)
  add_executable(${target} ${source})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE GALILEO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # -rdynamic: the plugins loaded at run time report their coverage to libFuzzer in here.
  set_target_properties(${target} PROPERTIES ENABLE_EXPORTS ON)
  galileo_warnings(${target})
endfunction()

galileo_fuzzer(fuzz_problem_file problem_file_fuzzer.cpp)
target_link_libraries(fuzz_problem_file PRIVATE galileo_core)
add_dependencies(fuzz_problem_file ${fuzz_plugins})
set(fuzz_targets fuzz_problem_file)

if(TARGET galileo_sim)
  galileo_fuzzer(fuzz_scenario scenario_fuzzer.cpp)
  target_link_libraries(fuzz_scenario PRIVATE galileo_sim)
  list(APPEND fuzz_targets fuzz_scenario)
endif()

# What scripts/fuzz builds: the targets and the plugins, not the rest of the project.
add_custom_target(galileo_fuzz DEPENDS ${fuzz_targets})
