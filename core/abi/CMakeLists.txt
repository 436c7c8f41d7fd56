# The plugin ABI: C headers only. Integrators get it through the installed SDK (avteleop::abi).
add_library(avt_abi INTERFACE)
add_library(avt::abi ALIAS avt_abi)
target_include_directories(avt_abi INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
set_target_properties(avt_abi PROPERTIES EXPORT_NAME abi)
install(TARGETS avt_abi EXPORT avteleopTargets)
install(DIRECTORY include/ DESTINATION include)
