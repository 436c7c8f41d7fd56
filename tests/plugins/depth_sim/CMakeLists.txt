avt_add_test(test_depth_sim_plugin
  SOURCES test_depth_sim_plugin.cpp
  DEPS avt::plugin_host avt::vision avt::geometry avt::config)
add_dependencies(test_depth_sim_plugin avt_depth_sim)
add_test(NAME depth_sim_conformance
  COMMAND avteleop plugins check ${AVT_PLUGIN_OUTPUT_DIR}/avt_depth_sim.so
          --params ${PROJECT_SOURCE_DIR}/plugins/depth/sim/check_params.toml)
