avt_add_module(plugin_host
  SOURCES src/plugin_library.cpp src/instance_host.cpp src/plugin_instance.cpp src/discovery.cpp
          src/cell_runtime.cpp src/conformance.cpp
  PUBLIC_DEPS avt::base avt::config avt::abi
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
# where the build puts plugins: the first place the host looks
target_compile_definitions(avt_plugin_host PRIVATE AVT_BUILD_PLUGIN_DIR="${AVT_PLUGIN_OUTPUT_DIR}")
