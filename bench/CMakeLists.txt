# Measurement tools: the allocation counter shared with the tests, and avteleop-bench, which
# prints the figures recorded in docs/BENCHMARKS.md. Performance claims live here, never in
# timed unit tests.
add_library(avt_alloc_counter STATIC alloc_counter/alloc_counter.cpp)
add_library(avt::alloc_counter ALIAS avt_alloc_counter)
target_include_directories(avt_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter/include)
avt_set_warnings(avt_alloc_counter)

add_executable(avteleop-bench src/main.cpp src/bench_kinematics.cpp src/bench_controller.cpp src/bench_distance.cpp src/bench_haptics.cpp src/bench_render.cpp src/bench_registration.cpp)
target_link_libraries(avteleop-bench PRIVATE avt::kinematics avt::control avt::geometry avt::config avt::haptics avt::app avt::vision avt::alloc_counter)
target_compile_definitions(avteleop-bench PRIVATE AVT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
avt_set_warnings(avteleop-bench)
