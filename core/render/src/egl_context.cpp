#include "avt/render/egl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>

#include <stdexcept>

namespace avt::render {

struct EglContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  EGLConfig config = EGL_NO_CONFIG_KHR;
};

namespace {
std::runtime_error Fail(const char* step) {
  char text[160];
  std::snprintf(text, sizeof text, "offscreen rendering: %s failed (EGL error 0x%04x)", step, eglGetError());
  return std::runtime_error(text);
}
}  // namespace

EglContext::EglContext() : impl_(std::make_unique<Impl>()) {
  if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) {
    throw std::runtime_error("offscreen rendering: EGL has no surfaceless platform (EGL_MESA_platform_surfaceless); "
                             "install Mesa's EGL (libegl-mesa0)");
  }
  impl_->display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (impl_->display == EGL_NO_DISPLAY) throw Fail("the surfaceless EGL platform (Mesa)");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(impl_->display, &major, &minor)) throw Fail("eglInitialize");
  if (!eglBindAPI(EGL_OPENGL_API)) throw Fail("eglBindAPI(OpenGL)");
  // no surface is ever made: a context without a config when EGL allows it, else any GL config
  EGLConfig config = EGL_NO_CONFIG_KHR;
  if (!epoxy_has_egl_extension(impl_->display, "EGL_KHR_no_config_context")) {
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint count = 0;
    if (!eglChooseConfig(impl_->display, config_attributes, &config, 1, &count) || count < 1) {
      throw Fail("eglChooseConfig");
    }
  }
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
  impl_->config = config;
  impl_->context = eglCreateContext(impl_->display, config, EGL_NO_CONTEXT, context_attributes);
  if (impl_->context == EGL_NO_CONTEXT) throw Fail("creating a GL 3.3 core context");
  MakeCurrent();
  renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  version_ = reinterpret_cast<const char*>(glGetString(GL_VERSION));
}

EglContext::~EglContext() {
  if (impl_->display != EGL_NO_DISPLAY) {
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (impl_->context != EGL_NO_CONTEXT) eglDestroyContext(impl_->display, impl_->context);
    eglTerminate(impl_->display);
  }
}

void* EglContext::native_display() const { return impl_->display; }
void* EglContext::native_config() const { return impl_->config; }
void* EglContext::native_context() const { return impl_->context; }

void EglContext::MakeCurrent() {
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context)) throw Fail("eglMakeCurrent");
}

}  // namespace avt::render
