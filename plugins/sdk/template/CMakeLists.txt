# An avteleop plugin, built out of tree against an installed avteleop:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<avteleop install prefix>
#   cmake --build build
# The plugin file is build/template_robot.so; put it in a folder of AVT_PLUGIN_PATH.
cmake_minimum_required(VERSION 3.16)
project(template_robot_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(avteleop 0.1 REQUIRED)
avteleop_add_plugin(template_robot SOURCES template_robot.cpp)
install(TARGETS template_robot LIBRARY DESTINATION lib/avteleop/plugins)
