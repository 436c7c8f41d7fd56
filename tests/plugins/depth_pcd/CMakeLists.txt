if(TARGET avt_depth_pcd)
  avt_add_test(test_depth_pcd_plugin
    SOURCES test_depth_pcd_plugin.cpp
    DEPS avt::plugin_host avt::pcd avt::vision avt::config)
  target_compile_definitions(test_depth_pcd_plugin PRIVATE AVT_EXECUTABLE="$<TARGET_FILE:avteleop>")
  add_dependencies(test_depth_pcd_plugin avt_depth_pcd avteleop)
endif()
