// The headset path against a real OpenXR runtime through Debian's Khronos loader: Monado with its
// null compositor and simulated HMD (../shared/openxr; XR_RUNTIME_JSON selects it), on the GLX
// binding of a window under Xvfb, with the Khronos core validation layer enabled for every session
// and its report read back: zero validation errors is a check of every test here.
//
// Skipped (exit 77, the reason printed) where there is no runtime or no X display.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <doctest/doctest.h>
#include <epoxy/gl.h>

#include "avt/app/platform.h"
#include "avt/app/scene.h"
#include "avt/app/xr.h"
#include "avt/config/cell_config.h"
#include "avt/render/renderer.h"
#include "avt/safety/supervisor.h"
#include "avt/xr/headset.h"
#include "golden.h"
#include "sanitized.h"
#include "test_support.h"

namespace avt::test {

std::filesystem::path ValidationReport() { return BinaryDir() / "test-scratch" / "xr" / "validation.txt"; }

std::string SkipReason() {
  const char* runtime = std::getenv("XR_RUNTIME_JSON");
  if (!runtime || !*runtime) {
    return "no OpenXR runtime: XR_RUNTIME_JSON is not set (.ci/run points it at "
           "../shared/openxr/monado-null/openxr_monado.json; docs/XR.md)";
  }
  if (!std::filesystem::exists(runtime)) return std::string("no OpenXR runtime: XR_RUNTIME_JSON names ") + runtime + ", which is not there";
  if (!std::getenv("DISPLAY")) return "no X display (the GLX binding's test runs under xvfb-run)";
  const auto dir = ScratchDir("xr");
  setenv("XDG_CONFIG_HOME", dir.c_str(), 1);  // Monado's config folder, not the home's
  setenv("XRT_NULL_COMPOSITOR_FPS", "90", 1);
  setenv("XR_CORE_VALIDATION_EXPORT_TYPE", "text", 1);
  setenv("XR_CORE_VALIDATION_FILE_NAME", ValidationReport().c_str(), 1);
  return {};
}

}  // namespace avt::test

namespace {

using avt::app::XrFrameResult;
using avt::app::XrPresenter;

struct Rig {
  std::unique_ptr<avt::app::Platform> platform = avt::app::MakeGlfwPlatform(320, 240, "test_xr_runtime");
  avt::config::CellConfig cell = avt::config::LoadCellConfig(avt::test::SourceDir() / "assets/cells/teleoperation.toml");
  avt::render::Renderer renderer{true};
  avt::app::AvScene scene{cell, &renderer};
  Rig() { scene.SimulateCloud(scene.X_BW(), scene.X_BW(), 200000); }
};

Rig& TheRig() {
  static Rig rig;
  return rig;
}

// The cell at its home pose in state `indicator`, as a headset draws it (no 2-D legend).
avt::render::Frame HomeFrame(avt::safety::State indicator = avt::safety::State::kFar, bool cloud = true) {
  Rig& rig = TheRig();
  avt::app::CellFrameState state;
  state.SetJoints(rig.cell.robot.home);
  state.indicator = static_cast<int>(indicator);
  avt::render::Frame frame = rig.scene.MakeFrame(state);
  frame.legend = false;
  frame.show_cloud = cloud;
  return frame;
}

std::unique_ptr<avt::xr::Headset> Open(int width = 0, int height = 0) {
  avt::xr::HeadsetOptions o;
  std::string why;
  REQUIRE_MESSAGE(TheRig().platform->XrBinding(&o.graphics, &why), why);
  o.validation = true;
  o.width = width;
  o.height = height;
  return std::make_unique<avt::xr::Headset>(o);
}

// The layer's report of the instance just closed: its VALID_ERROR lines.
int ReportedErrors(std::string* first) {
  std::ifstream in(avt::test::ValidationReport());
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.find("VALID_ERROR") != std::string::npos && n++ == 0) *first = line;
  }
  return n;
}

