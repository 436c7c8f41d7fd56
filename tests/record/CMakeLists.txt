avt_add_test(test_mcap
  SOURCES test_mcap.cpp
  DEPS avt::record avt::mcap)

# The recording read by an implementation nobody here wrote: the reference TypeScript reader
# @mcap/core (npm, installed into the build tree by the test), plus a killed run recovered and a
# run recording onto a full filesystem. Skipped (exit 77, shown as skipped) when node or the npm
# registry is not there — the script says which.
find_program(AVT_NODE node)
add_test(NAME recording COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/recording_test.sh
         $<TARGET_FILE:avteleop> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(recording PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 600)
