avt_add_module(plot
  SOURCES src/plot.cpp
  PUBLIC_DEPS avt::base
  PRIVATE_DEPS avt::third_party::stb)
