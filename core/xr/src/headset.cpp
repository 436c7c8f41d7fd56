#include "avt/xr/headset.h"

// the platform types OpenXR's GL bindings name, through libepoxy (EGL and GLX alike)
#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <epoxy/glx.h>
#define XR_USE_GRAPHICS_API_OPENGL
#define XR_USE_PLATFORM_EGL
#define XR_USE_PLATFORM_XLIB
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>
#include <openxr/openxr_reflection.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>

namespace avt::xr {

const char* SessionStateName(SessionState s) {
  switch (s) {
    case SessionState::kIdle: return "IDLE";
    case SessionState::kReady: return "READY";
    case SessionState::kSynchronized: return "SYNCHRONIZED";
    case SessionState::kVisible: return "VISIBLE";
    case SessionState::kFocused: return "FOCUSED";
    case SessionState::kStopping: return "STOPPING";
    case SessionState::kLossPending: return "LOSS_PENDING";
    case SessionState::kExiting: return "EXITING";
    default: return "UNKNOWN";
  }
}

namespace {

constexpr const char* kValidationLayer = "XR_APILAYER_LUNARG_core_validation";

// The result's name from the headers' reflection table (no instance needed: xrResultToString
// wants one, and the failures worth naming come before there is one).
std::string ResultName(XrResult r) {
  switch (r) {
#define AVT_XR_RESULT_CASE(name, value) \
  case name: return #name;
    XR_LIST_ENUM_XrResult(AVT_XR_RESULT_CASE)
#undef AVT_XR_RESULT_CASE
    default: return "XrResult " + std::to_string(static_cast<int>(r));
  }
}

SessionState FromXr(XrSessionState s) {
  switch (s) {
    case XR_SESSION_STATE_IDLE: return SessionState::kIdle;
    case XR_SESSION_STATE_READY: return SessionState::kReady;
    case XR_SESSION_STATE_SYNCHRONIZED: return SessionState::kSynchronized;
    case XR_SESSION_STATE_VISIBLE: return SessionState::kVisible;
    case XR_SESSION_STATE_FOCUSED: return SessionState::kFocused;
    case XR_SESSION_STATE_STOPPING: return SessionState::kStopping;
    case XR_SESSION_STATE_LOSS_PENDING: return SessionState::kLossPending;
    case XR_SESSION_STATE_EXITING: return SessionState::kExiting;
    default: return SessionState::kUnknown;
  }
}

Eigen::Isometry3d ToIsometry(const XrPosef& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

XrPosef ToPose(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  XrPosef p{};
  p.orientation = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()), static_cast<float>(q.w())};
  p.position = {static_cast<float>(X.translation().x()), static_cast<float>(X.translation().y()),
                static_cast<float>(X.translation().z())};
  return p;
}

// The loader prints its search for a runtime on stderr (five lines when there is none): kept off
// the terminal while `f` runs.
template <typename F>
XrResult Quietly(F f) {
  std::fflush(stderr);
  const int saved = dup(2), null = open("/dev/null", O_WRONLY);
  if (saved >= 0 && null >= 0) dup2(null, 2);
  const XrResult r = f();
  if (saved >= 0) {
    dup2(saved, 2);
    close(saved);
  }
  if (null >= 0) close(null);
  return r;
}

struct Swapchain {
  XrSwapchain handle = XR_NULL_HANDLE;
  int width = 0, height = 0;
  std::vector<XrSwapchainImageOpenGLKHR> images;
  uint32_t acquired = 0;
};

}  // namespace

struct Headset::Impl {
  HeadsetOptions options;
  XrInstance instance = XR_NULL_HANDLE;
  XrDebugUtilsMessengerEXT messenger = XR_NULL_HANDLE;
  PFN_xrDestroyDebugUtilsMessengerEXT destroy_messenger = nullptr;
  XrSystemId system = XR_NULL_SYSTEM_ID;
  XrSession session = XR_NULL_HANDLE;
  XrSpace local = XR_NULL_HANDLE, view_space = XR_NULL_HANDLE;
  std::string runtime_name, system_name;
  bool has_depth_extension = false, validation = false;
  int recommended_w = 0, recommended_h = 0, max_w = 0, max_h = 0;
  int64_t colour_format = 0, depth_format = 0;
  std::array<Swapchain, 2> colour, depth;
  Swapchain panel;
  unsigned fbo = 0;
  SessionState state = SessionState::kUnknown;
  bool begun = false;
  std::string ended;
  XrFrameState frame_state{};
  std::array<XrView, 2> views{};
  std::array<XrCompositionLayerProjectionView, 2> projection_views{};
  std::array<XrCompositionLayerDepthInfoKHR, 2> depth_infos{};
  XrPosef panel_pose{{0, 0, 0, 1}, {0, -0.3f, -0.6f}};
  XrExtent2Df panel_size{0.5f, 0.25f};
  int64_t last_display_time = 0;
  int fail_after = -1;
  HeadsetStats stats;
  DebugMessages messages;

