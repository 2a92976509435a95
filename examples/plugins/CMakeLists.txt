# An out-of-tree plugin built against an installed Galileo: what find_package(galileo) gives.
cmake_minimum_required(VERSION 3.18)
project(pendulum_plugin CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(galileo 0.1 REQUIRED)
galileo_add_plugin(pendulum SOURCES pendulum.cpp)
