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
  // a camera's new frame: 307 200 points of the scene (the cloud's last 307 200, written over the
  // first three cameras' parts in turn: the same surfaces, shifted among the cameras)
  std::vector<render::CloudPoint> one_camera(renderer.cloud().end() - 307200, renderer.cloud().end());

  render::Frame no_cloud = frame;
  no_cloud.show_cloud = false;
  auto row = [](const char* name, double ms) { std::printf("%-60s %7.1f ms/frame  %6.1f FPS\n", name, ms, 1000.0 / ms); };
  row("scene without the cloud", FrameMs(renderer, no_cloud, camera, target, 20, nullptr));
  char name[128];
  // the default path of this GL with every point, beside the GL points (decimated and not)
  std::snprintf(name, sizeof name, "every point, default path (%s)", render::CloudPathName(renderer.cloud_path()));
  row(name, FrameMs(renderer, frame, camera, target, 30, nullptr));
  std::snprintf(name, sizeof name, "every point, default path (%s) + one camera updated per frame",
                render::CloudPathName(renderer.cloud_path()));
  row(name, FrameMs(renderer, frame, camera, target, 30, &one_camera));
  {
    render::Frame big = frame;
    big.point_size = 3.0f;
    row("every point, splat, 3 px points", FrameMs(renderer, big, camera, target, 20, nullptr));
  }
  const render::CloudPath default_path = renderer.cloud_path();
  renderer.set_cloud_path(render::CloudPath::kPoints);
  renderer.set_cloud_stride(1);
  row("every point, GL points (stride 1)", FrameMs(renderer, frame, camera, target, 5, nullptr));
  for (int stride : {4, 8, 16}) {
    renderer.set_cloud_stride(stride);
    std::snprintf(name, sizeof name, "GL points decimated, stride %d (%zu points)", stride, points / static_cast<size_t>(stride));
    row(name, FrameMs(renderer, frame, camera, target, 20, nullptr));
  }
  renderer.set_cloud_path(default_path);
  {
    render::Renderer one_thread(software);  // the splat on one core, for scale
    app::AvScene s1(cell, &one_thread);
    s1.SimulateCloud(s1.X_BW(), s1.X_BW(), points);
    one_thread.set_cloud_path(render::CloudPath::kSplat);
    one_thread.set_splat_threads(1);
    row("every point, splat on one thread", FrameMs(one_thread, s1.MakeFrame(state), camera, target, 20, nullptr));
  }
  for (int threads : {1, 2}) {  // the CPU part alone: projection, z-buffer, merge
    render::CloudSplat splat(threads);
    render::SplatView v;
    const render::RenderView rv = render::ViewOf(camera, 1280.0 / 720.0);
    v.view_projection = rv.projection * rv.view;
    v.eye_B = rv.eye_B;
    v.width = 1280;
    v.height = 720;
    const std::vector<render::CloudPoint>& cloud = renderer.cloud();
    splat.Splat(cloud.data(), cloud.size(), v);
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 30; ++k) splat.Splat(cloud.data(), cloud.size(), v);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 30;
    std::snprintf(name, sizeof name, "  the splat alone on the CPU, %d thread(s)", threads);
    row(name, ms);
  }
  render::Renderer automatic(software);  // the points path as it decimates itself on software GL
  automatic.set_cloud_path(render::CloudPath::kPoints);
  app::AvScene s3(cell, &automatic);
  s3.SimulateCloud(s3.X_BW(), s3.X_BW(), points);
  const render::Frame f3 = s3.MakeFrame(state);
  const double update_ms = FrameMs(automatic, f3, camera, target, 30, &one_camera);
  std::snprintf(name, sizeof name, "GL points, own stride (%d) + one camera updated per frame", automatic.cloud_stride());
  row(name, update_ms);
  return 0;
}

}  // namespace avt::bench
