avteleop_add_plugin(avt_wrench_sim SOURCES sim_wrench_plugin.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
target_link_libraries(avt_wrench_sim PRIVATE avt::kinematics avt::geometry avt::plugins_common)
avt_set_warnings(avt_wrench_sim)
install(TARGETS avt_wrench_sim LIBRARY DESTINATION lib/avteleop/plugins)
