avt_add_test(test_wrench_sim_plugin
  SOURCES test_wrench_sim_plugin.cpp
  DEPS avt::plugin_host avt::kinematics avt::config)
add_dependencies(test_wrench_sim_plugin avt_wrench_sim)
