// The renderer through EGL on Mesa (llvmpipe here): exact state colours, the shader's colormap
// against the CPU's, determinism, the cloud buffer, goldens of a colormapped cloud and a zoom.
#include <cmath>
#include <memory>

#include <doctest/doctest.h>

#include "avt/render/egl_context.h"
#include "avt/render/renderer.h"
#include "avt/safety/supervisor.h"
#include "golden.h"
#include "test_support.h"

using namespace avt;

namespace {

render::EglContext& Context() {
  static render::EglContext context;  // one per process: EGL on Mesa allows more, there is no need
  return context;
}

// Where a point of B lands in a w x h image (pixel column, row from the top).
Eigen::Vector2i Project(const render::Camera& camera, const Eigen::Vector3d& p, int w, int h) {
  const Eigen::Vector4f c = camera.ViewProjection(static_cast<double>(w) / h) * Eigen::Vector4f(float(p.x()), float(p.y()), float(p.z()), 1.0f);
  const float x = c.x() / c.w(), y = c.y() / c.w();
  return {static_cast<int>(std::floor((x * 0.5f + 0.5f) * w)), static_cast<int>(std::floor((0.5f - y * 0.5f) * h))};
}

render::Camera TestCamera() {
  render::Camera c;
  c.target = Eigen::Vector3d(0.0, 0.0, 0.0);
  c.yaw = M_PI;
  c.pitch = 0.5;
  c.distance = 1.5;
  return c;
}

// A 0.6 x 0.4 m sheet of points at z = 0, its distance attribute growing along x from 0 to 5 cm.
std::vector<render::CloudPoint> Sheet(int nx, int ny) {
  std::vector<render::CloudPoint> cloud;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const float x = -0.3f + 0.6f * i / (nx - 1), y = -0.2f + 0.4f * j / (ny - 1);
      cloud.push_back({x, y, 0.0f, 0.05f * i / (nx - 1)});
    }
  }
  return cloud;
}

}  // namespace

TEST_CASE("EGL gives a GL 3.3+ core context without a display") {
  MESSAGE("GL_RENDERER " << Context().renderer() << ", GL_VERSION " << Context().version());
  CHECK(Context().version().find("Core Profile") != std::string::npos);
}

TEST_CASE("each state colour reads back exactly at the indicator's centre (probe pixels)") {
  Context().MakeCurrent();
  render::Renderer renderer(true);
  render::OffscreenTarget target(160, 120);
  const render::Camera camera = TestCamera();
  for (int s = 0; s < safety::kNumStates; ++s) {
    const safety::Rgb c = safety::StateColor(static_cast<safety::State>(s));
    render::Frame frame;
    frame.markers.push_back({Eigen::Vector3d::Zero(), 0.05, render::FromBytes(c.r, c.g, c.b), true});
    target.Bind();
    renderer.Render(frame, camera, 160, 120);
    const render::Image image = target.Read();
    const Eigen::Vector2i px = Project(camera, Eigen::Vector3d::Zero(), 160, 120);
    const uint8_t* p = image.At(px.x(), px.y());
    CAPTURE(safety::StateName(static_cast<safety::State>(s)));
    CHECK(int(p[0]) == int(c.r));
    CHECK(int(p[1]) == int(c.g));
    CHECK(int(p[2]) == int(c.b));
  }
}

TEST_CASE("the shader's colormap is the CPU's Colormap() (the legend and the cloud agree)") {
  Context().MakeCurrent();
  render::Renderer renderer(false);
  const int w = 200, h = 100;
  render::OffscreenTarget target(w, h);
  // one row of big points across the view, values 0 .. 1 of the range
  render::Camera camera;
  camera.target = Eigen::Vector3d::Zero();
  camera.yaw = 0.0;
  camera.pitch = 0.0;
  camera.distance = 1.0;
  std::vector<render::CloudPoint> cloud;
  for (int i = 0; i <= 10; ++i) cloud.push_back({0.0f, -0.3f + 0.06f * i, 0.0f, 0.1f * i});
  renderer.SetCloud(cloud);
  render::Frame frame;
  frame.range = {0.0f, 1.0f};
  frame.point_size = 6.0f;
  frame.legend = false;
  target.Bind();
  renderer.Render(frame, camera, w, h);
  const render::Image image = target.Read();
  for (int i = 0; i <= 10; ++i) {
    const Eigen::Vector2i px = Project(camera, Eigen::Vector3d(0.0, -0.3 + 0.06 * i, 0.0), w, h);
    const auto expected = render::Colormap(0.1f * i);
    const uint8_t* p = image.At(px.x(), px.y());
    CAPTURE(i);
    for (int c = 0; c < 3; ++c) CHECK(std::abs(int(p[c]) - int(std::lround(expected[static_cast<size_t>(c)] * 255))) <= 1);
  }
}