  void Check(XrResult r, const char* call) const {
    if (XR_FAILED(r)) throw XrError(std::string(call) + ": " + ResultName(r), static_cast<int>(r));
  }
  template <typename P>
  P Proc(const char* name) const {
    PFN_xrVoidFunction f = nullptr;
    Check(xrGetInstanceProcAddr(instance, name, &f), name);
    return reinterpret_cast<P>(f);
  }

  static XrBool32 XRAPI_CALL OnMessage(XrDebugUtilsMessageSeverityFlagsEXT severity, XrDebugUtilsMessageTypeFlagsEXT,
                                       const XrDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* m = static_cast<DebugMessages*>(user);
    std::string text = std::string(data->functionName ? data->functionName : "") + ": " +
                       (data->message ? data->message : "") +
                       (data->messageId ? std::string(" [") + data->messageId + "]" : std::string());
    if (severity & XR_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
      if (m->errors++ == 0) m->first_error = text;
      std::fprintf(stderr, "[xr] validation error: %s\n", text.c_str());
    } else if (severity & XR_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
      if (m->warnings++ == 0) m->first_warning = text;
    } else {
      ++m->infos;
    }
    return XR_FALSE;
  }

  void CreateInstance();
  void CreateSession();
  void DestroySession();
  Swapchain MakeSwapchain(int64_t format, uint64_t usage, int w, int h, const char* what);
  void BindImages(const Swapchain& colour_chain, const Swapchain* depth_chain);
  void Acquire(Swapchain& s);  // acquired and waited for
  void Release(const Swapchain& s);
  void OnState(XrSessionState s);
};

