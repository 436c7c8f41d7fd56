avteleop_add_plugin(avt_depth_sim SOURCES sim_depth_plugin.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
target_link_libraries(avt_depth_sim PRIVATE avt::vision avt::render avt::kinematics avt::plugins_common)
avt_set_warnings(avt_depth_sim)
install(TARGETS avt_depth_sim LIBRARY DESTINATION lib/avteleop/plugins)
