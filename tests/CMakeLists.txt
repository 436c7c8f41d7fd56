# The test suite mirrors the source tree: tests/<module>/ for core/<module>/, tests/app for app/.
# One doctest binary per module, registered with CTest as a whole.

add_library(avt_test_support STATIC support/main.cpp)
target_include_directories(avt_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(avt_test_support PUBLIC doctest::doctest avt::alloc_counter)
target_compile_definitions(avt_test_support PUBLIC
  AVT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AVT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  AVT_BINARY_DIR="${PROJECT_BINARY_DIR}")
avt_set_warnings(avt_test_support)

function(avt_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE avt_test_support ${ARG_DEPS})
  avt_set_warnings(${name})
  add_test(NAME ${name} COMMAND ${name})
endfunction()

add_subdirectory(base)
add_subdirectory(abi)
add_subdirectory(config)
add_subdirectory(kinematics)
add_subdirectory(geometry)
add_subdirectory(control)
add_subdirectory(safety)
add_subdirectory(haptics)
add_subdirectory(render)
add_subdirectory(xr)
add_subdirectory(vision)
add_subdirectory(pcd)
add_subdirectory(plugin_host)
add_subdirectory(cell)
add_subdirectory(link)
add_subdirectory(record)
add_subdirectory(treatment)
add_subdirectory(sdk)
add_subdirectory(plugins)
add_subdirectory(app)

# docs/ARCHITECTURE.md's module table against the CMake targets (and no cycle)
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME architecture COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-architecture ${PROJECT_SOURCE_DIR})
endif()
