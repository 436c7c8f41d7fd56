avt_add_module(safety
  SOURCES src/watchdog.cpp src/supervisor.cpp
  PUBLIC_DEPS avt::base Eigen3::Eigen)
