// org.avteleop.freenect, the Kinect v1 plugin, end to end through libfreenect's replay library:
// a dump in fakenect's format (INDEX.txt + one-line-header PGMs of raw 11-bit depth) generated
// from depth images of the simulated door, replayed at its recorded 30 Hz. The frames must come
// out in order, at the dump's pace, with the depths the raw values mean, and back-project onto the
// door; the end of the dump stops the camera with a message; fakenect without a dump is an error,
// not an exit.
#include <dlfcn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

#include <doctest/doctest.h>

#include "avt/config/document.h"
#include "avt/geometry/door_panel.h"
#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/plugin_library.h"
#include "avt/render/depth_renderer.h"
#include "avt/render/egl_context.h"
#include "avt/vision/cloud.h"
#include "avt/vision/depth_camera.h"
#include "kinect_raw.h"
#include "test_support.h"

using namespace avt;

namespace {

const Eigen::Vector3d kEye(0.95, 0.55, 1.05), kTarget(0.5, 0.0, 0.28);

Eigen::Isometry3d Door(double lift) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.5, 0.0, 0.27 + lift);
  return X;
}

// Six frames, the door 1 cm higher in each, 1/30 s apart, as fakenect-record writes them: raw
// 11-bit values, host byte order, after a one-line PGM header. Returns the rendered depths.
std::vector<std::vector<float>> WriteDump(const std::filesystem::path& dir) {
  render::EglContext context;
  const vision::CameraIntrinsics k = vision::KinectV1();
  render::DepthRenderer renderer(k);
  const int door = renderer.AddMesh(geometry::DoorPanel().MakeMesh());
  const Eigen::Isometry3d X_BC = vision::LookAt(kEye, kTarget);
  std::ofstream index(dir / "INDEX.txt");
  std::vector<std::vector<float>> frames;
  for (int i = 0; i < 6; ++i) {
    std::vector<float> depth;
    renderer.Render({{door, Door(0.01 * i)}}, X_BC, &depth);
    std::vector<uint16_t> raw(depth.size());
    for (size_t p = 0; p < depth.size(); ++p) raw[p] = avt::plugins::kinect::MetresToRaw(depth[p]);
    char name[64];
    std::snprintf(name, sizeof name, "d-%.6f-%u-depth.pgm", 100.0 + i / 30.0, 1000u * static_cast<unsigned>(i));
    std::ofstream pgm(dir / name, std::ios::binary);
    pgm << "P5 640 480 2047\n";
    pgm.write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size() * sizeof(uint16_t)));
    index << name << "\n";
    frames.push_back(std::move(depth));
  }
  return frames;
}

std::unique_ptr<plugin_host::PluginInstance> Camera(std::shared_ptr<plugin_host::PluginLibrary> lib,
                                                    plugin_host::HostClock* clock, std::string* log) {
  const auto doc = config::Document::ParseString("eye = [0.95, 0.55, 1.05]\ntarget = [0.5, 0.0, 0.28]\n", "kinect.toml",
                                                 avt::test::SourceDir());
  return plugin_host::PluginInstance::Create(
      lib, "org.avteleop.freenect", "kinect", doc->AsOpaqueTable(), clock,
      [log](avt_log_severity_t, const std::string& source, const std::string& m) { *log += source + ": " + m + "\n"; });
}

}  // namespace

TEST_CASE("the raw-to-metres fit is a Kinect's: monotonic, ~3 mm a step at 1 m, invertible") {
  using namespace avt::plugins::kinect;
  CHECK(RawToMetres(kRawInvalid) == 0.0);
  CHECK(MetresToRaw(0.0) == kRawInvalid);
  CHECK(MetresToRaw(std::nan("")) == kRawInvalid);
  double previous = 0.0;
  for (uint16_t raw = 0; raw < 1090; ++raw) {  // to ~10 m
    const double z = RawToMetres(raw);
    CHECK(z > previous);
    previous = z;
    CHECK(MetresToRaw(z) == raw);
  }
  const uint16_t at1m = MetresToRaw(1.0);
  const double step = RawToMetres(static_cast<uint16_t>(at1m + 1)) - RawToMetres(at1m);
  MESSAGE("raw " << at1m << " at 1 m, one step " << step * 1e3 << " mm; at 2 m "
                 << (RawToMetres(static_cast<uint16_t>(MetresToRaw(2.0) + 1)) - RawToMetres(MetresToRaw(2.0))) * 1e3 << " mm");
  CHECK(step > 0.002);
  CHECK(step < 0.004);
}

