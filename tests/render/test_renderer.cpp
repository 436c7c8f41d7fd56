// The renderer through EGL on Mesa (llvmpipe here): exact state colours, the shader's colormap
// against the CPU's, determinism, the cloud buffer, goldens of a colormapped cloud and a zoom.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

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
  software.set_cloud_path(render::CloudPath::kPoints);  // the GL points path, as on a GPU
  std::vector<render::CloudPoint> big(1100000, render::CloudPoint{0, 0, 0, 0});
  software.SetCloud(big);
  CHECK(software.cloud_size() == 1100000);
  CHECK(software.cloud_stride() == 16);  // 1.1 M points, at most 70 k drawn
  render::Frame frame;
  software.Render(frame, TestCamera(), 64, 64);
  CHECK(software.uploaded_bytes() == 1100000 * sizeof(render::CloudPoint));
  software.Render(frame, TestCamera(), 64, 64);
  CHECK(software.uploaded_bytes() == 0);
  software.UpdateCloud(307200, big.data(), 307200);  // one Kinect v1 frame of the four cameras
  software.UpdateCloud(614400, big.data(), 1000);
  software.Render(frame, TestCamera(), 64, 64);
  CHECK(software.uploaded_bytes() == (307200 + 1000) * sizeof(render::CloudPoint));  // the range changed
  CHECK_THROWS(software.UpdateCloud(1000000, big.data(), 200000));
  CHECK_THROWS(software.UpdateCloud(1100001, big.data(), 0));
  // the splat path: every point, the view uploaded (a word a pixel), not the cloud
  software.set_cloud_path(render::CloudPath::kSplat);
  software.UpdateCloud(0, big.data(), 1000);
  software.Render(frame, TestCamera(), 64, 64);
  CHECK(software.uploaded_bytes() == 64 * 64 * 4);
  CHECK(render::Renderer(true).cloud_path() == render::CloudPath::kSplat);
  render::Renderer gpu(false);
  gpu.SetCloud(big);
  CHECK(gpu.cloud_stride() == 1);
  CHECK(gpu.cloud_path() == render::CloudPath::kPoints);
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

// The splat path (render::CloudSplat) against GL's own points: the same frame drawn both ways.
TEST_CASE("the splat path draws what GL's points draw: the same pixels, colours and occlusion by the meshes") {
  Context().MakeCurrent();
  render::Renderer points(false);  // GL_POINTS, every point
  render::Renderer splat(true);    // the software default: every point splatted on the CPU
  REQUIRE(points.cloud_path() == render::CloudPath::kPoints);
  REQUIRE(splat.cloud_path() == render::CloudPath::kSplat);
  // the sheet and, above its left half, a second sheet 3 cm higher (points in front of points), a
  // ball in front of both (a mesh hiding points) and one that the upper sheet's points pierce
  std::vector<render::CloudPoint> cloud = Sheet(240, 160);
  for (int i = 0; i < 120; ++i) {
    for (int j = 0; j < 80; ++j) cloud.push_back({-0.3f + 0.3f * i / 119, -0.2f + 0.2f * j / 79, 0.03f, 0.04f});
  }
  points.SetCloud(cloud);
  splat.SetCloud(cloud);
  render::OffscreenTarget target(320, 180);
  for (const float size : {1.0f, 2.0f, 3.0f, 5.0f}) {
    for (const auto coloring : {render::CloudColoring::kDistanceToModel, render::CloudColoring::kDepth,
                                render::CloudColoring::kHeight}) {
      render::Frame frame;
      frame.coloring = coloring;
      frame.range = coloring == render::CloudColoring::kDepth ? std::array<float, 2>{1.2f, 1.8f}
                                                              : std::array<float, 2>{0.0f, 0.05f};
      frame.point_size = size;
      frame.legend = false;
      frame.markers.push_back({Eigen::Vector3d(0.1, 0.05, 0.04), 0.03, render::FromBytes(20, 110, 36), true});
      frame.markers.push_back({Eigen::Vector3d(-0.15, -0.1, 0.03), 0.02, render::FromBytes(200, 40, 200), true});
      target.Bind();
      points.Render(frame, TestCamera(), 320, 180);
      const render::Image a = target.Read();
      splat.Render(frame, TestCamera(), 320, 180);
      const render::Image b = target.Read();
      const render::ImageDifference d = render::Compare(b, a, 3);
      CAPTURE(size);
      const std::string name = render::CloudColoringName(coloring);
      CAPTURE(name);
      if (std::getenv("AVT_SPLAT_DUMP")) {
        render::WritePng(a, avt::test::BinaryDir() / ("test-output/splat_points_" + name + std::to_string(int(size)) + ".png"));
        render::WritePng(b, avt::test::BinaryDir() / ("test-output/splat_splat_" + name + std::to_string(int(size)) + ".png"));
        render::WritePng(render::Difference(b, a), avt::test::BinaryDir() / ("test-output/splat_diff_" + name + std::to_string(int(size)) + ".png"));
      }
      MESSAGE("splat vs GL points, " << size << " px, " << name << ": max " << d.max
                                     << ", mean " << d.mean << ", " << d.pixels_over << " pixels over 3");
      // measured here: the same pixels covered (the splat snaps to llvmpipe's 1/256 px and takes
      // its tie rule); colours within 2/255 (the colormap index is 8 bits, GL's value a float)
      // but where squares of points at the same 24-bit depth overlap: GL keeps the first drawn, the
      // splat the lower colour index, a step or two away in the depth colouring's steep red end
      // (5-px points: 341 pixels over 3, max 7)
      CHECK(d.same_size);
      CHECK(d.max <= (size <= 2.0f ? 3 : 8));
      CHECK(d.pixels_over <= 320 * 180 / 100);  // 1 %
      CHECK(d.mean < 0.5);
    }
  }
  CHECK(splat.uploaded_bytes() == 320 * 180 * 4);  // the splatted view: one word a pixel
}

