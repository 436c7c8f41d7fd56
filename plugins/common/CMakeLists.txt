# Helpers shared by the plugins of this tree (not part of the installed SDK: they need avteleop's
# own libraries, which an out-of-tree plugin does not link).
add_library(avt_plugins_common INTERFACE)
add_library(avt::plugins_common ALIAS avt_plugins_common)
target_include_directories(avt_plugins_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avt_plugins_common INTERFACE avt::kinematics avt::sdk)
