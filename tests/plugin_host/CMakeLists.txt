# Test plugin files: test_plugin.c built once clean and once per fault, into their own folder
# (not the product's plugin folder).
set(AVT_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
set(faults "" WRONG_MAJOR MINOR_NEWER NULL_UPDATE ENTRY_INIT PLUGIN_INIT OVERRUN UPDATE_ERROR
           NAN_STATE STATE_FAULT ACTIVATE_HANG NULL_EXTENSION NO_ENTRY LEAKY SLEEP_UPDATE SLOW_READ
           SLOW_STEP STEP_NOT_READY STEP_ENDED ACCEPTS_ANY)
set(test_plugin_targets)
foreach(fault IN LISTS faults)
  if(fault STREQUAL "")
    set(name test_plugin_good)
  else()
    string(TOLOWER ${fault} lower)
    set(name test_plugin_${lower})
  endif()
  avteleop_add_plugin(${name} SOURCES plugins/test_plugin.c OUTPUT_DIRECTORY ${AVT_TEST_PLUGIN_DIR})
  set_target_properties(${name} PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(${name} PRIVATE -Wall -Wextra -pedantic -Werror)
  target_link_libraries(${name} PRIVATE m)
  if(NOT fault STREQUAL "")
    target_compile_definitions(${name} PRIVATE AVT_TEST_FAULT_${fault})
  endif()
  list(APPEND test_plugin_targets ${name})
endforeach()

avt_add_test(test_plugin_host
  SOURCES test_plugin_library.cpp test_cell_runtime.cpp test_template_and_sdk.cpp
  DEPS avt::plugin_host)
add_dependencies(test_plugin_host ${test_plugin_targets} avt_template_robot)
target_compile_definitions(test_plugin_host PRIVATE
  AVT_TEST_PLUGIN_DIR="${AVT_TEST_PLUGIN_DIR}"
  AVT_PRODUCT_PLUGIN_DIR="${AVT_PLUGIN_OUTPUT_DIR}")

# 1000 load/run/unload cycles under LeakSanitizer; no allocation counter here (both replace malloc)
add_executable(test_plugin_leaks test_leaks.cpp)
target_link_libraries(test_plugin_leaks PRIVATE avt::plugin_host)
target_compile_options(test_plugin_leaks PRIVATE -fsanitize=leak)
target_link_options(test_plugin_leaks PRIVATE -fsanitize=leak)
target_compile_definitions(test_plugin_leaks PRIVATE
  AVT_TEST_PLUGIN_DIR="${AVT_TEST_PLUGIN_DIR}" AVT_PRODUCT_PLUGIN_DIR="${AVT_PLUGIN_OUTPUT_DIR}")
avt_set_warnings(test_plugin_leaks)
add_dependencies(test_plugin_leaks ${test_plugin_targets} avt_template_robot)
add_test(NAME test_plugin_leaks COMMAND test_plugin_leaks)
set_tests_properties(test_plugin_leaks PROPERTIES ENVIRONMENT "LSAN_OPTIONS=exitcode=23")
# the detector is live: a plugin that leaks fails the same run
add_test(NAME test_plugin_leaks_detector_is_live COMMAND test_plugin_leaks --leaky)
set_tests_properties(test_plugin_leaks_detector_is_live PROPERTIES
  ENVIRONMENT "LSAN_OPTIONS=exitcode=23" PASS_REGULAR_EXPRESSION "LeakSanitizer: detected memory leaks")
