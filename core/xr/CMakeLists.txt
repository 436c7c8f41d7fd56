# avt::xr: the headset through OpenXR (Debian's Khronos loader, any runtime: Monado, SteamVR) on
# the host's OpenGL context, EGL or GLX; the geometry of its views (no runtime needed). No other
# module: the app hands it a context and draws into what it binds.
avt_add_module(xr
  SOURCES src/headset.cpp src/view.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS avt::third_party::openxr avt::third_party::epoxy avt::third_party::egl)
# OpenXR's idiom, `XrFoo foo{XR_TYPE_FOO};` (the type, every other member zero), is what
# -Wmissing-field-initializers warns about
target_compile_options(avt_xr PRIVATE -Wno-missing-field-initializers)
