# org.avteleop.freenect: the Kinect v1 through libfreenect (Debian's libfreenect-dev, installed by
# scripts/setup). Built where pkg-config finds libfreenect; tested end to end through fakenect
# (libfreenect-bin's replay library) with a dump generated from the simulated scene.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(AVT_FREENECT QUIET IMPORTED_TARGET libfreenect)
endif()
if(AVT_FREENECT_FOUND)
  message(STATUS "avteleop: libfreenect ${AVT_FREENECT_VERSION} found: building org.avteleop.freenect")
  avteleop_add_plugin(avt_depth_freenect SOURCES freenect_depth_plugin.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
  target_link_libraries(avt_depth_freenect PRIVATE PkgConfig::AVT_FREENECT avt::vision avt::plugins_common Threads::Threads ${CMAKE_DL_LIBS})
  avt_set_warnings(avt_depth_freenect)
  install(TARGETS avt_depth_freenect LIBRARY DESTINATION lib/avteleop/plugins)
else()
  message(STATUS "avteleop: libfreenect not found (libfreenect-dev): the Kinect v1 plugin org.avteleop.freenect is not built")
endif()