void Headset::Impl::CreateInstance() {
  uint32_t count = 0;
  XrResult r = Quietly([&] { return xrEnumerateInstanceExtensionProperties(nullptr, 0, &count, nullptr); });
  if (XR_FAILED(r)) throw XrError("xrEnumerateInstanceExtensionProperties: " + ResultName(r) +
                                  (r == XR_ERROR_RUNTIME_UNAVAILABLE ? " (no OpenXR runtime installed)" : ""),
                                  static_cast<int>(r));
  std::vector<XrExtensionProperties> available(count, {XR_TYPE_EXTENSION_PROPERTIES});
  Check(xrEnumerateInstanceExtensionProperties(nullptr, count, &count, available.data()), "xrEnumerateInstanceExtensionProperties");
  auto offered = [&](const char* name) {
    return std::any_of(available.begin(), available.end(), [&](const auto& e) { return std::strcmp(e.extensionName, name) == 0; });
  };
  std::vector<const char*> extensions;
  const char* binding = options.graphics.api == GraphicsApi::kEgl ? XR_MNDX_EGL_ENABLE_EXTENSION_NAME : XR_KHR_OPENGL_ENABLE_EXTENSION_NAME;
  if (options.graphics.api == GraphicsApi::kEgl && !offered(XR_KHR_OPENGL_ENABLE_EXTENSION_NAME)) {
    throw XrError("the OpenXR runtime offers no OpenGL (XR_KHR_opengl_enable)", 0);
  }
  if (!offered(binding)) throw XrError(std::string("the OpenXR runtime does not offer ") + binding, 0);
  extensions.push_back(XR_KHR_OPENGL_ENABLE_EXTENSION_NAME);
  if (options.graphics.api == GraphicsApi::kEgl) extensions.push_back(XR_MNDX_EGL_ENABLE_EXTENSION_NAME);
  has_depth_extension = offered(XR_KHR_COMPOSITION_LAYER_DEPTH_EXTENSION_NAME);
  if (has_depth_extension && options.depth) extensions.push_back(XR_KHR_COMPOSITION_LAYER_DEPTH_EXTENSION_NAME);
  const bool debug_utils = offered(XR_EXT_DEBUG_UTILS_EXTENSION_NAME);

  std::vector<const char*> layers;
  if (options.validation) {
    uint32_t n = 0;
    Check(xrEnumerateApiLayerProperties(0, &n, nullptr), "xrEnumerateApiLayerProperties");
    std::vector<XrApiLayerProperties> props(n, {XR_TYPE_API_LAYER_PROPERTIES});
    Check(xrEnumerateApiLayerProperties(n, &n, props.data()), "xrEnumerateApiLayerProperties");
    const bool there = std::any_of(props.begin(), props.end(), [](const auto& p) { return std::strcmp(p.layerName, kValidationLayer) == 0; });
    if (!there) throw XrError(std::string("validation asked for, but the API layer ") + kValidationLayer +
                              " is not installed (Debian: openxr-layer-corevalidation)", 0);
    layers.push_back(kValidationLayer);
    validation = true;
  }
  // the messenger also carries the layer's messages: XR_EXT_debug_utils from the runtime or the layer
  if (debug_utils || validation) extensions.push_back(XR_EXT_DEBUG_UTILS_EXTENSION_NAME);

  XrInstanceCreateInfo info{XR_TYPE_INSTANCE_CREATE_INFO};
  std::snprintf(info.applicationInfo.applicationName, XR_MAX_APPLICATION_NAME_SIZE, "%s", options.application.c_str());
  std::snprintf(info.applicationInfo.engineName, XR_MAX_ENGINE_NAME_SIZE, "avteleop");
  info.applicationInfo.apiVersion = XR_CURRENT_API_VERSION;
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.enabledExtensionNames = extensions.data();
  info.enabledApiLayerCount = static_cast<uint32_t>(layers.size());
  info.enabledApiLayerNames = layers.data();
  // messages from xrCreateInstance itself go to a messenger chained here
  XrDebugUtilsMessengerCreateInfoEXT messenger_info{XR_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messenger_info.messageSeverities = XR_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT | XR_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                     XR_DEBUG_UTILS_MESSAGE_SEVERITY_INFO_BIT_EXT;
  messenger_info.messageTypes = XR_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | XR_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                XR_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT | XR_DEBUG_UTILS_MESSAGE_TYPE_CONFORMANCE_BIT_EXT;
  messenger_info.userCallback = &Impl::OnMessage;
  messenger_info.userData = &messages;
  const bool messenger_on = debug_utils || validation;
  if (messenger_on) info.next = &messenger_info;
  r = Quietly([&] { return xrCreateInstance(&info, &instance); });
  if (XR_FAILED(r)) {
    instance = XR_NULL_HANDLE;
    throw XrError("xrCreateInstance: " + ResultName(r) +
                  (r == XR_ERROR_RUNTIME_UNAVAILABLE ? " (no OpenXR runtime installed)"
                   : r == XR_ERROR_INITIALIZATION_FAILED ? " (the runtime could not start: for Monado, is a Vulkan driver "
                                                            "installed? Debian: mesa-vulkan-drivers)"
                                                         : ""),
                  static_cast<int>(r));
  }
  if (messenger_on) {
    auto create = Proc<PFN_xrCreateDebugUtilsMessengerEXT>("xrCreateDebugUtilsMessengerEXT");
    destroy_messenger = Proc<PFN_xrDestroyDebugUtilsMessengerEXT>("xrDestroyDebugUtilsMessengerEXT");
    Check(create(instance, &messenger_info, &messenger), "xrCreateDebugUtilsMessengerEXT");
  }
  XrInstanceProperties props{XR_TYPE_INSTANCE_PROPERTIES};
  Check(xrGetInstanceProperties(instance, &props), "xrGetInstanceProperties");
  char version[64];
  std::snprintf(version, sizeof version, " %u.%u.%u", XR_VERSION_MAJOR(props.runtimeVersion),
                XR_VERSION_MINOR(props.runtimeVersion), XR_VERSION_PATCH(props.runtimeVersion));
  runtime_name = std::string(props.runtimeName) + version;

  XrSystemGetInfo system_info{XR_TYPE_SYSTEM_GET_INFO};
  system_info.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
  r = xrGetSystem(instance, &system_info, &system);
  if (r == XR_ERROR_FORM_FACTOR_UNAVAILABLE) throw XrError("xrGetSystem: no headset connected (XR_ERROR_FORM_FACTOR_UNAVAILABLE)", r);
  Check(r, "xrGetSystem(head-mounted display)");
  XrSystemProperties system_props{XR_TYPE_SYSTEM_PROPERTIES};
  Check(xrGetSystemProperties(instance, system, &system_props), "xrGetSystemProperties");
  system_name = system_props.systemName;

  uint32_t n = 0;
  Check(xrEnumerateViewConfigurations(instance, system, 0, &n, nullptr), "xrEnumerateViewConfigurations");
  std::vector<XrViewConfigurationType> configs(n);
  Check(xrEnumerateViewConfigurations(instance, system, n, &n, configs.data()), "xrEnumerateViewConfigurations");
  if (std::find(configs.begin(), configs.end(), XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) == configs.end()) {
    throw XrError("the headset has no primary stereo view configuration", 0);
  }
  Check(xrEnumerateViewConfigurationViews(instance, system, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, 0, &n, nullptr),
        "xrEnumerateViewConfigurationViews");
  if (n != 2) throw XrError("the primary stereo configuration has " + std::to_string(n) + " views, not 2", 0);
  std::array<XrViewConfigurationView, 2> config_views{{{XR_TYPE_VIEW_CONFIGURATION_VIEW}, {XR_TYPE_VIEW_CONFIGURATION_VIEW}}};
  Check(xrEnumerateViewConfigurationViews(instance, system, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, 2, &n, config_views.data()),
        "xrEnumerateViewConfigurationViews");
  recommended_w = static_cast<int>(config_views[0].recommendedImageRectWidth);
  recommended_h = static_cast<int>(config_views[0].recommendedImageRectHeight);
  max_w = static_cast<int>(config_views[0].maxImageRectWidth);
  max_h = static_cast<int>(config_views[0].maxImageRectHeight);
}

Swapchain Headset::Impl::MakeSwapchain(int64_t format, uint64_t usage, int w, int h, const char* what) {
  Swapchain s;
  s.width = w;
  s.height = h;
  XrSwapchainCreateInfo info{XR_TYPE_SWAPCHAIN_CREATE_INFO};
  info.usageFlags = usage;
  info.format = format;
  info.sampleCount = 1;
  info.width = static_cast<uint32_t>(w);
  info.height = static_cast<uint32_t>(h);
  info.faceCount = 1;
  info.arraySize = 1;
  info.mipCount = 1;
  Check(xrCreateSwapchain(session, &info, &s.handle), what);
  uint32_t n = 0;
  Check(xrEnumerateSwapchainImages(s.handle, 0, &n, nullptr), "xrEnumerateSwapchainImages");
  s.images.assign(n, {XR_TYPE_SWAPCHAIN_IMAGE_OPENGL_KHR});
  Check(xrEnumerateSwapchainImages(s.handle, n, &n, reinterpret_cast<XrSwapchainImageBaseHeader*>(s.images.data())),
        "xrEnumerateSwapchainImages");
  return s;
}

void Headset::Impl::CreateSession() {
  // the spec: the graphics requirements are asked for before the session
  auto requirements = Proc<PFN_xrGetOpenGLGraphicsRequirementsKHR>("xrGetOpenGLGraphicsRequirementsKHR");
  XrGraphicsRequirementsOpenGLKHR req{XR_TYPE_GRAPHICS_REQUIREMENTS_OPENGL_KHR};
  Check(requirements(instance, system, &req), "xrGetOpenGLGraphicsRequirementsKHR");
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  const XrVersion have = XR_MAKE_VERSION(major, minor, 0);
  if (have < req.minApiVersionSupported) {
    char text[160];
    std::snprintf(text, sizeof text, "the runtime needs OpenGL %u.%u; the context is %d.%d",
                  XR_VERSION_MAJOR(req.minApiVersionSupported), XR_VERSION_MINOR(req.minApiVersionSupported), major, minor);
    throw XrError(text, 0);
  }

  const GraphicsBinding& g = options.graphics;
  XrGraphicsBindingEGLMNDX egl{XR_TYPE_GRAPHICS_BINDING_EGL_MNDX};
  XrGraphicsBindingOpenGLXlibKHR glx{XR_TYPE_GRAPHICS_BINDING_OPENGL_XLIB_KHR};
  XrSessionCreateInfo info{XR_TYPE_SESSION_CREATE_INFO};
  info.systemId = system;
  if (g.api == GraphicsApi::kEgl) {
    egl.getProcAddress = eglGetProcAddress;  // libepoxy: a function pointer already
    egl.display = static_cast<EGLDisplay>(g.egl_display);
    egl.config = static_cast<EGLConfig>(g.egl_config);
    egl.context = static_cast<EGLContext>(g.egl_context);
    info.next = &egl;
  } else {
    glx.xDisplay = static_cast<Display*>(g.x_display);
    glx.visualid = g.visual_id;
    glx.glxFBConfig = static_cast<GLXFBConfig>(g.glx_fb_config);
    glx.glxDrawable = static_cast<GLXDrawable>(g.glx_drawable);
    glx.glxContext = static_cast<GLXContext>(g.glx_context);
    info.next = &glx;
  }
  Check(xrCreateSession(instance, &info, &session), "xrCreateSession");
  state = SessionState::kIdle;
  begun = false;
  ended.clear();

  XrReferenceSpaceCreateInfo space{XR_TYPE_REFERENCE_SPACE_CREATE_INFO};
  space.poseInReferenceSpace.orientation.w = 1.0f;
  space.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_LOCAL;
  Check(xrCreateReferenceSpace(session, &space, &local), "xrCreateReferenceSpace(LOCAL)");
  space.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_VIEW;
  Check(xrCreateReferenceSpace(session, &space, &view_space), "xrCreateReferenceSpace(VIEW)");

  uint32_t n = 0;
  Check(xrEnumerateSwapchainFormats(session, 0, &n, nullptr), "xrEnumerateSwapchainFormats");
  std::vector<int64_t> formats(n);
  Check(xrEnumerateSwapchainFormats(session, n, &n, formats.data()), "xrEnumerateSwapchainFormats");
  auto pick = [&](std::initializer_list<int64_t> wanted) -> int64_t {
    for (int64_t f : wanted)
      if (std::find(formats.begin(), formats.end(), f) != formats.end()) return f;
    return 0;
  };
  colour_format = pick({GL_SRGB8_ALPHA8, GL_RGBA8});
  if (!colour_format) throw XrError("the runtime offers neither GL_SRGB8_ALPHA8 nor GL_RGBA8 swapchains", 0);
  depth_format = has_depth_extension && options.depth ? pick({GL_DEPTH_COMPONENT24, GL_DEPTH_COMPONENT32F, GL_DEPTH24_STENCIL8, GL_DEPTH_COMPONENT16}) : 0;

  const int w = std::min(options.width > 0 ? options.width : recommended_w, max_w);
  const int h = std::min(options.height > 0 ? options.height : recommended_h, max_h);
  for (int eye = 0; eye < 2; ++eye) {
    colour[eye] = MakeSwapchain(colour_format, XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT | XR_SWAPCHAIN_USAGE_SAMPLED_BIT, w, h,
                                "xrCreateSwapchain(colour)");
    if (depth_format) {
      depth[eye] = MakeSwapchain(depth_format, XR_SWAPCHAIN_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, w, h, "xrCreateSwapchain(depth)");
    }
  }
  if (options.panel_width > 0 && options.panel_height > 0) {
    panel = MakeSwapchain(colour_format, XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT | XR_SWAPCHAIN_USAGE_SAMPLED_BIT,
                          std::min(options.panel_width, max_w), std::min(options.panel_height, max_h), "xrCreateSwapchain(panel)");
  }
  if (!fbo) glGenFramebuffers(1, &fbo);
  for (auto& v : views) v = {XR_TYPE_VIEW};
  last_display_time = 0;
}

void Headset::Impl::DestroySession() {
  for (Swapchain* s : {&colour[0], &colour[1], &depth[0], &depth[1], &panel}) {
    if (s->handle != XR_NULL_HANDLE) xrDestroySwapchain(s->handle);
    *s = Swapchain{};
  }
  if (local != XR_NULL_HANDLE) xrDestroySpace(local);
  if (view_space != XR_NULL_HANDLE) xrDestroySpace(view_space);
  local = view_space = XR_NULL_HANDLE;
  if (session != XR_NULL_HANDLE) xrDestroySession(session);
  session = XR_NULL_HANDLE;
  begun = false;
}

void Headset::Impl::OnState(XrSessionState s) {
  state = FromXr(s);
  switch (s) {
    case XR_SESSION_STATE_READY: {
      XrSessionBeginInfo begin{XR_TYPE_SESSION_BEGIN_INFO};
      begin.primaryViewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
      Check(xrBeginSession(session, &begin), "xrBeginSession");
      begun = true;
      ++stats.sessions;
      break;
    }
    case XR_SESSION_STATE_STOPPING:
      Check(xrEndSession(session), "xrEndSession");
      begun = false;
      break;
    case XR_SESSION_STATE_EXITING:
      ended = "the OpenXR session ended (EXITING: the runtime or the user closed it)";
      break;
    case XR_SESSION_STATE_LOSS_PENDING:
      ended = "the headset was lost (LOSS_PENDING: the runtime lost the device)";
      break;
    default: break;
  }
}

void Headset::Impl::BindImages(const Swapchain& c, const Swapchain* d) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, c.images[c.acquired].image, 0);
  if (d && d->handle != XR_NULL_HANDLE) {
    const GLenum attachment = depth_format == GL_DEPTH24_STENCIL8 ? GL_DEPTH_STENCIL_ATTACHMENT : GL_DEPTH_ATTACHMENT;
    glFramebufferTexture2D(GL_FRAMEBUFFER, attachment, GL_TEXTURE_2D, d->images[d->acquired].image, 0);
  } else {
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, 0, 0);
  }
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char text[96];
    std::snprintf(text, sizeof text, "the swapchain images make no complete framebuffer (0x%04x)", status);
    throw XrError(text, 0);
  }
  glViewport(0, 0, c.width, c.height);
}

