avteleop_add_plugin(avt_robot_sim SOURCES sim_robot_plugin.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
target_link_libraries(avt_robot_sim PRIVATE avt::kinematics avt::plugins_common)
avt_set_warnings(avt_robot_sim)
install(TARGETS avt_robot_sim LIBRARY DESTINATION lib/avteleop/plugins)
