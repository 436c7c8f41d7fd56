avt_add_test(test_control
  SOURCES test_levels.cpp test_approach.cpp test_weak_points.cpp test_automatic_mode.cpp
  DEPS avt::control avt::geometry)
