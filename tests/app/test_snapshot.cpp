// The AV scene of the cell, offscreen through EGL: the state colours on the real end-effector,
// goldens of the cell at fixed poses, the colormapped cloud of a misplaced door, the zoomed view,
// and `avteleop snapshot` with no display.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

#include <doctest/doctest.h>

#include "avt/app/scene.h"
#include "avt/app/snapshot.h"
#include "avt/config/cell_config.h"
#include "avt/kinematics/chain.h"
#include "avt/render/egl_context.h"
#include "avt/safety/supervisor.h"
#include "golden.h"
#include "test_support.h"

using namespace avt;

namespace {

const std::filesystem::path kGolden = avt::test::TestDataDir() / "app/golden";

render::Image Shot(const app::SnapshotOptions& o, const std::string& name) {
  const auto file = avt::test::ScratchDir("snapshot_" + name) / "shot.png";
  app::Snapshot(o, file);
  return render::ReadPng(file);
}

}  // namespace

TEST_CASE("the indicator on the KR6's tool shows each state's exact colour") {
  render::EglContext context;
  render::Renderer renderer(true);
  const auto cell = config::LoadCellConfig(avt::test::SourceDir() / "assets/cells/teleoperation.toml");
  app::AvScene scene(cell, &renderer);
  app::CellFrameState state;
  state.SetJoints(cell.robot.home);
  const int w = 320, h = 180;
  render::OffscreenTarget target(w, h);
  const render::Camera camera = render::Camera::Named("operator", scene.WorkpieceCentre());
  kinematics::JointVector q(6);
  for (int i = 0; i < 6; ++i) q[i] = cell.robot.home[static_cast<size_t>(i)];
  const Eigen::Vector3d centre = scene.chain().ForwardKinematics(q) * Eigen::Vector3d(0, 0, -0.11);
  const Eigen::Vector4f c = camera.ViewProjection(double(w) / h) * Eigen::Vector4f(float(centre.x()), float(centre.y()), float(centre.z()), 1.0f);
  const int px = int(std::floor((c.x() / c.w() * 0.5f + 0.5f) * w)), py = int(std::floor((0.5f - c.y() / c.w() * 0.5f) * h));
  for (int s = 0; s < safety::kNumStates; ++s) {
    state.indicator = s;
    target.Bind();
    renderer.Render(scene.MakeFrame(state), camera, w, h);
    const render::Image image = target.Read();
    const safety::Rgb expected = safety::StateColor(static_cast<safety::State>(s));
    const uint8_t* p = image.At(px, py);
    CAPTURE(safety::StateName(static_cast<safety::State>(s)));
    CHECK(int(p[0]) == int(expected.r));
    CHECK(int(p[1]) == int(expected.g));
    CHECK(int(p[2]) == int(expected.b));
  }
}

TEST_CASE("goldens: the cell at fixed poses, the cloud of a misplaced door, the zoomed view") {
  const auto scenarios = avt::test::SourceDir() / "assets/scenarios";
  app::SnapshotOptions home;
  home.width = 320;
  home.height = 180;
  home.cloud_points = 0;
  // fixed joint values, no simulation: measured identical
  avt::test::CheckGolden(Shot(home, "home"), kGolden / "cell_home.png",
                         {2, 0.0005, 0.1, "fixed poses; room for Mesa's rasteriser"});

  app::SnapshotOptions engaged = home;
  engaged.scenario = scenarios / "experiment1_three_points.toml";
  engaged.time = 20.0;  // pressing the first goal: engaged, dark green
  engaged.cloud_points = 30000;
  // the robot where a simulated run has it at 20 s: a micrometre change in the run moves edge
  // pixels (measured: 0 pixels over 2 after the pipeline)
  const avt::test::GoldenTolerance simulated{2, 0.002, 0.5, "a simulated run's pose: its edges may move by a pixel"};
  avt::test::CheckGolden(Shot(engaged, "engaged"), kGolden / "experiment1_t20.png", simulated);

  app::SnapshotOptions misplaced = home;
  misplaced.scenario = scenarios / "misplaced_door_unregistered.toml";
  misplaced.time = 20.0;  // held after the collision: red
  misplaced.cloud_points = 30000;
  misplaced.view = "door";
  // measured after the pipeline (tool velocity J q_dot moved the arm by micrometres): 5 of 57 600
  // pixels over 2 (0.009 %), all on the arm's edges
  avt::test::CheckGolden(Shot(misplaced, "misplaced"), kGolden / "misplaced_door_t20.png", simulated);

  app::SnapshotOptions zoomed = engaged;
  zoomed.zoom = 2.5;
  avt::test::CheckGolden(Shot(zoomed, "zoomed"), kGolden / "experiment1_t20_zoom.png", simulated);
}

