avt_add_test(test_cell
  SOURCES test_stages.cpp test_journal.cpp test_pipeline.cpp
  DEPS avt::cell)
# the pipeline tests run the product's plugins
add_dependencies(test_cell avt_controller_task_priority avt_robot_sim avt_wrench_sim avt_haptic_sim)
