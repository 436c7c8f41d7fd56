# The plugin SDK: header-only C++ helpers over the ABI, the CMake function that builds a plugin
# file, and the package config that lets integrators build out of tree with find_package(avteleop).
add_library(avt_sdk INTERFACE)
add_library(avt::sdk ALIAS avt_sdk)
target_include_directories(avt_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(avt_sdk INTERFACE avt::abi)
target_compile_features(avt_sdk INTERFACE cxx_std_17)
set_target_properties(avt_sdk PROPERTIES EXPORT_NAME sdk)

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/AvteleopPlugin.cmake)

# the template an integrator copies, built here so that it never rots
avteleop_add_plugin(avt_template_robot SOURCES template/template_robot.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
avt_set_warnings(avt_template_robot)

# installation: headers, the targets, the package config, the plugin helper
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS avt_sdk EXPORT avteleopTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT avteleopTargets NAMESPACE avteleop:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avteleop)
file(STRINGS ${PROJECT_SOURCE_DIR}/core/abi/include/avt/abi/version.h _abi_major REGEX "define AVT_ABI_VERSION_MAJOR")
string(REGEX MATCH "[0-9]+" AVT_ABI_VERSION "${_abi_major}")
configure_package_config_file(cmake/avteleopConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/avteleopConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avteleop)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/avteleopConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/avteleopConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/avteleopConfigVersion.cmake
  cmake/AvteleopPlugin.cmake cmake/avteleop_plugin.map
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avteleop)
install(DIRECTORY template/ DESTINATION ${CMAKE_INSTALL_DATADIR}/avteleop/plugin-template)
install(TARGETS avt_template_robot LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/avteleop/plugins)
