# Two out-of-tree plugins built against an installed Galileo with find_package(galileo) only:
# configure with -DCMAKE_PREFIX_PATH=<galileo install prefix> (README.md).
cmake_minimum_required(VERSION 3.18)
project(galileo_example_plugins CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(galileo 0.1 REQUIRED)
galileo_add_plugin(pendulum SOURCES pendulum.cpp)
galileo_add_plugin(circle SOURCES circle.cpp)

# The plugins' own tests on galileo::testing (plugins_test.cpp), when GoogleTest is there.
find_package(GTest)
if(GTest_FOUND)
  enable_testing()
  add_executable(plugins_test plugins_test.cpp)
  target_link_libraries(plugins_test PRIVATE galileo::testing GTest::gtest_main)
  target_compile_definitions(plugins_test PRIVATE CIRCLE_PLUGIN="$<TARGET_FILE:circle>"
                                                  PENDULUM_PLUGIN="$<TARGET_FILE:pendulum>")
  add_dependencies(plugins_test circle pendulum)
  add_test(NAME plugins_test COMMAND plugins_test)
endif()
