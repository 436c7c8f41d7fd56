avt_add_test(test_controller_task_priority_plugin
  SOURCES test_task_priority_plugin.cpp
  DEPS avt::plugin_host avt::kinematics avt::geometry avt::control)
target_include_directories(test_controller_task_priority_plugin PRIVATE ${PROJECT_SOURCE_DIR}/tests/control)
add_dependencies(test_controller_task_priority_plugin avt_controller_task_priority avt_template_robot
  avt_robot_sim avt_wrench_sim avt_haptic_sim)
add_test(NAME controller_task_priority_conformance
  COMMAND avteleop plugins check ${AVT_PLUGIN_OUTPUT_DIR}/avt_controller_task_priority.so
          --params ${PROJECT_SOURCE_DIR}/plugins/controller/task_priority/check_params.toml)
add_test(NAME robot_sim_conformance
  COMMAND avteleop plugins check ${AVT_PLUGIN_OUTPUT_DIR}/avt_robot_sim.so
          --params ${PROJECT_SOURCE_DIR}/plugins/robot/sim/check_params.toml)
add_test(NAME haptic_sim_conformance
  COMMAND avteleop plugins check ${AVT_PLUGIN_OUTPUT_DIR}/avt_haptic_sim.so)