TEST_CASE("golden: the full cloud, every one of the four cameras' 1.1 M points, splatted as GL's points draw them") {
  app::SnapshotOptions o;
  o.width = 640;
  o.height = 360;
  o.cloud_points = 3 * 640 * 480 + 512 * 424;  // the paper's three Kinect v1 and one v2: 1 138 688
  const render::Image splat = Shot(o, "full_cloud_splat");  // software GL's default: the splat
  o.cloud_path = "points";
  o.cloud_stride = 1;
  const render::Image points = Shot(o, "full_cloud_points");  // llvmpipe's own GL points, every one
  o.cloud_stride = 0;
  const render::Image decimated = Shot(o, "full_cloud_decimated");  // the GL points path's own budget
  // the splat against GL: the same pixels but where a sampled point lies on the door's mesh at its
  // depth (1 mm noise): the 24-bit depth of either side decides (measured at 1280x720: 433 of
  // 921 600 pixels over 2, 0.05 %)
  const render::ImageDifference d = render::Compare(splat, points, 2);
  MESSAGE("splat vs GL points: " << d.pixels_over << " pixels over 2, mean " << d.mean << ", max " << d.max);
  CHECK(d.same_size);
  CHECK(d.pixels_over <= 640 * 360 / 500);  // 0.2 %
  CHECK(d.mean < 0.2);
  // what decimation hid: the door and the table under the cloud, not the background grey between
  // its points (the splat covers more of the picture than every 17th point does)
  const render::ImageDifference hidden = render::Compare(decimated, splat, 8);
  MESSAGE("decimated vs every point: " << hidden.pixels_over << " pixels over 8");
  CHECK(hidden.pixels_over > 640 * 360 / 20);
  avt::test::CheckGolden(splat, kGolden / "full_cloud_splat.png",
                         {2, 0.002, 0.1, "a seeded cloud at the home pose; room for the door's z-fighting points"});
}

TEST_CASE("avteleop snapshot renders with no display and no X server") {
  const auto dir = avt::test::ScratchDir("snapshot_cli");
  const std::string command = std::string("env -u DISPLAY -u WAYLAND_DISPLAY ") + AVT_EXECUTABLE +
                              " snapshot --scenario " +
                              (avt::test::SourceDir() / "assets/scenarios/faults.toml").string() +
                              " --time 6.5 --size 400x240 --view side --out " + (dir / "s.png").string() + " 2>&1";
  CHECK(std::system(command.c_str()) == 0);
  const render::Image image = render::ReadPng(dir / "s.png");
  CHECK(image.width == 400);
  CHECK(image.height == 240);
  // bad input: an unknown view is an error naming it
  const std::string bad = std::string(AVT_EXECUTABLE) + " snapshot --view sideways --out " + (dir / "x.png").string() +
                          " > " + (dir / "err.txt").string() + " 2>&1";
  CHECK(std::system(bad.c_str()) != 0);
}

TEST_CASE("a ROS robot: package:// COLLADA (Z_UP) and zero-normal STL meshes, every link drawn where its frame is") {
  render::EglContext context;
  render::Renderer renderer(true);
  const auto cell = config::LoadCellConfig(avt::test::TestDataDir() / "app/data/ros_arm.toml");
  app::AvScene scene(cell, &renderer);
  const int w = 320, h = 320;
  render::OffscreenTarget target(w, h);
  render::Camera camera;  // from the robot's -y side, level with the arm's middle
  camera.target = Eigen::Vector3d(0.0, 0.0, 0.33);
  camera.yaw = -M_PI / 2;
  camera.pitch = 0.1;
  camera.distance = 1.3;
  auto probe = [&](const app::CellFrameState& state, const Eigen::Vector3d& p_B) {
    target.Bind();
    renderer.Render(scene.MakeFrame(state), camera, w, h);
    const render::Image image = target.Read();
    const Eigen::Vector4f c = camera.ViewProjection(double(w) / h) * Eigen::Vector4f(float(p_B.x()), float(p_B.y()), float(p_B.z()), 1.0f);
    const int px = int(std::floor((c.x() / c.w() * 0.5f + 0.5f) * w)), py = int(std::floor((0.5f - c.y() / c.w() * 0.5f) * h));
    const uint8_t* q = image.At(px, py);
    return std::array<int, 3>{q[0], q[1], q[2]};
  };
  auto orange = [](const std::array<int, 3>& c) { return c[0] > 100 && c[0] > c[1] + 40 && c[1] > c[2]; };
  auto blue = [](const std::array<int, 3>& c) { return c[2] > 100 && c[2] > c[0] + 40 && c[2] > c[1]; };
  auto grey = [](const std::array<int, 3>& c) { return c[0] > 30 && std::abs(c[0] - c[1]) < 12 && std::abs(c[1] - c[2]) < 12; };
  app::CellFrameState home;
  home.SetJoints({0.0, 0.0, 0.0, 0.0});
  // at home every link stands on the one below: base 0-0.10 m, upper 0.10-0.40, forearm 0.40-0.65
  const auto base = probe(home, {0.0, -0.08, 0.05}), upper = probe(home, {0.0, -0.03, 0.25}),
             forearm = probe(home, {0.0, -0.025, 0.55}), beside = probe(home, {0.0, -0.03, 0.80});
  CAPTURE(base);
  CAPTURE(upper);
  CAPTURE(forearm);
  CHECK(grey(base));      // the STL's computed normals: lit, not black
  CHECK(orange(upper));   // the Z_UP COLLADA box along the link, not turned 90 deg about x
  CHECK(blue(forearm));
  CHECK_FALSE(orange(beside));
  CHECK_FALSE(blue(beside));  // above the arm: background
  // j2 at 1 rad: the upper link tilts towards +x about the shoulder (0, 0, 0.10); its middle moves
  app::CellFrameState bent;
  bent.SetJoints({0.0, 1.0, 0.0, 0.0});
  const Eigen::Vector3d middle(std::sin(1.0) * 0.15, -0.03, 0.10 + std::cos(1.0) * 0.15);
  CHECK(orange(probe(bent, middle)));
  CHECK_FALSE(orange(probe(bent, {0.0, -0.03, 0.33})));  // where it stood
}

