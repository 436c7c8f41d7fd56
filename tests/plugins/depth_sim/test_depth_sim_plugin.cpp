// org.avteleop.sim.depth: its frames are depth images of the actual scene, with the Kinect's
// noise, and back-project onto the workpiece where it really is; bad parameters name the key.
#include <chrono>
#include <cmath>
#include <thread>

#include <doctest/doctest.h>

#include "avt/base/error.h"
#include "avt/config/document.h"
#include "avt/geometry/abi_pose.h"
#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/plugin_library.h"
#include "avt/vision/cloud.h"
#include "test_support.h"

using namespace avt;

namespace {

std::unique_ptr<plugin_host::PluginInstance> Camera(std::shared_ptr<plugin_host::PluginLibrary> lib,
                                                    plugin_host::HostClock* clock, const std::string& params,
                                                    const avt_pose_t& door, const avt_joint_state_t* state, const bool* valid,
                                                    std::string* log) {
  const auto doc = config::Document::ParseString(params, "camera.toml", avt::test::SourceDir() / "assets/cells");
  const std::string mesh = (avt::test::SourceDir() / "assets/workpieces/door_panel.obj").string();
  return plugin_host::PluginInstance::Create(
      lib, "org.avteleop.sim.depth", "camera", doc->AsOpaqueTable(), clock,
      [log](avt_log_severity_t, const std::string& source, const std::string& m) { *log += source + ": " + m + "\n"; },
      [&](plugin_host::InstanceHost& host) {
        host.SetCellState(state, valid);
        host.SetWorkpiece(door, mesh);
      });
}

}  // namespace