// Frames until `rendered` of them were drawn with tracked views (bounded: 20 s, 5000 turns).
std::vector<XrFrameResult> Run(XrPresenter& p, const avt::render::Frame& frame, int rendered,
                               std::vector<std::array<avt::render::Image, 2>>* captures = nullptr) {
  std::vector<XrFrameResult> out;
  // 600 frames take 7.4-8.0 s here; under ASan over 20 s
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(avt::test::kSanitized ? 120 : 20);
  for (int turn = 0; turn < 5000 && static_cast<int>(out.size()) < rendered && std::chrono::steady_clock::now() < deadline; ++turn) {
    std::array<avt::render::Image, 2> eyes;
    const XrFrameResult f = p.Frame(frame, {}, 0, 0, captures ? &eyes : nullptr);
    if (!f.submitted) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (f.rendered && f.timing.views_valid) {
      out.push_back(f);
      if (captures) captures->push_back(std::move(eyes));
    }
  }
  return out;
}

// The centre of the pixels of exactly this colour (pixel centres at +0.5), and how many.
int Centroid(const avt::render::Image& im, uint8_t r, uint8_t g, uint8_t b, Eigen::Vector2d* c) {
  int n = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const uint8_t* p = im.At(x, y);
      if (p[0] == r && p[1] == g && p[2] == b) {
        sum += Eigen::Vector2d(x + 0.5, y + 0.5);
        ++n;
      }
    }
  }
  if (n) *c = sum / n;
  return n;
}

Eigen::Vector2d Predicted(const avt::render::RenderView& eye, const Eigen::Vector3d& p_B, int w, int h) {
  const Eigen::Vector3d p_E = (eye.view.cast<double>() * p_B.homogeneous()).head<3>();
  Eigen::Vector2d px(-1, -1);
  avt::xr::ProjectToPixel(eye.projection, p_E, w, h, &px);
  return px;
}

void CheckNoValidationError(const avt::xr::Headset& headset) {
  INFO("the messenger's first error: " << headset.messages().first_error);
  CHECK(headset.validation_enabled());
  CHECK(headset.messages().errors == 0);
}

void CheckReportClean() {
  std::string first;
  const int errors = ReportedErrors(&first);
  INFO("the validation layer's report: " << first);
  CHECK(errors == 0);
}

}  // namespace

TEST_CASE("a marker's disparity between the eyes is the one the eye poses and projections predict") {
  Rig& rig = TheRig();
  {
    auto headset = Open(512, 512);
    MESSAGE("runtime: " << headset->runtime() << ", " << headset->system() << ", recommended "
                        << headset->recommended_width() << "x" << headset->recommended_height() << ", depth "
                        << std::string(headset->submits_depth() ? "submitted" : "not offered"));
    CHECK(headset->colour_format() == GL_SRGB8_ALPHA8);
    XrPresenter presenter(headset.get(), &rig.renderer, rig.scene.WorkpieceCentre());
    avt::render::Frame frame = HomeFrame(avt::safety::State::kEngaged);
    // a magenta ball 12 cm above the workpiece's centre, in no other colour of the scene
    const Eigen::Vector3d marker = rig.scene.WorkpieceCentre() + Eigen::Vector3d(0.0, 0.0, 0.12);
    frame.markers.push_back({marker, 0.01, avt::render::FromBytes(255, 0, 255), true});
    std::vector<std::array<avt::render::Image, 2>> eyes;
    const auto frames = Run(presenter, frame, 3, &eyes);
    REQUIRE(frames.size() == 3);
    const XrFrameResult& f = frames.back();
    const auto& images = eyes.back();
    std::array<Eigen::Vector2d, 2> seen, predicted;
    for (int e = 0; e < 2; ++e) {
      REQUIRE(images[e].width == 512);
      REQUIRE(Centroid(images[e], 255, 0, 255, &seen[e]) > 20);
      predicted[e] = Predicted(f.eyes[e], marker, 512, 512);
      INFO("eye " << e << ": seen (" << seen[e].x() << ", " << seen[e].y() << "), predicted (" << predicted[e].x() << ", "
                  << predicted[e].y() << ")");
      CHECK((seen[e] - predicted[e]).norm() < 1.0);
    }
    const double disparity = seen[0].x() - seen[1].x(), expected = predicted[0].x() - predicted[1].x();
    MESSAGE("disparity: " << disparity << " px seen, " << expected << " px predicted (eyes "
                          << (f.timing.views[0].X_LE.translation() - f.timing.views[1].X_LE.translation()).norm() * 1e3
                          << " mm apart)");
    CHECK(std::abs(disparity - expected) < 1.0);
    CHECK(std::abs(expected) > 5.0);  // a mono render would show none
    // the state colours exact in both eyes (no sRGB conversion on the way)
    const auto engaged = avt::safety::StateColor(avt::safety::State::kEngaged);
    for (int e = 0; e < 2; ++e) {
      Eigen::Vector2d c;
      const int n = Centroid(images[e], engaged.r, engaged.g, engaged.b, &c);
      MESSAGE("eye " << e << ": " << n << " pixels of the engaged colour");
      CHECK(n > 50);
    }
    avt::render::WritePng(images[0], avt::test::BinaryDir() / "test-scratch" / "xr_left.png");
    avt::render::WritePng(images[1], avt::test::BinaryDir() / "test-scratch" / "xr_right.png");
    CheckNoValidationError(*headset);
  }
  CheckReportClean();
}

