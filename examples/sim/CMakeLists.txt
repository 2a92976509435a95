# A program of your own on Galileo's installed controller libraries: builds with
# find_package(galileo) only.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<galileo's install prefix> && cmake --build build
cmake_minimum_required(VERSION 3.18)
project(galileo_stand LANGUAGES CXX)

find_package(galileo REQUIRED)
foreach(target core plugin_sdk legged qp mpc sim)
  if(NOT TARGET galileo::${target})
    message(FATAL_ERROR "find_package(galileo) gave no galileo::${target}")
  endif()
endforeach()

add_executable(stand stand.cpp)
target_link_libraries(stand PRIVATE galileo::sim)
