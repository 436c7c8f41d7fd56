// Frame time of the full AV scene (the cell's meshes, the indicator, goal marks) with a 1.1 M-point
// cloud (3 x 640x480 + 512x424, the paper's four cameras) at 1280x720, offscreen through EGL.
#include <chrono>
#include <cstdio>
#include <vector>

#include <epoxy/gl.h>

#include "avt/app/scene.h"
#include "avt/config/cell_config.h"
#include "avt/render/egl_context.h"
#include "avt/render/renderer.h"
#include "bench.h"

namespace avt::bench {

namespace {

double FrameMs(render::Renderer& renderer, const render::Frame& frame, const render::Camera& camera,
               render::OffscreenTarget& target, int frames, std::vector<render::CloudPoint>* update) {
  target.Bind();
  renderer.Render(frame, camera, 1280, 720);
  glFinish();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < frames; ++k) {
    // one camera's new frame per rendered frame (the cameras run at 30 Hz, one after the other)
    if (update) renderer.UpdateCloud(static_cast<size_t>(k % 3) * 307200, update->data(), 307200);
    renderer.Render(frame, camera, 1280, 720);
    glFinish();
  }
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / frames;
}

}  // namespace

int BenchRender() {
  render::EglContext context;
  const bool software = context.renderer().find("llvmpipe") != std::string::npos;
  std::printf("render: the full scene + a 1.1 M-point cloud at 1280x720, offscreen (EGL)\n");
  std::printf("GL: %s | %s; %u hardware threads\n", context.renderer().c_str(), context.version().c_str(),
              std::thread::hardware_concurrency());
  const auto cell = config::LoadCellConfig(std::string(AVT_SOURCE_DIR) + "/assets/cells/teleoperation.toml");
  render::Renderer renderer(software);
  app::AvScene scene(cell, &renderer);
  const size_t points = 3 * 640 * 480 + 512 * 424;  // 1 138 688
  scene.SimulateCloud(scene.X_BW(), scene.X_BW(), points);
  app::CellFrameState state;
  state.SetJoints(cell.robot.home);
  state.indicator = 2;
  const render::Frame frame = scene.MakeFrame(state);
  const render::Camera camera = render::Camera::Named("operator", scene.WorkpieceCentre());
  render::OffscreenTarget target(1280, 720);
  std::vector<render::CloudPoint> one_camera(307200, render::CloudPoint{0.5f, 0.0f, 0.3f, 0.0f});

  render::Frame no_cloud = frame;
  no_cloud.show_cloud = false;
  const double scene_ms = FrameMs(renderer, no_cloud, camera, target, 20, nullptr);
  std::printf("%-52s %7.1f ms/frame  %6.1f FPS\n", "scene without the cloud", scene_ms, 1000.0 / scene_ms);
  renderer.set_cloud_stride(1);
  const double full_ms = FrameMs(renderer, frame, camera, target, 5, nullptr);
  std::printf("%-52s %7.1f ms/frame  %6.1f FPS\n", "every point drawn (stride 1)", full_ms, 1000.0 / full_ms);
  for (int stride : {4, 8, 16}) {
    renderer.set_cloud_stride(stride);
    const double ms = FrameMs(renderer, frame, camera, target, 20, nullptr);
    char name[96];
    std::snprintf(name, sizeof name, "decimated for display, stride %d (%zu points)", stride, points / static_cast<size_t>(stride));
    std::printf("%-52s %7.1f ms/frame  %6.1f FPS\n", name, ms, 1000.0 / ms);
  }
  {
    render::Renderer contiguous(software);
    app::AvScene s2(cell, &contiguous);
    s2.SimulateCloud(s2.X_BW(), s2.X_BW(), points / 8);
    contiguous.set_cloud_stride(1);
    const render::Frame f2 = s2.MakeFrame(state);
    const double ms = FrameMs(contiguous, f2, camera, target, 20, nullptr);
    std::printf("%-52s %7.1f ms/frame  %6.1f FPS\n", "142 k points in a contiguous buffer", ms, 1000.0 / ms);
    render::Frame f3 = f2;
    f3.point_size = 1.0f;
    const double ms1 = FrameMs(contiguous, f3, camera, target, 20, nullptr);
    std::printf("%-52s %7.1f ms/frame  %6.1f FPS\n", "142 k points contiguous, 1 px", ms1, 1000.0 / ms1);
  }
  render::Renderer automatic(software);  // the default: the stride the renderer picks for this GL
  app::AvScene s3(cell, &automatic);
  s3.SimulateCloud(s3.X_BW(), s3.X_BW(), points);
  const render::Frame f3 = s3.MakeFrame(state);
  const double update_ms = FrameMs(automatic, f3, camera, target, 30, &one_camera);
  char name[96];
  std::snprintf(name, sizeof name, "default (stride %d) + one camera uploaded per frame", automatic.cloud_stride());
  std::printf("%-52s %7.1f ms/frame  %6.1f FPS\n", name, update_ms, 1000.0 / update_ms);
  return 0;
}

}  // namespace avt::bench