Headset::Headset(const HeadsetOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  try {
    impl_->CreateInstance();
    impl_->CreateSession();
  } catch (...) {
    impl_->DestroySession();
    if (impl_->messenger != XR_NULL_HANDLE) impl_->destroy_messenger(impl_->messenger);
    if (impl_->instance != XR_NULL_HANDLE) xrDestroyInstance(impl_->instance);
    impl_->instance = XR_NULL_HANDLE;
    throw;
  }
}

Headset::~Headset() {
  // xrEndSession is only for a STOPPING session: destroying a running one is what the spec allows
  impl_->DestroySession();
  if (impl_->fbo) glDeleteFramebuffers(1, &impl_->fbo);
  if (impl_->messenger != XR_NULL_HANDLE) impl_->destroy_messenger(impl_->messenger);
  if (impl_->instance != XR_NULL_HANDLE) xrDestroyInstance(impl_->instance);
}

std::string Headset::runtime() const { return impl_->runtime_name; }
std::string Headset::system() const { return impl_->system_name; }
int Headset::eye_width() const { return impl_->colour[0].width; }
int Headset::eye_height() const { return impl_->colour[0].height; }
int Headset::recommended_width() const { return impl_->recommended_w; }
int Headset::recommended_height() const { return impl_->recommended_h; }
bool Headset::submits_depth() const { return impl_->depth_format != 0; }
int64_t Headset::colour_format() const { return impl_->colour_format; }
bool Headset::srgb() const { return impl_->colour_format == GL_SRGB8_ALPHA8; }
int Headset::panel_width() const { return impl_->panel.width; }
int Headset::panel_height() const { return impl_->panel.height; }
SessionState Headset::state() const { return impl_->state; }
bool Headset::running() const { return impl_->begun; }
const std::string& Headset::ended() const { return impl_->ended; }
bool Headset::focused() const { return impl_->begun && impl_->state == SessionState::kFocused; }
const HeadsetStats& Headset::stats() const { return impl_->stats; }
const DebugMessages& Headset::messages() const { return impl_->messages; }
bool Headset::validation_enabled() const { return impl_->validation; }
void Headset::FailAfterFrames(int frames) { impl_->fail_after = frames; }

