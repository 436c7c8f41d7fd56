avt_add_module(haptics
  SOURCES src/feedback.cpp src/proxy.cpp src/passivity.cpp src/mapping.cpp src/haptic_renderer.cpp src/simulated_stylus.cpp src/haptic_loop.cpp
  PUBLIC_DEPS avt::base avt::geometry Eigen3::Eigen Threads::Threads)
