# avteleop: teleoperation of industrial robot arms with augmented virtuality and haptics.
cmake_minimum_required(VERSION 3.24)
project(avteleop VERSION 0.1.0 DESCRIPTION "AV + haptics teleoperation for robot arms" LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The layout of the build tree is part of the product: the README, the plugin host and the tests
# rely on it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(AVT_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/avteleop/plugins)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/third_party/cmake)
include(AvtModule)

option(AVT_BUILD_TESTS "Build the test suite" ON)
# The control period's sources at -O3 (core/control, core/kinematics): what the benchmarks and
# the real cell run. The sanitizer and fuzz builds turn it off: their speed is not measured, and
# under ASan with -O3 core/control took 272 compile-seconds, the most of any module (CI,
# 2026-12-21).
option(AVT_OPTIMIZE_HOT_PATHS "Compile the control period's sources at -O3" ON)

add_subdirectory(third_party)
add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(app)
add_subdirectory(bench)

if(AVT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# the libFuzzer targets: a clang build of their own (scripts/fuzz)
option(AVT_FUZZ "Build the libFuzzer targets (needs clang and libfuzzer-14-dev)" OFF)
if(AVT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
