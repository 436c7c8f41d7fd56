# An integrator's plugin set in C — a robot, an F/T sensor and a controller in one file — built
# out of tree against an installed avteleop (tests/sdk/out_of_tree_plugin.sh builds and runs it).
cmake_minimum_required(VERSION 3.16)
project(c_plugin_set LANGUAGES C CXX)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)

find_package(avteleop 0.1 REQUIRED)
avteleop_add_plugin(c_plugin_set SOURCES c_plugin_set.c)
target_compile_options(c_plugin_set PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(c_plugin_set PRIVATE m)
