# The shaders of shaders/ compiled in as strings (re-generated when one changes).
set(AVT_SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
set(AVT_SHADER_FILES mesh.vert mesh.frag points.vert points.frag overlay.vert overlay.frag colormap.glsl
  depth.vert depth.frag splat.vert splat.frag)
set(shaders_header "// Generated from shaders/ by core/render/CMakeLists.txt: do not edit.\n#pragma once\nnamespace avt::render::shaders {\n")
foreach(file ${AVT_SHADER_FILES})
  file(READ ${AVT_SHADER_DIR}/${file} text)
  string(MAKE_C_IDENTIFIER ${file} name)
  string(APPEND shaders_header "inline constexpr char k_${name}[] = R\"avtglsl(${text})avtglsl\";\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AVT_SHADER_DIR}/${file})
endforeach()
string(APPEND shaders_header "}  // namespace avt::render::shaders\n")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/avt/render/shaders.h CONTENT "${shaders_header}" @ONLY)

avt_add_module(render
  SOURCES src/egl_context.cpp src/image.cpp src/colormap.cpp src/renderer.cpp src/cloud_splat.cpp src/camera.cpp src/depth_renderer.cpp
  PUBLIC_DEPS avt::base avt::geometry Eigen3::Eigen avt::third_party::epoxy Threads::Threads
  PRIVATE_DEPS avt::third_party::egl avt::third_party::stb)
target_include_directories(avt_render PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