void Headset::PollEvents() {
  Impl& m = *impl_;
  if (m.instance == XR_NULL_HANDLE) return;
  for (int i = 0; i < 64; ++i) {  // bounded: the queue is drained each loop iteration
    XrEventDataBuffer event{XR_TYPE_EVENT_DATA_BUFFER};
    const XrResult r = xrPollEvent(m.instance, &event);
    if (r == XR_EVENT_UNAVAILABLE) break;
    m.Check(r, "xrPollEvent");
    switch (event.type) {
      case XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED: {
        const auto& e = reinterpret_cast<const XrEventDataSessionStateChanged&>(event);
        if (e.session == m.session) m.OnState(e.state);
        break;
      }
      case XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING:
        m.ended = "the OpenXR runtime is going away (instance loss pending)";
        m.state = SessionState::kLossPending;
        break;
      default: break;  // reference space changes, interaction profiles: nothing to do
    }
  }
}

bool Headset::WaitFrame(FrameTiming* timing) {
  Impl& m = *impl_;
  if (!m.begun || m.session == XR_NULL_HANDLE) return false;
  if (m.fail_after == 0) {
    m.fail_after = -1;
    throw XrError("xrWaitFrame: XR_ERROR_RUNTIME_FAILURE (injected: the test of a runtime failing mid-session)",
                  XR_ERROR_RUNTIME_FAILURE);
  }
  if (m.fail_after > 0) --m.fail_after;
  XrFrameWaitInfo wait{XR_TYPE_FRAME_WAIT_INFO};
  m.frame_state = {XR_TYPE_FRAME_STATE};
  const auto t0 = std::chrono::steady_clock::now();
  m.Check(xrWaitFrame(m.session, &wait, &m.frame_state), "xrWaitFrame");
  const double waited = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  m.stats.max_wait_ms = std::max(m.stats.max_wait_ms, waited);
  m.stats.wait_ms += waited;
  XrFrameBeginInfo begin{XR_TYPE_FRAME_BEGIN_INFO};
  m.Check(xrBeginFrame(m.session, &begin), "xrBeginFrame");
  const int64_t period = m.frame_state.predictedDisplayPeriod;
  if (m.last_display_time && period > 0 &&
      m.frame_state.predictedDisplayTime - m.last_display_time > period + period / 2) {
    m.stats.missed += static_cast<int>((m.frame_state.predictedDisplayTime - m.last_display_time - period / 2) / period);
  }
  m.last_display_time = m.frame_state.predictedDisplayTime;

  timing->predicted_display_time = m.frame_state.predictedDisplayTime;
  timing->predicted_period = period;
  timing->should_render = m.frame_state.shouldRender == XR_TRUE;
  timing->views_valid = false;
  XrViewLocateInfo locate{XR_TYPE_VIEW_LOCATE_INFO};
  locate.viewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
  locate.displayTime = m.frame_state.predictedDisplayTime;
  locate.space = m.local;
  XrViewState view_state{XR_TYPE_VIEW_STATE};
  uint32_t n = 0;
  for (auto& v : m.views) v = {XR_TYPE_VIEW};
  m.Check(xrLocateViews(m.session, &locate, &view_state, 2, &n, m.views.data()), "xrLocateViews");
  const XrViewStateFlags needed = XR_VIEW_STATE_ORIENTATION_VALID_BIT | XR_VIEW_STATE_POSITION_VALID_BIT;
  timing->views_valid = n == 2 && (view_state.viewStateFlags & needed) == needed;
  for (int eye = 0; eye < 2; ++eye) {
    EyeView& e = timing->views[static_cast<size_t>(eye)];
    const XrView& v = m.views[static_cast<size_t>(eye)];
    e.X_LE = ToIsometry(v.pose);
    e.fov = {v.fov.angleLeft, v.fov.angleRight, v.fov.angleUp, v.fov.angleDown};
    e.projection = ProjectionFromFov(e.fov, m.options.near_m, m.options.far_m);
  }
  XrSpaceLocation head{XR_TYPE_SPACE_LOCATION};
  m.Check(xrLocateSpace(m.view_space, m.local, m.frame_state.predictedDisplayTime, &head), "xrLocateSpace(VIEW)");
  if (head.locationFlags & XR_SPACE_LOCATION_ORIENTATION_VALID_BIT) timing->X_L_head = ToIsometry(head.pose);
  return true;
}

