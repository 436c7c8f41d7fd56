avt_add_module(vision
  SOURCES src/depth_camera.cpp src/cloud.cpp src/registration.cpp src/non_modelled.cpp src/cell_vision.cpp
  PUBLIC_DEPS avt::base avt::geometry Eigen3::Eigen Threads::Threads)
