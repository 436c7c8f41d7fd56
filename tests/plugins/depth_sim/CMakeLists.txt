avt_add_test(test_depth_sim_plugin
  SOURCES test_depth_sim_plugin.cpp
  DEPS avt::plugin_host avt::vision avt::geometry avt::config)
add_dependencies(test_depth_sim_plugin avt_depth_sim)
