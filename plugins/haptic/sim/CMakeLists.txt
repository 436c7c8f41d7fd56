avteleop_add_plugin(avt_haptic_sim SOURCES sim_haptic_plugin.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
target_link_libraries(avt_haptic_sim PRIVATE avt::haptics)
avt_set_warnings(avt_haptic_sim)
install(TARGETS avt_haptic_sim LIBRARY DESTINATION lib/avteleop/plugins)
