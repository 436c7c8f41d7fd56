# org.avteleop.freenect end to end: a dump generated from the simulated scene, replayed through
# libfreenect's own replay library (fakenect, libfreenect-bin), which the test loads before the
# plugin so that the plugin's libfreenect.so.0.5 binds to it.
if(TARGET avt_depth_freenect)
  find_library(AVT_FAKENECT_LIBRARY NAMES libfreenect.so.0.5 freenect
    PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/fakenect /usr/lib/fakenect /usr/local/lib/fakenect NO_DEFAULT_PATH)
  if(AVT_FAKENECT_LIBRARY)
    avt_add_test(test_depth_freenect_plugin
      SOURCES test_depth_freenect_plugin.cpp
      DEPS avt::plugin_host avt::vision avt::render avt::geometry avt::config ${CMAKE_DL_LIBS})
    target_include_directories(test_depth_freenect_plugin PRIVATE ${PROJECT_SOURCE_DIR}/plugins/depth/freenect)
    target_compile_definitions(test_depth_freenect_plugin PRIVATE AVT_FAKENECT_LIBRARY="${AVT_FAKENECT_LIBRARY}"
      AVT_EXECUTABLE="$<TARGET_FILE:avteleop>")
    add_dependencies(test_depth_freenect_plugin avt_depth_freenect avteleop)
  else()
    message(STATUS "avteleop: fakenect (libfreenect-bin) not found: org.avteleop.freenect is built but not tested")
  endif()
endif()
