avt_add_test(test_haptics
  SOURCES test_feedback.cpp test_mapping.cpp test_proxy.cpp test_wall.cpp test_loop.cpp
  DEPS avt::haptics avt::geometry)
