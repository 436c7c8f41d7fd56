# avt::link: the seam between the two sites on a network — Eclipse Cyclone DDS (Debian
# cyclonedds-dev + cyclonedds-tools, installed by scripts/setup), the types compiled from IDL by
# idlc at build time. Optional: without Cyclone DDS the two-site programs are not built
# (configure says so); the one-process run needs none of it.
find_package(CycloneDDS 0.10 QUIET)
find_package(OpenSSL 3 QUIET COMPONENTS Crypto)
if(CycloneDDS_FOUND AND NOT OpenSSL_FOUND)
  message(STATUS "avteleop: OpenSSL (libssl-dev) not found: the link's security needs it; no two-site programs")
endif()
if(CycloneDDS_FOUND AND OpenSSL_FOUND)
  message(STATUS "avteleop: Cyclone DDS ${CycloneDDS_VERSION} found: building avt::link (the two-site programs)")
  idlc_generate(TARGET avt_link_idl FILES idl/ros2_msgs.idl idl/avteleop_msgs.idl
                INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl WARNINGS no-implicit-extensibility)
  avt_add_module(link SOURCES src/dds_link.cpp src/wire.cpp src/security.cpp
    PUBLIC_DEPS avt::cell avt::base
    PRIVATE_DEPS avt_link_idl CycloneDDS::ddsc OpenSSL::Crypto Threads::Threads ${CMAKE_DL_LIBS})
  target_include_directories(avt_link PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
  # the generated C is Cyclone's, not ours: no warnings of ours on it
  set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/ros2_msgs.c ${CMAKE_CURRENT_BINARY_DIR}/avteleop_msgs.c
                              PROPERTIES COMPILE_OPTIONS "-w")
else()
  message(STATUS "avteleop: Cyclone DDS not found (cyclonedds-dev, cyclonedds-tools): no two-site programs")
endif()
