# avt::pcd: PCD files through PCL's I/O (Debian's libpcl-dev, installed by scripts/setup), in one
# translation unit behind a PCL-free header. Optional: without PCL the recorder and the PCD
# replayer plugin are not built (configure says so).
find_package(PCL 1.10 QUIET COMPONENTS common io)
if(PCL_FOUND)
  message(STATUS "avteleop: PCL ${PCL_VERSION} I/O found: building avt::pcd (cloud recording, the PCD replayer)")
  avt_add_module(pcd SOURCES src/pcd_io.cpp PUBLIC_DEPS avt::vision PRIVATE_DEPS avt::base ${PCL_LIBRARIES})
  target_include_directories(avt_pcd SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  # GCC 12 warns inside PCL's and Eigen's own templates (-Warray-bounds on an SSE load): not ours
  set_source_files_properties(src/pcd_io.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
else()
  message(STATUS "avteleop: PCL I/O not found (libpcl-dev): no cloud recording, no PCD replayer")
endif()
