configure_file(src/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/avt/base/version.h @ONLY)
avt_add_module(base SOURCES src/error.cpp src/input_file.cpp)
target_include_directories(avt_base PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