TEST_CASE("org.avteleop.freenect replays a generated dump through fakenect") {
  // libfreenect.so.0.5 resolves to the replay library already loaded under that soname
  REQUIRE(dlopen(AVT_FAKENECT_LIBRARY, RTLD_NOW | RTLD_GLOBAL) != nullptr);
  auto lib = std::shared_ptr<plugin_host::PluginLibrary>(
      plugin_host::PluginLibrary::Open(avt::test::BinaryDir() / "lib/avteleop/plugins/avt_depth_freenect.so"));
  plugin_host::HostClock clock;
  clock.SetSimulated(false);

  // fakenect exits the process when FAKENECT_PATH is missing: the plugin refuses first
  unsetenv("FAKENECT_PATH");
  std::string refused;
  CHECK_THROWS(Camera(lib, &clock, &refused));
  MESSAGE(refused);
  CHECK(refused.find("FAKENECT_PATH") != std::string::npos);

  const auto dir = avt::test::ScratchDir("fakenect_dump");
  const auto rendered = WriteDump(dir);
  setenv("FAKENECT_PATH", dir.c_str(), 1);
  std::string log;
  auto camera = Camera(lib, &clock, &log);
  INFO(log);
  const auto* depth = static_cast<const avt_plugin_depth_t*>(camera->plugin()->get_extension(camera->plugin(), AVT_EXT_DEPTH));
  REQUIRE(depth);
  avt_depth_intrinsics_t k{};
  depth->get_intrinsics(camera->plugin(), &k);
  CHECK(k.width == 640);
  CHECK(k.height == 480);
  camera->Activate(0.005);

  // poll at 200 Hz on the wall clock, as a cell would
  std::vector<std::vector<float>> frames;
  std::vector<double> arrivals;
  const auto start = std::chrono::steady_clock::now();
  bool stopped = false;
  for (uint64_t tick = 0; std::chrono::steady_clock::now() - start < std::chrono::seconds(5); ++tick) {
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    avt_update_context_t context{sizeof(avt_update_context_t), 0, tick, now, 0.005};
    if (!camera->Update(context)) {
      camera->FinishStop();
      stopped = true;
      break;
    }
    avt_depth_frame_t frame{};
    frame.struct_size = sizeof frame;
    if (depth->acquire_frame(camera->plugin(), &frame) == AVT_OK) {
      REQUIRE(frame.width == 640);
      frames.emplace_back(frame.depth_m, frame.depth_m + 640 * 480);
      arrivals.push_back(now);
      depth->release_frame(camera->plugin(), &frame);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  MESSAGE(frames.size() << " frames in " << (arrivals.empty() ? 0.0 : arrivals.back() - arrivals.front()) << " s");
  CHECK(stopped);  // the dump's end ends the camera normally (AVT_ENDED: no fault), with a message
  CHECK(camera->state() == plugin_host::InstanceState::kEnded);
  CHECK(log.find("the replayed dump ended") != std::string::npos);
  REQUIRE(frames.size() == rendered.size());
  // at the dump's pace: 5 intervals of 1/30 s
  const double span = arrivals.back() - arrivals.front();
  CHECK(span > 5.0 / 30.0 - 0.03);
  CHECK(span < 5.0 / 30.0 + 0.10);
  // each frame what its raw values mean, in order (the door 1 cm higher each time)
  const Eigen::Isometry3d X_BC = vision::LookAt(kEye, kTarget);
  const geometry::Mesh mesh = geometry::DoorPanel().MakeMesh();
  for (size_t i = 0; i < frames.size(); ++i) {
    size_t valid = 0, mismatched = 0;
    for (size_t p = 0; p < frames[i].size(); ++p) {
      const float expected = static_cast<float>(avt::plugins::kinect::RawToMetres(avt::plugins::kinect::MetresToRaw(rendered[i][p])));
      const float kept = expected >= 0.4f && expected <= 4.0f ? expected : 0.0f;
      mismatched += std::abs(frames[i][p] - kept) > 1e-6f;
      valid += frames[i][p] > 0.0f;
    }
    CHECK(mismatched == 0);
    std::vector<Eigen::Vector3d> cloud;
    vision::BackProject(frames[i], vision::KinectV1(), X_BC, 2, &cloud);
    geometry::MeshDistance door(mesh);
    door.SetPose(Door(0.01 * static_cast<double>(i)));
    geometry::MeshDistance wrong(mesh);
    wrong.SetPose(Door(0.01 * static_cast<double>(i) + 0.01));
    size_t on = 0, on_wrong = 0;
    for (const auto& q : cloud) {
      on += door.Query(q).distance < 0.004;
      on_wrong += wrong.Query(q).distance < 0.004;
    }
    MESSAGE("frame " << i << ": " << valid << " valid pixels, " << on << " of " << cloud.size()
                     << " points within 4 mm of the door at its height, " << on_wrong << " of the door 1 cm higher");
    CHECK(cloud.size() > 20000);
    CHECK(on > cloud.size() * 99 / 100);
    CHECK(on_wrong < cloud.size() / 10);
  }
}

TEST_CASE("org.avteleop.freenect through `avteleop plugins check`, on the wall clock, against fakenect") {
  // the check runs as a user runs it: a separate avteleop, fakenect preloaded under the soname
  // the plugin binds to, FAKENECT_PATH at a generated dump; paced ([check] paced), as the camera
  // streams on its own time
  const auto dir = avt::test::ScratchDir("fakenect_check");
  WriteDump(dir);
  const auto params = dir / "check.toml";
  std::ofstream(params) << "eye = [0.95, 0.55, 1.05]\ntarget = [0.5, 0.0, 0.28]\n"
                        << "[check]\npaced = true\nperiod = 0.0333333333\nupdates = 2\ncycles = 1\n";
  const std::string command = "LD_PRELOAD=" + std::string(AVT_FAKENECT_LIBRARY) + " FAKENECT_PATH=" + dir.string() + " " +
                              AVT_EXECUTABLE + " plugins check " +
                              (avt::test::BinaryDir() / "lib/avteleop/plugins/avt_depth_freenect.so").string() +
                              " --params " + params.string() + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  std::string report;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) report += buffer;
  const int status = pclose(pipe);
  INFO(report);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(report.find("verdict: PASS") != std::string::npos);
  CHECK(report.find("ok: org.avteleop.freenect: calibration 640x480, finite pose") != std::string::npos);
  CHECK(report.find("ok: org.avteleop.freenect: the frame is 640x480 with data") != std::string::npos);
}
