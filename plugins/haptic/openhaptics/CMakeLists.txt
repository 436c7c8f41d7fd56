# org.avteleop.openhaptics: the Phantom Omni / Touch through 3D Systems' OpenHaptics HD API.
# OpenHaptics is not in Debian (it is a download from 3D Systems); we build the plugin only where
# the SDK is installed and say so at configure time when it is not. Its installer sets OH_SDK_BASE;
# OPENHAPTICS_ROOT (environment or CMake variable) works too.
find_path(AVT_OPENHAPTICS_INCLUDE_DIR HD/hd.h
  HINTS ${OPENHAPTICS_ROOT} ENV OPENHAPTICS_ROOT ENV OH_SDK_BASE PATH_SUFFIXES include)
find_library(AVT_OPENHAPTICS_HD_LIBRARY NAMES HD
  HINTS ${OPENHAPTICS_ROOT} ENV OPENHAPTICS_ROOT ENV OH_SDK_BASE PATH_SUFFIXES lib lib64)

# The plugin target against an HD API (the real SDK, or the tests' protocol-level fake).
function(avt_add_openhaptics_plugin target include_dir library output_dir)
  avteleop_add_plugin(${target} SOURCES ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/openhaptics_plugin.cpp
    OUTPUT_DIRECTORY ${output_dir})
  target_include_directories(${target} PRIVATE ${include_dir})
  target_link_libraries(${target} PRIVATE ${library} avt::base)
  avt_set_warnings(${target})
endfunction()

if(AVT_OPENHAPTICS_INCLUDE_DIR AND AVT_OPENHAPTICS_HD_LIBRARY)
  message(STATUS "avteleop: OpenHaptics found (${AVT_OPENHAPTICS_HD_LIBRARY}): building org.avteleop.openhaptics")
  avt_add_openhaptics_plugin(avt_haptic_openhaptics ${AVT_OPENHAPTICS_INCLUDE_DIR} ${AVT_OPENHAPTICS_HD_LIBRARY}
    ${AVT_PLUGIN_OUTPUT_DIR})
  install(TARGETS avt_haptic_openhaptics LIBRARY DESTINATION lib/avteleop/plugins)
else()
  message(STATUS "avteleop: OpenHaptics (HD API) not found -- it is not in Debian: the Phantom Omni / Touch "
                 "plugin org.avteleop.openhaptics is not built. Install the SDK and set OH_SDK_BASE to build it. "
                 "(tests/plugins/haptic_openhaptics builds it against a fake HD library to test it anyway.)")
endif()
