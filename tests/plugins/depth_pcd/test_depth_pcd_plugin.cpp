// Recording and replaying depth frames: `avteleop run --record-clouds` writes every camera's frames
// of a vision-cell run as PCD; org.avteleop.pcd hands them out again, in order, with the camera's
// pose from the files; what is wrong with its folder or files is an error that names it.
#include <cstdio>
#include <cstdlib>

#include <doctest/doctest.h>

#include "avt/base/error.h"
#include "avt/config/document.h"
#include "avt/pcd/pcd_io.h"
#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/plugin_library.h"
#include "avt/vision/depth_camera.h"
#include "test_support.h"

using namespace avt;

namespace {

std::unique_ptr<plugin_host::PluginInstance> Replayer(const std::string& params, plugin_host::HostClock* clock,
                                                      std::string* log) {
  auto lib = std::shared_ptr<plugin_host::PluginLibrary>(
      plugin_host::PluginLibrary::Open(avt::test::BinaryDir() / "lib/avteleop/plugins/avt_depth_pcd.so"));
  const auto doc = config::Document::ParseString(params, "replay.toml", avt::test::SourceDir());
  return plugin_host::PluginInstance::Create(
      lib, "org.avteleop.pcd", "replay", doc->AsOpaqueTable(), clock,
      [log](avt_log_severity_t, const std::string& source, const std::string& m) { *log += source + ": " + m + "\n"; });
}

std::vector<std::filesystem::path> Files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::exists(dir)) return files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST_CASE("a vision-cell run records its cameras' frames; org.avteleop.pcd replays them") {
  const auto dir = avt::test::ScratchDir("record_clouds");
  const std::string command = std::string(AVT_EXECUTABLE) + " run --headless --scenario " +
                              (avt::test::SourceDir() / "assets/scenarios/arm_intrusion.toml").string() +
                              " --duration 0.5 --log " + (dir / "log.csv").string() + " --record-clouds " +
                              (dir / "clouds").string() + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  std::string output;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
  INFO(output);
  REQUIRE(pclose(pipe) == 0);
  // 0.5 s: the Kinect v2 at 10 Hz (t = 0, 0.1, ..., 0.4), the registration cameras at 2 Hz (t = 0)
  const auto scene = Files(dir / "clouds/kinect_scene");
  CHECK(scene.size() == 5);
  CHECK(Files(dir / "clouds/kinect_left").size() == 1);
  CHECK(output.find("recorded 8 depth frames") != std::string::npos);

  plugin_host::HostClock clock;
  std::string log;
  auto camera = Replayer("model = \"kinect_v2\"\nfolder = \"" + (dir / "clouds/kinect_scene").string() + "\"\n", &clock, &log);
  INFO(log);
  const auto* depth = static_cast<const avt_plugin_depth_t*>(camera->plugin()->get_extension(camera->plugin(), AVT_EXT_DEPTH));
  REQUIRE(depth);
  // the camera's pose from the files: the vision cell's Kinect v2
  avt_pose_t X{};
  depth->get_extrinsics(camera->plugin(), &X);
  const Eigen::Isometry3d expected = vision::LookAt(Eigen::Vector3d(1.6, 0.9, 1.3), Eigen::Vector3d(0.45, 0.0, 0.35));
  CHECK((Eigen::Vector3d(X.position[0], X.position[1], X.position[2]) - expected.translation()).norm() < 1e-6);
  camera->Activate(0.1);
  for (size_t i = 0; i < scene.size(); ++i) {
    avt_update_context_t context{sizeof(avt_update_context_t), 0, i, 0.1 * static_cast<double>(i), 0.1};
    REQUIRE(camera->Update(context));
    avt_depth_frame_t frame{};
    frame.struct_size = sizeof frame;
    REQUIRE(depth->acquire_frame(camera->plugin(), &frame) == AVT_OK);
    CHECK(frame.sequence == i + 1);
    const pcd::DepthFrameFile file = pcd::ReadDepthFrame(scene[i]);
    size_t differ = 0, valid = 0;
    for (size_t p = 0; p < file.depth.size(); ++p) {
      differ += frame.depth_m[p] != file.depth[p];
      valid += file.depth[p] > 0.0f;
    }
    CHECK(differ == 0);
    CHECK(valid > 20000);  // the cell, seen (the rest of the view has nothing in range: no floor is modelled)
  }
  // the end of the recording ends the camera (AVT_ENDED: a normal end, not a fault), and says so
  avt_update_context_t context{sizeof(avt_update_context_t), 0, 9, 0.9, 0.1};
  CHECK_FALSE(camera->Update(context));
  camera->FinishStop();
  CHECK(camera->state() == plugin_host::InstanceState::kEnded);
  CHECK(camera->stop_reason().find("update reported the end of its stream (AVT_ENDED)") != std::string::npos);
  CHECK(log.find("the recording ended") != std::string::npos);
  CHECK(log.find("ended: update reported the end") != std::string::npos);

  // the conformance check (avteleop plugins check) on the recording: looping, the whole surface;
  // not looping, its end is reported as a normal end, not a failure
  for (const bool loop : {true, false}) {
    const auto params = dir / (loop ? "check_loop.toml" : "check_once.toml");
    std::FILE* f = std::fopen(params.c_str(), "w");
    REQUIRE(f);
    std::fprintf(f, "model = \"kinect_v2\"\nfolder = \"%s\"\nloop = %s\n", (dir / "clouds/kinect_scene").c_str(),
                 loop ? "true" : "false");
    std::fclose(f);
    const std::string check = std::string(AVT_EXECUTABLE) + " plugins check " +
                              (avt::test::BinaryDir() / "lib/avteleop/plugins/avt_depth_pcd.so").string() +
                              " --params " + params.string() + " 2>&1";
    FILE* p = popen(check.c_str(), "r");
    REQUIRE(p);
    std::string report;
    while (fgets(buffer, sizeof buffer, p)) report += buffer;
    INFO(report);
    CHECK(pclose(p) == 0);
    CHECK(report.find("verdict: PASS") != std::string::npos);
    if (loop) {
      CHECK(report.find("ok: org.avteleop.pcd: acquire_frame gives a frame") != std::string::npos);
      CHECK(report.find("the frame is 512x424 with data") != std::string::npos);
      CHECK(report.find("acquire_frame timed:") != std::string::npos);
    } else {
      CHECK(report.find("its stream ended normally after 6 updates") != std::string::npos);
    }
  }

  // a folder that is not there, a model whose size the files do not have
  std::string bad;
  CHECK_THROWS_WITH_AS(Replayer("folder = \"" + (dir / "nowhere").string() + "\"\n", &clock, &bad),
                       doctest::Contains("folder"), ConfigError);
  std::string wrong;
  CHECK_THROWS(Replayer("model = \"kinect_v1\"\nfolder = \"" + (dir / "clouds/kinect_scene").string() + "\"\n", &clock, &wrong));
  CHECK(wrong.find("000001.pcd") != std::string::npos);
  CHECK(wrong.find("512x424") != std::string::npos);
}
