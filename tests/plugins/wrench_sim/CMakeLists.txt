avt_add_test(test_wrench_sim_plugin
  SOURCES test_wrench_sim_plugin.cpp
  DEPS avt::plugin_host avt::kinematics avt::config)
add_dependencies(test_wrench_sim_plugin avt_wrench_sim)
add_test(NAME wrench_sim_conformance
  COMMAND avteleop plugins check ${AVT_PLUGIN_OUTPUT_DIR}/avt_wrench_sim.so
          --params ${PROJECT_SOURCE_DIR}/plugins/wrench/sim/check_params.toml)
