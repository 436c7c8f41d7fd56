avt_add_test(test_vision
  SOURCES test_depth_camera.cpp test_registration.cpp test_non_modelled.cpp
  DEPS avt::vision avt::render avt::geometry avt::kinematics)