void Headset::Impl::Acquire(Swapchain& s) {
  XrSwapchainImageAcquireInfo a{XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO};
  Check(xrAcquireSwapchainImage(s.handle, &a, &s.acquired), "xrAcquireSwapchainImage");
  XrSwapchainImageWaitInfo w{XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO};
  w.timeout = XR_INFINITE_DURATION;
  Check(xrWaitSwapchainImage(s.handle, &w), "xrWaitSwapchainImage");
}

void Headset::Impl::Release(const Swapchain& s) {
  XrSwapchainImageReleaseInfo r{XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO};
  Check(xrReleaseSwapchainImage(s.handle, &r), "xrReleaseSwapchainImage");
}

void Headset::AcquireEye(int eye) {
  Impl& m = *impl_;
  Swapchain& c = m.colour[static_cast<size_t>(eye)];
  Swapchain& d = m.depth[static_cast<size_t>(eye)];
  m.Acquire(c);
  if (d.handle != XR_NULL_HANDLE) m.Acquire(d);
  m.BindImages(c, &d);
}

void Headset::ReleaseEye(int eye) {
  Impl& m = *impl_;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  m.Release(m.colour[static_cast<size_t>(eye)]);
  if (m.depth[static_cast<size_t>(eye)].handle != XR_NULL_HANDLE) m.Release(m.depth[static_cast<size_t>(eye)]);
}