TEST_CASE("the same frame rendered twice is the same image, byte for byte") {
  Context().MakeCurrent();
  render::Renderer renderer(true);
  renderer.SetCloud(Sheet(200, 150));
  render::Frame frame;
  frame.markers.push_back({Eigen::Vector3d(0, 0, 0.05), 0.03, render::FromBytes(255, 140, 0), true});
  render::OffscreenTarget target(320, 180);
  target.Bind();
  renderer.Render(frame, TestCamera(), 320, 180);
  const render::Image a = target.Read();
  renderer.Render(frame, TestCamera(), 320, 180);
  const render::Image b = target.Read();
  CHECK(a.rgba == b.rgba);
}

TEST_CASE("the cloud buffer: grows only when the cloud does, uploads only what changed, decimates on software GL") {
  Context().MakeCurrent();
  render::Renderer software(true);
  std::vector<render::CloudPoint> big(1100000, render::CloudPoint{0, 0, 0, 0});
  software.SetCloud(big);
  CHECK(software.cloud_size() == 1100000);
  CHECK(software.cloud_stride() == 16);  // 1.1 M points, at most 70 k drawn
  CHECK(software.uploaded_bytes() == 1100000 * sizeof(render::CloudPoint));
  render::Frame frame;
  software.Render(frame, TestCamera(), 64, 64);
  CHECK(software.uploaded_bytes() == 0);
  software.UpdateCloud(307200, big.data(), 307200);  // one Kinect v1 frame of the four cameras
  CHECK(software.uploaded_bytes() == 307200 * sizeof(render::CloudPoint));
  CHECK_THROWS(software.UpdateCloud(1000000, big.data(), 200000));
  render::Renderer gpu(false);
  gpu.SetCloud(big);
  CHECK(gpu.cloud_stride() == 1);
}

TEST_CASE("goldens: a cloud coloured by distance, depth and height with its legend; the zoomed view") {
  Context().MakeCurrent();
  render::Renderer renderer(false);
  renderer.SetCloud(Sheet(240, 160));
  render::OffscreenTarget target(320, 180);
  const auto golden = avt::test::TestDataDir() / "render/golden";
  struct Case {
    const char* name;
    render::CloudColoring coloring;
    std::array<float, 2> range;
    double zoom;
  };
  for (const Case& c : {Case{"cloud_distance", render::CloudColoring::kDistanceToModel, {0.0f, 0.05f}, 1.0},
                        Case{"cloud_depth", render::CloudColoring::kDepth, {1.2f, 1.8f}, 1.0},
                        Case{"cloud_height", render::CloudColoring::kHeight, {-0.05f, 0.05f}, 1.0},
                        Case{"cloud_zoom2", render::CloudColoring::kDistanceToModel, {0.0f, 0.05f}, 2.0}}) {
    render::Frame frame;
    frame.coloring = c.coloring;
    frame.range = c.range;
    frame.markers.push_back({Eigen::Vector3d(0.1, 0.05, 0.04), 0.03, render::FromBytes(20, 110, 36), true});
    render::Camera camera = TestCamera();
    camera.zoom = c.zoom;
    target.Bind();
    renderer.Render(frame, camera, 320, 180);
    CAPTURE(c.name);
    // a fixed synthetic cloud: measured identical on llvmpipe; the room is for a Mesa point release
    avt::test::CheckGolden(target.Read(), golden / (std::string(c.name) + ".png"),
                           {2, 0.0005, 0.1, "fixed synthetic cloud; room for Mesa's rasteriser"});
  }
}