TEST_CASE("600 frames at 90 Hz with the scene and the cloud: every call succeeds, missed frames counted") {
  Rig& rig = TheRig();
  {
    auto headset = Open();
    XrPresenter presenter(headset.get(), &rig.renderer, rig.scene.WorkpieceCentre());
    const avt::render::Frame frame = HomeFrame();
    const auto t0 = std::chrono::steady_clock::now();
    const auto frames = Run(presenter, frame, 600);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    REQUIRE(frames.size() == 600);
    const auto& st = headset->stats();
    const double period_ms = frames.back().timing.predicted_period * 1e-6;
    MESSAGE("600 frames in " << s << " s (" << 600 / s << " Hz; the runtime's period " << period_ms << " ms): "
                             << st.missed << " display periods missed, xrWaitFrame " << st.wait_ms / st.frames
                             << " ms mean (longest " << st.max_wait_ms << "), the cloud at stride "
                             << rig.renderer.cloud_stride());
    CHECK(period_ms == doctest::Approx(1000.0 / 90.0).epsilon(0.01));
    CHECK(st.rendered >= 600);
    CHECK(st.sessions == 1);
    CheckNoValidationError(*headset);
  }
  CheckReportClean();
}

TEST_CASE("session cycles: exit requested -> STOPPING -> ended -> EXITING -> a new session begins, three times") {
  Rig& rig = TheRig();
  {
    auto headset = Open();
    XrPresenter presenter(headset.get(), &rig.renderer, rig.scene.WorkpieceCentre());
    avt::render::Frame frame = rig.scene.MakeFrame({});
    frame.show_cloud = false;
    for (int cycle = 0; cycle < 3; ++cycle) {
      REQUIRE(Run(presenter, frame, 5).size() == 5);
      CHECK(headset->running());
      headset->RequestExit();
      // the runtime takes the session to STOPPING (we end it) and then EXITING
      for (int i = 0; i < 2000 && headset->ended().empty(); ++i) presenter.Frame(frame, {});
      CHECK(headset->state() == avt::xr::SessionState::kExiting);
      CHECK_FALSE(headset->running());
      CHECK(headset->ended().find("EXITING") != std::string::npos);
      headset->Restart();
      CHECK(headset->ended().empty());
    }
    REQUIRE(Run(presenter, frame, 5).size() == 5);
    CHECK(headset->stats().sessions == 4);
    CheckNoValidationError(*headset);
  }
  CheckReportClean();
}

