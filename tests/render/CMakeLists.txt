avt_add_test(test_render
  SOURCES test_renderer.cpp
  DEPS avt::render avt::safety)
