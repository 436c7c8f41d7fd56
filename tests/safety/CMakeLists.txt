avt_add_test(test_safety
  SOURCES test_watchdog.cpp test_supervisor.cpp
  DEPS avt::safety)
