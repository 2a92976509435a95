# Two out-of-tree plugins built against an installed Galileo with find_package(galileo) only:
# configure with -DCMAKE_PREFIX_PATH=<galileo install prefix> (README.md).
cmake_minimum_required(VERSION 3.18)
project(galileo_example_plugins CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(galileo 0.1 REQUIRED)
galileo_add_plugin(pendulum SOURCES pendulum.cpp)
galileo_add_plugin(circle SOURCES circle.cpp)
