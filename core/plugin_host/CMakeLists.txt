avt_add_module(plugin_host
  SOURCES src/plugin_library.cpp src/instance_host.cpp src/plugin_instance.cpp src/discovery.cpp
          src/cell_runtime.cpp src/conformance.cpp src/robot_model.cpp
  PUBLIC_DEPS avt::base avt::config avt::abi
  PRIVATE_DEPS avt::kinematics ${CMAKE_DL_LIBS})
