avt_add_module(control
  SOURCES src/task_priority_controller.cpp src/automatic_mode.cpp
  PUBLIC_DEPS avt::base avt::kinematics)
# The control period's code at -O3: 7 960 instructions a step where -O2 gave 9 230 (callgrind,
# docs/BENCHMARKS.md); the rest of the project stays at the build type's level
if(AVT_OPTIMIZE_HOT_PATHS)
  set_source_files_properties(src/task_priority_controller.cpp PROPERTIES COMPILE_OPTIONS "-O3")
endif()
