# org.avteleop.pcd: recorded depth frames (PCD, through avt::pcd) replayed as a depth camera.
if(TARGET avt_pcd)
  avteleop_add_plugin(avt_depth_pcd SOURCES pcd_depth_plugin.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
  target_link_libraries(avt_depth_pcd PRIVATE avt::pcd avt::vision avt::plugins_common)
  avt_set_warnings(avt_depth_pcd)
  install(TARGETS avt_depth_pcd LIBRARY DESTINATION lib/avteleop/plugins)
endif()
