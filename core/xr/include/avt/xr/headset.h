// The headset through OpenXR: one instance, the HMD system, its primary stereo view configuration
// and a session on an OpenGL context the host owns — EGL with no display (XR_MNDX_egl_enable:
// headless runs, snapshots, tests) or GLX beside a desktop window (XR_KHR_opengl_enable).
//
// What it does, in the order the spec asks for it: xrGetOpenGLGraphicsRequirementsKHR before the
// session; a LOCAL reference space and a VIEW space; one sRGB colour swapchain per eye (the
// runtime's recommended size unless told) and, where the runtime offers
// XR_KHR_composition_layer_depth, one depth swapchain per eye submitted with the projection; a quad
// layer for the status panel. The session's life cycle: READY -> xrBeginSession, STOPPING ->
// xrEndSession, EXITING and LOSS_PENDING -> the session (and on loss, the instance) is over and
// ended() says why. Every failed call throws XrError naming the call and the result.
//
// The frame loop belongs to the host's render thread: WaitFrame() (paced by xrWaitFrame: it blocks
// until the runtime wants the next frame) -> per eye AcquireEye() / draw / ReleaseEye() -> EndFrame().
// The eye images go to the runtime as they were drawn: colour values are stored unconverted
// (GL_FRAMEBUFFER_SRGB stays off), so the renderer's sRGB-encoded colours reach the display as they
// reach a desktop window.
//
// Validation: with `validation`, the Khronos core validation layer (Debian's
// openxr-layer-corevalidation) is enabled and every message it (or the runtime) sends through
// XR_EXT_debug_utils is counted by severity; messages() has the counts and the first error.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "avt/xr/view.h"

namespace avt::xr {

class XrError : public std::runtime_error {
 public:
  XrError(const std::string& what, int result) : std::runtime_error(what), result_(result) {}
  int result() const { return result_; }  // the XrResult (0 when the failure was not a call's)

 private:
  int result_;
};

enum class GraphicsApi { kEgl, kGlx };

// The host's OpenGL context, current on the calling thread for every call below.
struct GraphicsBinding {
  GraphicsApi api = GraphicsApi::kEgl;
  // EGL (Mesa surfaceless): EGLDisplay, EGLConfig (null: EGL_NO_CONFIG_KHR), EGLContext
  void* egl_display = nullptr;
  void* egl_config = nullptr;
  void* egl_context = nullptr;
  // GLX: Display*, the context's GLXFBConfig and visual id, the window's GLXDrawable, GLXContext
  void* x_display = nullptr;
  void* glx_fb_config = nullptr;
  uint32_t visual_id = 0;
  unsigned long glx_drawable = 0;
  void* glx_context = nullptr;
};

struct HeadsetOptions {
  GraphicsBinding graphics;
  bool validation = false;    // the core validation layer (XR_APILAYER_LUNARG_core_validation)
  int width = 0, height = 0;  // px per eye; 0: the runtime's recommended size (clamped to its maximum)
  bool depth = true;          // submit depth where the runtime offers XR_KHR_composition_layer_depth
  int panel_width = 512, panel_height = 256;  // px, the status panel's quad layer (0: no panel)
  float near_m = 0.05f, far_m = 50.0f;        // m in LOCAL: the projections' clip planes
  std::string application = "avteleop";
};

enum class SessionState { kUnknown, kIdle, kReady, kSynchronized, kVisible, kFocused, kStopping, kLossPending, kExiting };
const char* SessionStateName(SessionState state);

struct EyeView {
  Eigen::Isometry3d X_LE = Eigen::Isometry3d::Identity();  // the eye in LOCAL (x right, y up, looking along -z)
  Fov fov;
  Eigen::Matrix4f projection = Eigen::Matrix4f::Identity();  // ProjectionFromFov(fov, near, far)
};

struct FrameTiming {
  int64_t predicted_display_time = 0;  // ns, the runtime's clock
  int64_t predicted_period = 0;        // ns
  bool should_render = false;
  bool views_valid = false;            // the pose is tracked (orientation and position valid)
  std::array<EyeView, 2> views;
  Eigen::Isometry3d X_L_head = Eigen::Isometry3d::Identity();  // the VIEW space in LOCAL
};

struct HeadsetStats {
  int frames = 0;          // xrEndFrame calls
  int rendered = 0;        // frames with the projection layer drawn
  int missed = 0;          // frames whose predicted display time skipped a display period or more
  int sessions = 0;        // sessions begun
  double max_wait_ms = 0;  // the longest xrWaitFrame
  double wait_ms = 0, end_ms = 0;  // summed: time blocked in xrWaitFrame, time spent in xrEndFrame
};

struct DebugMessages {
  int errors = 0, warnings = 0, infos = 0;
  std::string first_error, first_warning;
};

class Headset {
 public:
  // Instance, system, session, spaces and swapchains. Throws XrError saying which step failed
  // (no runtime: "xrCreateInstance: XR_ERROR_RUNTIME_UNAVAILABLE"; a runtime without the graphics
  // binding asked for; no HMD).
  explicit Headset(const HeadsetOptions& options);
  ~Headset();
  Headset(const Headset&) = delete;
  Headset& operator=(const Headset&) = delete;

