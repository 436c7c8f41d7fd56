avt_add_module(config
  SOURCES src/document.cpp src/cell_config.cpp src/scenario_config.cpp
  PUBLIC_DEPS avt::base tomlplusplus::tomlplusplus)
# The build knows where its own source assets are; an installed copy sets AVT_ASSETS_DIR.
target_compile_definitions(avt_config PRIVATE AVT_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
