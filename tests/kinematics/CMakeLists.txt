avt_add_test(test_kinematics
  SOURCES test_forward_kinematics.cpp test_jacobians.cpp test_bad_urdf.cpp test_ik.cpp test_packages.cpp
  DEPS avt::kinematics)