TEST_CASE("the head turning (SIMULATED_ROTATE): the image follows the pose located for each frame") {
  setenv("SIMULATED_ROTATE", "1", 1);  // read by Monado's simulated HMD when the instance starts
  Rig& rig = TheRig();
  {
    auto headset = Open(256, 256);
    XrPresenter presenter(headset.get(), &rig.renderer, rig.scene.WorkpieceCentre());
    avt::render::Frame frame = HomeFrame(avt::safety::State::kFar, false);
    const Eigen::Vector3d marker = rig.scene.WorkpieceCentre() + Eigen::Vector3d(0.0, 0.0, 0.12);
    frame.markers.push_back({marker, 0.012, avt::render::FromBytes(255, 0, 255), true});
    std::vector<std::array<avt::render::Image, 2>> eyes;
    const auto frames = Run(presenter, frame, 30, &eyes);
    REQUIRE(frames.size() == 30);
    avt::render::WritePng(eyes.front()[0], avt::test::BinaryDir() / "test-scratch" / "xr_rotate_first.png");
    avt::render::WritePng(eyes.back()[0], avt::test::BinaryDir() / "test-scratch" / "xr_rotate_last.png");
    int checked = 0;
    double moved = 0.0;
    Eigen::Vector2d first(0, 0);
    for (size_t k = 0; k < frames.size(); k += 5) {
      Eigen::Vector2d seen;
      if (Centroid(eyes[k][0], 255, 0, 255, &seen) < 10) continue;  // turned away
      const Eigen::Vector2d predicted = Predicted(frames[k].eyes[0], marker, 256, 256);
      INFO("frame " << k << ": seen (" << seen.x() << ", " << seen.y() << "), predicted (" << predicted.x() << ", " << predicted.y() << ")");
      CHECK((seen - predicted).norm() < 1.0);
      if (checked++ == 0) first = seen;
      moved = std::max(moved, (seen - first).norm());
    }
    const Eigen::Quaterniond q0(frames.front().timing.X_L_head.linear()), q1(frames.back().timing.X_L_head.linear());
    MESSAGE(checked << " frames checked; the head turned " << q0.angularDistance(q1) * 180.0 / M_PI
                    << " deg over 30 frames, the marker moved up to " << moved << " px");
    CHECK(checked >= 3);
    CHECK(moved > 3.0);
    CheckNoValidationError(*headset);
  }
  unsetenv("SIMULATED_ROTATE");
  CheckReportClean();
}

namespace {

struct Command {
  int status = -1;
  std::string output;
};

Command Execute(const std::string& command) {
  Command c;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe);
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) {
    const std::string line = buffer;
    // Monado's harmless lines (../shared/openxr/README.md) kept out of the failure messages
    if (line.find("Frame late by") == std::string::npos && line.find("Dropping old missed frame") == std::string::npos) c.output += line;
  }
  c.status = pclose(pipe);
  return c;
}

int CountColour(const avt::render::Image& im, const avt::safety::Rgb& c) {
  Eigen::Vector2d unused;
  return Centroid(im, c.r, c.g, c.b, &unused);
}

}  // namespace

