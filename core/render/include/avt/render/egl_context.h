// An OpenGL 3.3 core context with no window and no display: EGL on Mesa's surfaceless platform
// (llvmpipe when there is no GPU). Renders go into a framebuffer object (OffscreenTarget).
#pragma once

#include <memory>
#include <string>

namespace avt::render {

class EglContext {
 public:
  // Creates and makes current a GL 3.3 core context. Throws std::runtime_error saying which EGL
  // step failed (no EGL, no surfaceless platform, no GL 3.3 core) when it cannot.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void MakeCurrent();
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)", "4.5 (Core Profile) Mesa 22.3.6".
  const std::string& renderer() const { return renderer_; }
  const std::string& version() const { return version_; }
  // The native handles, for an API that shares the context (OpenXR's XR_MNDX_egl_enable):
  // EGLDisplay, EGLConfig (null: EGL_NO_CONFIG_KHR, a context without a config) and EGLContext.
  void* native_display() const;
  void* native_config() const;
  void* native_context() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string renderer_, version_;
};

}  // namespace avt::render
