// The headset's stereo frame: both eyes of the AV scene (the cell, the indicator, the cloud at its
// software decimation) and the panel, through the OpenXR runtime XR_RUNTIME_JSON selects (Monado's
// null compositor here), on EGL with no display. Per frame: the time xrWaitFrame blocked, the time
// to draw and submit (acquire, both eyes, the panel, release, xrEndFrame, glFinish), and the frames
// the runtime's predicted display times say were missed.
//
// The HP Reverb's 2160 x 2160 per eye is above the simulated HMD's largest swapchain (1024 x 1024):
// that size is drawn offscreen, both eyes, with the Reverb-like field of view, no runtime.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include <epoxy/gl.h>

#include "avt/app/scene.h"
#include "avt/app/xr.h"
#include "avt/config/cell_config.h"
#include "avt/render/egl_context.h"
#include "avt/render/renderer.h"
#include "avt/xr/headset.h"
#include "bench.h"

namespace avt::bench {

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

void RunHeadset(render::EglContext& context, render::Renderer& renderer, const app::AvScene& scene,
                const render::Frame& frame, int width, int height, int frames) {
  xr::HeadsetOptions ho;
  ho.graphics.egl_display = context.native_display();
  ho.graphics.egl_config = context.native_config();
  ho.graphics.egl_context = context.native_context();
  ho.width = width;
  ho.height = height;
  xr::Headset headset(ho);
  app::XrPresenter presenter(&headset, &renderer, scene.WorkpieceCentre());
  app::CellFrameState state;
  const auto panel = app::StatusPanel(state, 1.0, false);
  std::vector<double> draw_ms, frame_ms;
  int rendered = 0;
  Clock::time_point last{};
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  for (int i = 0; rendered < frames && Clock::now() < deadline; ++i) {
    const auto t0 = Clock::now();
    const app::XrFrameResult f = presenter.Frame(frame, panel);
    glFinish();
    const auto t1 = Clock::now();
    if (!f.submitted) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (f.rendered) {
      ++rendered;
      if (rendered > 5) {  // past the session's start
        draw_ms.push_back(Ms(t0, t1));
        if (last != Clock::time_point{}) frame_ms.push_back(Ms(last, t1));
      }
      last = t1;
    }
  }
  const auto& st = headset.stats();
  std::printf("%4dx%-4d per eye (%s): frame %5.1f ms median, %5.1f p99 | turn (wait+draw+submit) %5.1f median | "
              "%d frames, %d missed (%.0f %%), xrWaitFrame %.1f ms mean (longest %.1f), xrEndFrame %.1f ms mean\n",
              headset.eye_width(), headset.eye_height(), width ? "asked" : "recommended", Percentile(frame_ms, 0.5),
              Percentile(frame_ms, 0.99), Percentile(draw_ms, 0.5), st.frames, st.missed,
              100.0 * st.missed / std::max(1, st.frames + st.missed), st.wait_ms / std::max(1, st.frames), st.max_wait_ms,
              st.end_ms / std::max(1, st.frames));
}

}  // namespace

int BenchRenderXr() {
  render::EglContext context;
  const bool software = context.renderer().find("llvmpipe") != std::string::npos;
  const char* runtime = std::getenv("XR_RUNTIME_JSON");
  const char* fps = std::getenv("XRT_NULL_COMPOSITOR_FPS");
  std::printf("render --xr: the AV scene in stereo + the panel, through OpenXR on EGL\n");
  std::printf("GL: %s | %s; %u hardware threads; XR_RUNTIME_JSON=%s; XRT_NULL_COMPOSITOR_FPS=%s\n", context.renderer().c_str(),
              context.version().c_str(), std::thread::hardware_concurrency(), runtime ? runtime : "(unset)", fps ? fps : "(unset)");
  const auto cell = config::LoadCellConfig(std::string(AVT_SOURCE_DIR) + "/assets/cells/teleoperation.toml");
  render::Renderer renderer(software);
  app::AvScene scene(cell, &renderer);
  const size_t points = 200000;  // the GUI's default simulated cloud
  scene.SimulateCloud(scene.X_BW(), scene.X_BW(), points);
  app::CellFrameState state;
  state.SetJoints(cell.robot.home);
  state.indicator = 2;
  render::Frame frame = scene.MakeFrame(state);
  frame.legend = false;
  std::printf("cloud: %zu points, stride %d (%zu drawn per eye)\n", points, renderer.cloud_stride(),
              points / static_cast<size_t>(renderer.cloud_stride()));
  try {
    render::Frame no_cloud = frame;
    no_cloud.show_cloud = false;
    std::printf("without the cloud:\n");
    RunHeadset(context, renderer, scene, no_cloud, 0, 0, 200);
    for (int stride : {renderer.cloud_stride(), 10, 20}) {
      renderer.set_cloud_stride(stride);
      std::printf("the cloud at stride %d (%zu points per eye):\n", stride, points / static_cast<size_t>(stride));
      RunHeadset(context, renderer, scene, frame, 0, 0, 200);
    }
    RunHeadset(context, renderer, scene, frame, 1024, 1024, 100);
  } catch (const std::exception& e) {
    std::printf("no headset: %s (set XR_RUNTIME_JSON to a runtime: docs/XR.md)\n", e.what());
  }
  // the Reverb's size, offscreen: two eyes of 2160 x 2160 with its field of view (about 98 deg
  // horizontal per eye), the views 63 mm apart
  {
    const int side = 2160;
    render::OffscreenTarget target(side, side);
    xr::CellPlacement placement;
    placement.anchor_B = scene.WorkpieceCentre();
    placement.Recenter(Eigen::Isometry3d::Identity());
    std::array<xr::EyeView, 2> eyes;
    for (int e = 0; e < 2; ++e) {
      eyes[e].X_LE.translation() = Eigen::Vector3d(e == 0 ? -0.0315 : 0.0315, 0, 0);
      eyes[e].fov = {e == 0 ? -0.90f : -0.78f, e == 0 ? 0.78f : 0.90f, 0.80f, -0.85f};
      eyes[e].projection = xr::ProjectionFromFov(eyes[e].fov, 0.05f, 50.0f);
    }
    const Eigen::Affine3d X_LB = placement.X_LB();
    target.Bind();
    renderer.Render(frame, app::EyeRenderView(eyes[0], X_LB, placement.anchor_B), side, side);
    glFinish();
    const int n = 10;
    const auto t0 = Clock::now();
    for (int k = 0; k < n; ++k) {
      for (int e = 0; e < 2; ++e) renderer.Render(frame, app::EyeRenderView(eyes[e], X_LB, placement.anchor_B), side, side);
      glFinish();
    }
    const double ms = Ms(t0, Clock::now()) / n;
    std::printf("2160x2160 per eye (the HP Reverb, offscreen, no runtime): %.1f ms per stereo frame (%.1f Hz)\n", ms, 1000.0 / ms);
  }
  return 0;
}

}  // namespace avt::bench
