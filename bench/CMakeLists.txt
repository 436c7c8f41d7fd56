# Measurement tools: the allocation counter shared with the tests, and avteleop-bench, which
# prints the figures recorded in docs/BENCHMARKS.md. Performance claims live here, never in
# timed unit tests.
add_library(avt_alloc_counter STATIC alloc_counter/alloc_counter.cpp)
add_library(avt::alloc_counter ALIAS avt_alloc_counter)
target_include_directories(avt_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter/include)
avt_set_warnings(avt_alloc_counter)

option(AVT_BUILD_BENCH "Build avteleop-bench (PCL and Open3D peers: slow to compile)" ON)
if(AVT_BUILD_BENCH)
add_executable(avteleop-bench src/main.cpp src/bench_kinematics.cpp src/bench_controller.cpp src/bench_distance.cpp src/bench_haptics.cpp src/bench_render.cpp src/bench_render_xr.cpp src/bench_registration.cpp src/bench_cell.cpp src/bench_link.cpp src/bench_rsi.cpp src/bench_wakeup.cpp src/bench_record.cpp src/bench_treatment.cpp pcl/pcl_peers.cpp
  open3d/open3d_peers.cpp)
# PCL (Debian's libpcl-dev, installed by scripts/setup) for the registration peers: one translation
# unit includes it (pcl/pcl_peers.cpp); without it the benchmark runs ours alone and says so.
find_package(PCL 1.10 QUIET COMPONENTS common kdtree search features registration)
if(PCL_FOUND)
  # GCC 12 warns inside PCL's and Eigen's own templates (-Warray-bounds on an SSE load): not ours
  set_source_files_properties(pcl/pcl_peers.cpp PROPERTIES COMPILE_DEFINITIONS AVT_HAVE_PCL=1
                              COMPILE_OPTIONS "-Wno-array-bounds")
  target_include_directories(avteleop-bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(avteleop-bench PRIVATE ${PCL_LIBRARIES})
  message(STATUS "avteleop-bench: PCL ${PCL_VERSION} found, the registration benchmark runs PCL's ICP beside ours")
else()
  message(STATUS "avteleop-bench: PCL not found (libpcl-dev): the registration benchmark runs without PCL's ICP")
endif()
# Open3D (Debian's libopen3d-dev) as the second peer, in its own translation unit
find_package(Open3D QUIET)
if(Open3D_FOUND)
  set_source_files_properties(open3d/open3d_peers.cpp PROPERTIES COMPILE_DEFINITIONS AVT_HAVE_OPEN3D=1
                              COMPILE_OPTIONS "-Wno-array-bounds")
  target_link_libraries(avteleop-bench PRIVATE Open3D::Open3D)
  message(STATUS "avteleop-bench: Open3D ${Open3D_VERSION} found, the registration benchmark runs Open3D's ICP too")
else()
  message(STATUS "avteleop-bench: Open3D not found (libopen3d-dev): the registration benchmark runs without it")
endif()
target_link_libraries(avteleop-bench PRIVATE avt::kinematics avt::control avt::geometry avt::config avt::haptics avt::app avt::xr avt::vision avt::alloc_counter avt::kuka_rsi_protocol)
if(TARGET avt_link)  # the two sites' link (Cyclone DDS)
  target_link_libraries(avteleop-bench PRIVATE avt::link)
  target_compile_definitions(avteleop-bench PRIVATE AVT_HAVE_DDS=1)
endif()
target_compile_definitions(avteleop-bench PRIVATE AVT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
avt_set_warnings(avteleop-bench)
endif()
