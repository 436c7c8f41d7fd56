# org.avteleop.openhaptics against a fake HD library (the SDK is not in Debian): the same plugin
# source, the HD calls answered by a simulated device.
add_library(avt_fake_hd SHARED fake_hd.cpp)
set_target_properties(avt_fake_hd PROPERTIES OUTPUT_NAME HD LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fake_sdk)
target_include_directories(avt_fake_hd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fake_sdk/include)
target_link_libraries(avt_fake_hd PRIVATE Threads::Threads)

set(AVT_FAKE_OH_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
avt_add_openhaptics_plugin(avt_haptic_openhaptics_fake ${CMAKE_CURRENT_SOURCE_DIR}/fake_sdk/include avt_fake_hd
  ${AVT_FAKE_OH_PLUGIN_DIR})

avt_add_test(test_openhaptics_plugin
  SOURCES test_openhaptics_plugin.cpp
  DEPS avt::plugin_host avt_fake_hd)
add_dependencies(test_openhaptics_plugin avt_haptic_openhaptics_fake)
target_compile_definitions(test_openhaptics_plugin PRIVATE
  AVT_FAKE_OH_PLUGIN="${AVT_FAKE_OH_PLUGIN_DIR}/avt_haptic_openhaptics_fake.so")
