add_test(NAME sdk_out_of_tree_plugin
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_plugin.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out_of_tree)
set_tests_properties(sdk_out_of_tree_plugin PROPERTIES TIMEOUT 300)