TEST_CASE("the splat: the same words on 1, 2 and 3 threads, in any order of the points, decimated by a stride") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  std::vector<render::CloudPoint> cloud(200000);
  for (auto& p : cloud) p = {u(rng), u(rng), 0.1f * u(rng), 0.05f + 0.1f * u(rng)};
  const render::RenderView rv = render::ViewOf(TestCamera(), 640.0 / 360.0);
  render::SplatView v;
  v.view_projection = rv.projection * rv.view;
  v.eye_B = rv.eye_B;
  v.width = 640;
  v.height = 360;
  render::CloudSplat one(1), two(2), three(3);
  const std::vector<uint32_t> a = one.Splat(cloud.data(), cloud.size(), v);
  CHECK(two.Splat(cloud.data(), cloud.size(), v) == a);
  CHECK(three.Splat(cloud.data(), cloud.size(), v) == a);
  std::vector<render::CloudPoint> shuffled = cloud;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  CHECK(two.Splat(shuffled.data(), shuffled.size(), v) == a);
  const size_t covered = static_cast<size_t>(std::count_if(a.begin(), a.end(), [](uint32_t w) { return w != render::CloudSplat::kEmpty; }));
  CHECK(covered > 15000);  // the 0.6 m square from 1.5 m (18 190 pixels here)
  // every 3rd point (shares of whole strides: the same points whatever the threads)
  std::vector<render::CloudPoint> third;
  for (size_t i = 0; i < cloud.size(); i += 3) third.push_back(cloud[i]);
  const std::vector<uint32_t> c = one.Splat(third.data(), third.size(), v);
  CHECK(two.Splat(cloud.data(), cloud.size(), v, 3) == c);
  CHECK(three.Splat(cloud.data(), cloud.size(), v, 3) == c);
  CHECK(c != a);
}

TEST_CASE("the splat: one point is a square of point_size pixels where GL puts it; NaN, behind the eye, outside: nothing") {
  render::SplatView v;  // clip space = B: x, y in [-1, 1] across a 256 x 128 view, depth z
  v.width = 256;
  v.height = 128;
  v.coloring = render::CloudColoring::kHeight;
  v.range_min = -1.0f;
  v.range_max = 1.0f;
  render::CloudSplat splat(2);
  auto covered = [&](const std::vector<uint32_t>& words, std::vector<int>* pixels) {
    pixels->clear();
    for (size_t i = 0; i < words.size(); ++i) {
      if (words[i] != render::CloudSplat::kEmpty) pixels->push_back(static_cast<int>(i));
    }
  };
  std::vector<int> px;
  // at window (64.3, 32.0): a 2-px square takes the pixels whose centres are in [c - 1, c + 1):
  // x 63, 64 (across the 64-px tile edge), y 31, 32; a 3-px one x 63..65, y 30..32 (of the centres
  // 30.5 and 33.5, both 1.5 from y = 32.0, the lower one: [c - s/2, c + s/2), llvmpipe's rule)
  const float x = 64.3f / 128.0f - 1.0f, y = 32.0f / 64.0f - 1.0f;
  const render::CloudPoint p{x, y, 0.5f, 0.0f};
  covered(splat.Splat(&p, 1, v), &px);
  CHECK(px == std::vector<int>{31 * 256 + 63, 31 * 256 + 64, 32 * 256 + 63, 32 * 256 + 64});
  const uint32_t word = splat.Splat(&p, 1, v)[32 * 256 + 64];
  CHECK(std::abs(render::CloudSplat::Depth(word) - 0.75) < 1e-6);  // z 0.5 in clip space: window depth 0.75
  CHECK(render::CloudSplat::ColormapIndex(word) == 191);             // height 0.5 of [-1, 1]: 0.75 * 255
  v.point_size = 3.0f;
  covered(splat.Splat(&p, 1, v), &px);
  CHECK(px.size() == 9);
  CHECK(px.front() == 30 * 256 + 63);
  CHECK(px.back() == 32 * 256 + 65);
  v.point_size = 2.0f;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<render::CloudPoint> dropped{{nan, 0.0f, 0.0f, 0.0f},
                                                {0.0f, 0.0f, nan, 0.0f},
                                                {0.0f, 0.0f, 1.5f, 0.0f},    // beyond the far plane
                                                {1.2f, 0.0f, 0.0f, 0.0f}};   // right of the view
  covered(splat.Splat(dropped.data(), dropped.size(), v), &px);
  CHECK(px.empty());
  // behind the eye: w < 0
  v.view_projection(3, 3) = -1.0f;
  covered(splat.Splat(&p, 1, v), &px);
  CHECK(px.empty());
  // a NaN distance colours as the shader's clamp does: the colormap's low end
  v.view_projection(3, 3) = 1.0f;
  v.coloring = render::CloudColoring::kDistanceToModel;
  const render::CloudPoint q{x, y, 0.5f, nan};
  CHECK(render::CloudSplat::ColormapIndex(splat.Splat(&q, 1, v)[32 * 256 + 64]) == 0);
  // the nearer of two points on a pixel wins
  const std::vector<render::CloudPoint> two{{x, y, 0.5f, 0.0f}, {x, y, -0.5f, 0.0f}};
  CHECK(std::abs(render::CloudSplat::Depth(splat.Splat(two.data(), 2, v)[32 * 256 + 64]) - 0.25) < 1e-6);
}