  std::string runtime() const;   // "Monado(XRT) by Collabora et al 'v21.0.0-...'" and version
  std::string system() const;    // "Monado: Simulated HMD"
  int eye_width() const;
  int eye_height() const;
  int recommended_width() const;
  int recommended_height() const;
  bool submits_depth() const;
  int64_t colour_format() const;  // the GL internal format of the colour swapchains (GL_SRGB8_ALPHA8 when offered)
  bool srgb() const;              // colour_format() is GL_SRGB8_ALPHA8
  int panel_width() const;        // px, the panel's swapchain (0: no panel)
  int panel_height() const;

  // Drains the event queue and runs the life cycle (begins and ends the session as the runtime
  // says). Call once per loop iteration, before WaitFrame().
  void PollEvents();
  SessionState state() const;
  bool running() const;  // begun and not yet ended: the frame loop runs
  // The session (or the instance, on loss) is over: why, in one line; empty while it is not.
  const std::string& ended() const;
  // The operator can see the cell and act: the session is FOCUSED (VISIBLE: another application
  // has the input; anything else: the headset shows nothing of ours).
  bool focused() const;

  // xrWaitFrame (blocks: the runtime's pacing) + xrBeginFrame + xrLocateViews at the predicted
  // display time. Returns false when the session is not running (nothing to do this iteration).
  bool WaitFrame(FrameTiming* timing);
  // The eye's swapchain images acquired, waited for and bound as GL_FRAMEBUFFER (colour + depth);
  // the viewport is set to the eye's size.
  void AcquireEye(int eye);
  void ReleaseEye(int eye);
  // The panel's image bound (panel_width x panel_height).
  void AcquirePanel();
  void ReleasePanel();
  // The panel placed in LOCAL (centre, facing +z of its pose), size in m.
  void SetPanelPose(const Eigen::Isometry3d& X_L_panel, double width_m, double height_m);
  // xrEndFrame: the projection layer (with depth where submitted) when `rendered`, the panel when
  // `with_panel`.
  void EndFrame(bool rendered, bool with_panel);

  void RequestExit();  // xrRequestExitSession: the runtime takes the session through STOPPING to EXITING
  // The clean end: RequestExit, then empty frames until EXITING (at most `max_turns` of them).
  void ExitSession(int max_turns = 200);
  // A new session on the same instance after EXITING (the headset put back on).
  void Restart();

  // A test of the host's handling of a runtime that fails mid-session: after `frames` more
  // frames, WaitFrame throws XrError as xrWaitFrame returning XR_ERROR_RUNTIME_FAILURE would.
  // Negative: never (the default).
  void FailAfterFrames(int frames);

  const HeadsetStats& stats() const;
  const DebugMessages& messages() const;
  bool validation_enabled() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avt::xr
