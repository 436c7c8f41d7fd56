avt_add_module(control
  SOURCES src/task_priority_controller.cpp src/automatic_mode.cpp
  PUBLIC_DEPS avt::base avt::kinematics)
set_source_files_properties(src/task_priority_controller.cpp PROPERTIES COMPILE_OPTIONS "-O3")
