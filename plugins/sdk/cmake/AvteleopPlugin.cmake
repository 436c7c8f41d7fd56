# avteleop_add_plugin(<target> SOURCES <files>... [OUTPUT_DIRECTORY <dir>])
#
# Builds a plugin file: a shared module named <target>.so that exports only `avt_plugin_entry`,
# linked with the SDK (avteleop::sdk). Used in the avteleop tree and by out-of-tree plugins
# through find_package(avteleop).
function(avteleop_add_plugin target)
  set(map "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/avteleop_plugin.map")
  cmake_parse_arguments(ARG "" "OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET avteleop::sdk)
    target_link_libraries(${target} PRIVATE avteleop::sdk)
  else()
    target_link_libraries(${target} PRIVATE avt::sdk)
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LINK_DEPENDS "${map}")
  target_link_options(${target} PRIVATE "-Wl,--version-script=${map}" "-Wl,--no-undefined")
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${ARG_OUTPUT_DIRECTORY}")
  endif()
endfunction()