TEST_CASE("the simulated Kinect sees the door where it really is") {
  auto lib = std::shared_ptr<plugin_host::PluginLibrary>(
      plugin_host::PluginLibrary::Open(avt::test::BinaryDir() / "lib/avteleop/plugins/avt_depth_sim.so"));
  plugin_host::HostClock clock;
  // the door 2 cm higher than the cell's nominal 0.27 m, turned 90 deg about z as in the cells
  const double s = std::sqrt(0.5);
  const avt_pose_t door = {{0.5, 0.0, 0.29}, {s, 0.0, 0.0, s}};
  avt_joint_state_t state{};
  state.struct_size = sizeof state;
  state.joint_count = 6;
  const double home[6] = {0.0, -1.5707963, 1.5707963, 0.0, 1.5707963, 0.0};
  for (int i = 0; i < 6; ++i) state.q[i] = home[i];
  state.flags = AVT_ROBOT_STATE_VALID;
  bool valid = true;
  std::string log;
  auto camera = Camera(lib, &clock,
                       "model = \"kinect_v1\"\neye = [0.95, 0.55, 1.05]\ntarget = [0.5, 0.0, 0.28]\nseed = 3\n"
                       "urdf = \"" + (avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf").string() +
                           "\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\n",
                       door, &state, &valid, &log);
  INFO(log);
  const avt_plugin_depth_t* depth = static_cast<const avt_plugin_depth_t*>(
      camera->plugin()->get_extension(camera->plugin(), AVT_EXT_DEPTH));
  REQUIRE(depth);
  avt_depth_intrinsics_t k{};
  depth->get_intrinsics(camera->plugin(), &k);
  CHECK(k.width == 640);
  CHECK(k.fx == doctest::Approx(594.2));
  avt_pose_t X{};
  depth->get_extrinsics(camera->plugin(), &X);
  CHECK(X.position[0] == doctest::Approx(0.95));
  camera->Activate(1.0 / 30.0);
  avt_depth_frame_t frame{};
  frame.struct_size = sizeof frame;
  CHECK(depth->acquire_frame(camera->plugin(), &frame) == AVT_ERROR_NOT_READY);
  avt_update_context_t context{sizeof(avt_update_context_t), 0, 0, 0.0, 1.0 / 30.0};
  REQUIRE(camera->Update(context));
  REQUIRE(depth->acquire_frame(camera->plugin(), &frame) == AVT_OK);
  CHECK(frame.sequence == 1);
  CHECK(depth->acquire_frame(camera->plugin(), &frame) == AVT_ERROR_NOT_READY);  // one frame per update
  camera->Update(context);
  REQUIRE(depth->acquire_frame(camera->plugin(), &frame) == AVT_OK);
  // back-projected, the frame lies on the real door (or the robot): count how much is within 1 cm
  const std::vector<float> pixels(frame.depth_m, frame.depth_m + static_cast<size_t>(frame.width) * frame.height);
  vision::CameraIntrinsics ck = vision::KinectV1();
  const Eigen::Isometry3d X_BC = geometry::FromAbiPose(X);
  std::vector<Eigen::Vector3d> cloud;
  vision::BackProject(pixels, ck, X_BC, 2, &cloud);
  geometry::MeshDistance real(geometry::LoadMesh(avt::test::SourceDir() / "assets/workpieces/door_panel.obj"));
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
  X_BW.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_BW.translation() = Eigen::Vector3d(0.5, 0.0, 0.29);
  real.SetPose(X_BW);
  size_t on_door = 0;
  for (const auto& p : cloud) on_door += real.Query(p).distance < 0.01;
  MESSAGE(cloud.size() << " points, " << on_door << " within 1 cm of the real door");
  CHECK(cloud.size() > 20000);
  CHECK(on_door > cloud.size() / 2);
  camera->Deactivate();

  // a bad model is refused naming the key
  std::string bad_log;
  CHECK_THROWS_WITH_AS(Camera(lib, &clock, "model = \"kinect_v3\"\neye = [1, 0, 1]\ntarget = [0, 0, 0]\n", door, &state,
                              &valid, &bad_log),
                       doctest::Contains("model"), ConfigError);
}

TEST_CASE("on the wall clock the simulated Kinect renders on its own thread: a frame one update late, of that instant") {
  auto lib = std::shared_ptr<plugin_host::PluginLibrary>(
      plugin_host::PluginLibrary::Open(avt::test::BinaryDir() / "lib/avteleop/plugins/avt_depth_sim.so"));
  plugin_host::HostClock clock;
  clock.SetSimulated(false);
  const double s = std::sqrt(0.5);
  const avt_pose_t door = {{0.5, 0.0, 0.29}, {s, 0.0, 0.0, s}};
  avt_joint_state_t state{};
  state.struct_size = sizeof state;
  bool valid = false;
  std::string log;
  auto camera = Camera(lib, &clock, "model = \"kinect_v1\"\neye = [0.95, 0.55, 1.05]\ntarget = [0.5, 0.0, 0.28]\nseed = 3\n",
                       door, &state, &valid, &log);
  const avt_plugin_depth_t* depth = static_cast<const avt_plugin_depth_t*>(
      camera->plugin()->get_extension(camera->plugin(), AVT_EXT_DEPTH));
  REQUIRE(depth);
  camera->Activate(1.0 / 30.0);
  INFO(log);
  CHECK(log.find("its own thread") != std::string::npos);
  avt_depth_frame_t frame{};
  frame.struct_size = sizeof frame;
  // the first update hands the scene to the render thread and returns: nothing out yet
  avt_update_context_t context{sizeof(avt_update_context_t), 0, 0, 0.25, 1.0 / 30.0};
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(camera->Update(context));
  const double update_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  CHECK(depth->acquire_frame(camera->plugin(), &frame) == AVT_ERROR_NOT_READY);
  // later updates publish it once rendered: stamped with the first update's time
  bool got = false;
  for (int i = 1; i <= 40 && !got; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    context.tick = static_cast<uint64_t>(i);
    context.time_s = 0.25 + 0.05 * i;
    REQUIRE(camera->Update(context));
    got = depth->acquire_frame(camera->plugin(), &frame) == AVT_OK;
  }
  MESSAGE("an update on the wall clock took " << update_ms << " ms (the render runs beside it)");
  REQUIRE(got);
  CHECK(frame.sequence == 1);
  CHECK(frame.stamp_s == doctest::Approx(0.25));
  // the frame is the door's
  const std::vector<float> pixels(frame.depth_m, frame.depth_m + static_cast<size_t>(frame.width) * frame.height);
  avt_pose_t X{};
  depth->get_extrinsics(camera->plugin(), &X);
  std::vector<Eigen::Vector3d> cloud;
  vision::BackProject(pixels, vision::KinectV1(), geometry::FromAbiPose(X), 2, &cloud);
  geometry::MeshDistance real(geometry::LoadMesh(avt::test::SourceDir() / "assets/workpieces/door_panel.obj"));
  real.SetPose(geometry::FromAbiPose(door));
  size_t on_door = 0;
  for (const auto& p : cloud) on_door += real.Query(p).distance < 0.01;
  CHECK(on_door > cloud.size() / 2);
  camera->Deactivate();  // joins the render thread
}