TEST_CASE("snapshot --xr (EGL, no display): the two eyes as submitted, stereo goldens of the cell") {
  const auto dir = avt::test::ScratchDir("xr_snapshot");
  const auto left = dir / "left.png", right = dir / "right.png";
  const Command c = Execute(std::string(AVT_EXECUTABLE) + " snapshot --xr --size 256x256 --points 50000 --out " +
                            left.string() + "," + right.string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK(c.output.find("Monado: Simulated HMD, 256x256 per eye") != std::string::npos);
  const auto l = avt::render::ReadPng(left), r = avt::render::ReadPng(right);
  // not one image twice: the eyes see the cell from 63 mm apart
  const avt::render::ImageDifference d = avt::render::Compare(l, r, 2);
  MESSAGE(d.pixels_over << " pixels differ between the eyes");
  CHECK(d.pixels_over > 2000);
  // the state colour (the cell alone, no run: the first state, 0) exact in both eyes
  const auto shown = avt::safety::StateColor(static_cast<avt::safety::State>(0));
  CHECK(CountColour(l, shown) > 30);
  CHECK(CountColour(r, shown) > 30);
  const avt::test::GoldenTolerance pose{2, 0.025, 1.5,
                                        "Monado's simulated head wobbles (pitch and roll too) with the time since its "
                                        "device was made; the placement is recentred on the drawn frame's heading and "
                                        "position only, so the first frame's moment moves the cell and its 50 000 "
                                        "cloud dots by a pixel (measured 2026-12-20: 0.18-0.94 % of the pixels over 2 "
                                        "run to run standalone, 1.1-1.3 % in this test, with this build and with the "
                                        "build before it alike; 51 pixels once before)"};
  if (avt::test::kSanitized) {
    // the head moves between the recentring and the frame drawn; ASan's slowness lets it move
    // further (measured: 2.5 % of the pixels over 2, mean 1.5)
    MESSAGE("sanitized build: the stereo goldens are compared in the normal build only");
  } else {
    avt::test::CheckGolden(l, avt::test::TestDataDir() / "xr/golden/cell_left.png", pose);
    avt::test::CheckGolden(r, avt::test::TestDataDir() / "xr/golden/cell_right.png", pose);
  }
}

TEST_CASE("the treatment map in the headset: both eyes draw it on the door (docs/TREATMENT.md)") {
  const auto dir = avt::test::ScratchDir("xr_treatment");
  // the default cell's automatic run up to 45 s, with and without the map, the same head
  auto shoot = [&](const std::string& name, const std::string& treatment) {
    const auto left = dir / (name + "_left.png"), right = dir / (name + "_right.png");
    const Command c = Execute(std::string(AVT_EXECUTABLE) + " snapshot --xr --size 320x320 --points 0 --time 45 --cell " +
                              (avt::test::SourceDir() / "assets/cells/default.toml").string() + treatment + " --out " +
                              left.string() + "," + right.string());
    INFO(c.output);
    REQUIRE(c.status == 0);
    return std::make_pair(avt::render::ReadPng(left), avt::render::ReadPng(right));
  };
  const auto bare = shoot("bare", "");
  const auto mapped = shoot("mapped", " --treatment force_time");
  // the map's colours where the door was bare: the colormap's saturated hues (the bare door is grey)
  auto coloured = [](const avt::render::Image& im) {
    int n = 0;
    for (int y = 0; y < im.height; ++y) {
      for (int x = 0; x < im.width; ++x) {
        const uint8_t* p = im.At(x, y);
        const int hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
        const bool orange = p[0] > p[1] && p[1] > p[2];  // the robot's own colour
        n += hi - lo > 90 && !orange;
      }
    }
    return n;
  };
  const int left = coloured(mapped.first) - coloured(bare.first), right = coloured(mapped.second) - coloured(bare.second);
  MESSAGE("the map's pixels in the eyes: left " << left << ", right " << right);
  CHECK(left > 40);
  CHECK(right > 40);
}

TEST_CASE("gui --xr: validated, the window mirrors the left eye; the runtime failing mid-session with the operator engaged") {
  const auto dir = avt::test::ScratchDir("xr_gui");
  const auto shot = dir / "shot.png";
  const std::string gui = std::string(AVT_EXECUTABLE) + " gui --record " + (dir / "session.mcap").string() + " --points 60000 --size 640x480 --xr-validation --screenshot " + shot.string();
  {  // a plain run: the mirror shows the cell, the state's colour in it
    const Command c = Execute(gui + " --duration 2.5");
    INFO(c.output);
    REQUIRE(c.status == 0);
    CHECK(c.output.find("--xr: the headset: Monado: Simulated HMD") != std::string::npos);
    CHECK(c.output.find("(core validation layer on)") != std::string::npos);
    CHECK(c.output.find("; no validation error") != std::string::npos);
    const auto image = avt::render::ReadPng(shot);
    const int near = CountColour(image, avt::safety::StateColor(avt::safety::State::kNear));
    MESSAGE(near << " pixels of the near colour in the mirrored eye");
    CHECK(near > 20);
    CheckReportClean();
  }
  {  // engaged at 0.5 s; the runtime "fails" after 40 frames: the desktop takes over, the robot stops
    const Command c = Execute(gui + " --duration 5 --xr-fail-after 40 --inject 0.5:space");
    INFO(c.output);
    REQUIRE(c.status == 0);
    const auto engaged = c.output.find("supervisor: near -> engaged");
    const auto stopped = c.output.find("--xr: the headset stopped (xrWaitFrame: XR_ERROR_RUNTIME_FAILURE");
    const auto released = c.output.find("supervisor: engaged -> near");
    REQUIRE(engaged != std::string::npos);
    REQUIRE(stopped != std::string::npos);
    CHECK(c.output.find("back to the desktop window; the robot stopped (a lost view releases the deadman)") != std::string::npos);
    if (avt::test::kSanitized && released == std::string::npos) {
      // under ASan the GUI draws ~12 frames a second: the 40 headset frames can end before the
      // injected engage (measured: engaged at 4.0 s, after the headset had stopped)
      MESSAGE("sanitized build: the headset stopped before the engage; the order is checked in the normal build");
      return;
    }
    REQUIRE(released != std::string::npos);
    CHECK(engaged < stopped);
    CHECK(stopped < released);
    // the deadman key is still held: it does not engage again until let go and pressed anew
    CHECK(c.output.find("state at the end: near") != std::string::npos);
    CHECK(c.output.find("; no validation error") != std::string::npos);
    CheckReportClean();
  }
}
