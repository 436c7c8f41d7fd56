avt_add_module(cell
  SOURCES src/fault_injector.cpp src/kinematic_stage.cpp src/wrench_compensation.cpp src/period_record.cpp
          src/journal.cpp src/scripted_operator.cpp src/operator_site.cpp src/robot_site.cpp src/vision_runtime.cpp
  PUBLIC_DEPS avt::base avt::abi avt::config avt::kinematics avt::geometry avt::control avt::safety avt::haptics
              avt::vision avt::render avt::plugin_host Eigen3::Eigen Threads::Threads)