// A 6R cobot and a 7R arm in ROS package layout (tests/kinematics/data/ros: package:// COLLADA
// Z_UP and Y_UP, zero-normal STLs, a continuous joint), at their cells' home: each link's box
// drawn where the chain's forward kinematics puts its frame (a probe at the centre of the boxes
// that face the camera), and a golden of the whole arm.
TEST_CASE("ROS-style 6R and 7R arms: every link where its frame is, at home (golden and probes)") {
  render::EglContext context;
  render::Renderer renderer(true);
  struct Arm {
    const char* cell;
    const char* golden;
    // links whose box faces the camera: the moving joint whose child it is (-1: tool0, the
    // polisher's link), the box centre in the link frame
    std::vector<std::pair<int, Eigen::Vector3d>> probes;
  };
  const std::vector<Arm> arms = {
      {"app/data/ros_cobot.toml", "app/golden/ros_cobot_home.png",
       {{1, {0.0, 0.0, 0.2}}, {2, {0.0, 0.0, 0.18}}, {-1, {0.0, 0.0, 0.075}}}},  // upper arm, forearm, tool
      {"app/data/ros_7r.toml", "app/golden/ros_7r_home.png",
       {{1, {0.0, 0.0, 0.135}}, {3, {-0.04, 0.0, 0.17}}, {-1, {0.0, 0.0, 0.075}}}},  // link2, link4, tool
  };
  for (const auto& arm : arms) {
    CAPTURE(arm.cell);
    const auto cell = config::LoadCellConfig(avt::test::TestDataDir() / arm.cell);
    const auto chain = kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link);
    app::AvScene scene(cell, &renderer);
    const int w = 320, h = 320;
    render::OffscreenTarget target(w, h);
    render::Camera camera;  // from the robot's -y side, a little above
    camera.target = Eigen::Vector3d(0.25, 0.0, 0.45);
    camera.yaw = -M_PI / 2;
    camera.pitch = 0.25;
    camera.distance = 2.0;
    app::CellFrameState home;
    home.SetJoints(cell.robot.home);
    target.Bind();
    renderer.Render(scene.MakeFrame(home), camera, w, h);
    const render::Image image = target.Read();
    const avt::test::GoldenTolerance tolerance{2, 0.002, 0.5, "a still arm and door: llvmpipe's rasterisation alone"};
    avt::test::CheckGolden(image, avt::test::TestDataDir() / arm.golden, tolerance);
    // each probed link's box centre, through the chain's FK: the arm's colour there, not the
    // background's (a box turned 90 deg about x, or left at the origin, misses it)
    kinematics::JointVector q(chain.num_joints());
    for (int i = 0; i < chain.num_joints(); ++i) q[i] = cell.robot.home[static_cast<size_t>(i)];
    std::array<Eigen::Isometry3d, kinematics::kMaxJoints> X_BL;
    chain.LinkPoses(q, &X_BL);
    const Eigen::Isometry3d X_BT = chain.ForwardKinematics(q);
    const Eigen::Vector4f background_probe =
        camera.ViewProjection(double(w) / h) * Eigen::Vector4f(0.25f, 0.0f, 1.6f, 1.0f);  // far above the arm
    auto pixel = [&](const Eigen::Vector4f& c) {
      const int px = int(std::floor((c.x() / c.w() * 0.5f + 0.5f) * w)), py = int(std::floor((0.5f - c.y() / c.w() * 0.5f) * h));
      const uint8_t* p = image.At(std::clamp(px, 0, w - 1), std::clamp(py, 0, h - 1));
      return std::array<int, 3>{p[0], p[1], p[2]};
    };
    const auto background = pixel(background_probe);
    for (const auto& [link, centre] : arm.probes) {
      // the link's frame: a moving joint's child (LinkPoses), or tool0, 0.15 m before the TCP
      const Eigen::Isometry3d X_BLink =
          link >= 0 ? X_BL[static_cast<size_t>(link)] : X_BT * Eigen::Translation3d(0.0, 0.0, -0.15);
      const Eigen::Vector3d p = X_BLink * centre;
      const auto c = pixel(camera.ViewProjection(double(w) / h) * Eigen::Vector4f(float(p.x()), float(p.y()), float(p.z()), 1.0f));
      CAPTURE(link);
      CAPTURE(c);
      CHECK((std::abs(c[0] - background[0]) + std::abs(c[1] - background[1]) + std::abs(c[2] - background[2])) > 30);
    }
  }
}
