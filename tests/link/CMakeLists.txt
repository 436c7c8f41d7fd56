if(TARGET avt_link)
  find_package(CycloneDDS 0.10 QUIET)
  avt_add_test(test_link SOURCES test_dds_link.cpp test_wire.cpp test_security.cpp DEPS avt::link CycloneDDS::ddsc)
  # the wire conversions are private to avt::link: the test reads them from the source and the
  # generated types' headers from the build
  target_include_directories(test_link PRIVATE ${PROJECT_SOURCE_DIR}/core/link/src ${PROJECT_BINARY_DIR}/core/link)
  # the station of the cross-process test, in a process of its own
  add_executable(test_link_peer link_station_peer.cpp)
  target_link_libraries(test_link_peer PRIVATE avt::link)
  avt_set_warnings(test_link_peer)
  add_dependencies(test_link test_link_peer)
  # the security tests' intruders (tests/app/test_link_security.cpp): a participant publishing
  # operator commands with no, foreign or too few credentials, and the access control plugin of
  # a DDS that ignores its own permissions
  add_executable(link_intruder link_intruder.cpp)
  target_link_libraries(link_intruder PRIVATE avt::link CycloneDDS::ddsc)
  target_include_directories(link_intruder PRIVATE ${PROJECT_SOURCE_DIR}/core/link/src ${PROJECT_BINARY_DIR}/core/link)
  avt_set_warnings(link_intruder)
  add_library(rogue_access_control MODULE rogue_access_control.c)
  target_link_libraries(rogue_access_control PRIVATE CycloneDDS::ddsc ${CMAKE_DL_LIBS})
  set_target_properties(rogue_access_control PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  # the independent peer: eProsima Fast DDS (ROS 2's default middleware), our topics read and
  # written with its own CDR code (tests/app/test_fastdds.cpp)
  find_package(fastrtps 2.9 QUIET)
  if(fastrtps_FOUND)
    add_executable(fastdds_peer fastdds_peer.cpp)
    target_link_libraries(fastdds_peer PRIVATE fastrtps)
    avt_set_warnings(fastdds_peer)
  else()
    message(STATUS "avteleop: Fast DDS (libfastrtps-dev) not found: no interop test with it")
  endif()
endif()

# avt-wire: delay, jitter, reordering and loss between two network namespaces, in user space
# (the kernel has no netem). A tool of the tests (tests/app/test_sites.cpp); root to run.
add_executable(avt-wire avt_wire.cpp)
avt_set_warnings(avt-wire)
