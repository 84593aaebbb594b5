# The examples built against an installed librspm through find_package (docs/c-api.md):
#   cmake -S rspm-c/examples/cmake -B build -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build
cmake_minimum_required(VERSION 3.16)
project(rspm_examples C CXX)

find_package(rspm 0.1 REQUIRED)

add_executable(closed_loop ../closed_loop.c)
target_link_libraries(closed_loop PRIVATE rspm::rspm)
set_target_properties(closed_loop PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)

add_executable(supervised_loop ../supervised_loop.cpp)
target_link_libraries(supervised_loop PRIVATE rspm::rspm_static)
set_target_properties(supervised_loop PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