void Headset::AcquirePanel() {
  Impl& m = *impl_;
  if (m.panel.handle == XR_NULL_HANDLE) throw XrError("the headset was opened without a panel", 0);
  m.Acquire(m.panel);
  m.BindImages(m.panel, nullptr);
}

void Headset::ReleasePanel() {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  impl_->Release(impl_->panel);
}

void Headset::SetPanelPose(const Eigen::Isometry3d& X_L_panel, double width_m, double height_m) {
  impl_->panel_pose = ToPose(X_L_panel);
  impl_->panel_size = {static_cast<float>(width_m), static_cast<float>(height_m)};
}

void Headset::EndFrame(bool rendered, bool with_panel) {
  Impl& m = *impl_;
  XrCompositionLayerProjection projection{XR_TYPE_COMPOSITION_LAYER_PROJECTION};
  XrCompositionLayerQuad quad{XR_TYPE_COMPOSITION_LAYER_QUAD};
  std::array<const XrCompositionLayerBaseHeader*, 2> layers{};
  uint32_t count = 0;
  if (rendered) {
    for (size_t eye = 0; eye < 2; ++eye) {
      XrCompositionLayerProjectionView& v = m.projection_views[eye];
      v = {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW};
      v.pose = m.views[eye].pose;
      v.fov = m.views[eye].fov;
      v.subImage.swapchain = m.colour[eye].handle;
      v.subImage.imageRect = {{0, 0}, {m.colour[eye].width, m.colour[eye].height}};
      if (m.depth[eye].handle != XR_NULL_HANDLE) {
        XrCompositionLayerDepthInfoKHR& d = m.depth_infos[eye];
        d = {XR_TYPE_COMPOSITION_LAYER_DEPTH_INFO_KHR};
        d.subImage.swapchain = m.depth[eye].handle;
        d.subImage.imageRect = v.subImage.imageRect;
        d.minDepth = 0.0f;
        d.maxDepth = 1.0f;
        d.nearZ = m.options.near_m;
        d.farZ = m.options.far_m;
        v.next = &d;
      }
    }
    projection.space = m.local;
    projection.viewCount = 2;
    projection.views = m.projection_views.data();
    layers[count++] = reinterpret_cast<const XrCompositionLayerBaseHeader*>(&projection);
  }
  if (with_panel && m.panel.handle != XR_NULL_HANDLE) {
    quad.space = m.local;
    quad.eyeVisibility = XR_EYE_VISIBILITY_BOTH;
    quad.subImage.swapchain = m.panel.handle;
    quad.subImage.imageRect = {{0, 0}, {m.panel.width, m.panel.height}};
    quad.pose = m.panel_pose;
    quad.size = m.panel_size;
    quad.layerFlags = XR_COMPOSITION_LAYER_BLEND_TEXTURE_SOURCE_ALPHA_BIT;
    layers[count++] = reinterpret_cast<const XrCompositionLayerBaseHeader*>(&quad);
  }
  XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
  end.displayTime = m.frame_state.predictedDisplayTime;
  end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
  end.layerCount = count;
  end.layers = count ? layers.data() : nullptr;
  const auto t0 = std::chrono::steady_clock::now();
  m.Check(xrEndFrame(m.session, &end), "xrEndFrame");
  m.stats.end_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++m.stats.frames;
  if (rendered) ++m.stats.rendered;
}

void Headset::RequestExit() {
  Impl& m = *impl_;
  if (m.session != XR_NULL_HANDLE && m.begun) m.Check(xrRequestExitSession(m.session), "xrRequestExitSession");
}

void Headset::ExitSession(int max_turns) {
  RequestExit();
  for (int i = 0; i < max_turns && impl_->ended.empty(); ++i) {
    PollEvents();
    FrameTiming t;
    if (WaitFrame(&t)) EndFrame(false, false);
    else std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void Headset::Restart() {
  Impl& m = *impl_;
  if (m.state == SessionState::kLossPending) throw XrError("the headset was lost: a new instance is needed", 0);
  m.DestroySession();
  m.CreateSession();
}

}  // namespace avt::xr
