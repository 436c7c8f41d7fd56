// The controller plugin in a cell: the template robot, the controller, the door as vision sees it.
#include <doctest/doctest.h>

#include <cstddef>
#include <fstream>
#include <iterator>

#include "avt/base/error.h"
#include "avt/config/cell_config.h"
#include "avt/plugin_host/cell_runtime.h"
#include "door_sim.h"

namespace {

avt::config::CellConfig Cell(const std::string& extra_params) {
  const auto dir = avt::test::ScratchDir("task_priority_cell");
  const auto assets = avt::test::SourceDir() / "assets";
  std::ofstream(dir / "cell.toml")
      << "[robot]\nurdf = \"" << (assets / "robots/kr6r900sixx/kr6r900sixx.urdf").string()
      << "\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\n"
      << "[workpiece]\nmesh = \"" << (assets / "workpieces/door_panel.obj").string() << "\"\n"
      << "[plugins.arm]\nplugin = \"org.avteleop.template.robot\"\nperiod = 0.002\n"
      << "[plugins.arm.params]\njoints = 6\ntime_constant = 0.004\nmax_speed = 6.0\n"
      << "initial = [0.0, -1.5707963, 1.5707963, 0.0, 1.5707963, 0.0]\n"
      << "lower = [-2.96706, -3.316126, -2.094395, -3.228859, -2.094395, -6.108652]\n"
      << "upper = [2.96706, 0.785398, 2.722714, 3.228859, 2.094395, 6.108652]\n"
      << "[plugins.controller]\nplugin = \"org.avteleop.controller.task_priority\"\nperiod = 0.01\n"
      << "[plugins.controller.params]\nurdf = \"" << (assets / "robots/kr6r900sixx/kr6r900sixx.urdf").string()
      << "\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\n" << extra_params;
  return avt::config::LoadCellConfig(dir / "cell.toml");
}

}  // namespace

TEST_CASE("the controller plugin drives the template robot down to eps_d above the door") {
  const avt::plugin_host::PluginRegistry registry({avt::test::TemplatePluginFile(), avt::test::ControllerPluginFile()});
  avt::plugin_host::CellRuntime cell(Cell(""), registry);
  cell.Activate();
  const auto chain = avt::test::Kr6Chain();
  const avt::test::DoorVision vision;

  // the home pose puts the tool 0.66 m above the base, above the door; the operator pushes the
  // reference straight down through the door
  cell.Step();
  REQUIRE(cell.robot_state_valid());
  avt::kinematics::JointVector q(6);
  auto read_q = [&] {
    for (int i = 0; i < 6; ++i) q[i] = cell.robot_state().q[i];
  };
  read_q();
  const Eigen::Vector3d start = chain.ForwardKinematics(q).translation();
  double min_d = 1e9, d = 0;
  for (int k = 0; k < 30 * 500; ++k) {  // 30 s at the robot's 2 ms
    read_q();
    const Eigen::Vector3d tool = chain.ForwardKinematics(q).translation();
    Eigen::Vector3d n;
    vision.Measure(tool, &d, &n);
    min_d = std::min(min_d, d);
    const double t = cell.time_s();
    const Eigen::Vector3d p_ref = start - Eigen::Vector3d(0, 0, std::min(0.1 * t, 0.8));
    cell.SetReference(p_ref.data(), true);
    cell.SetVision(d, n.data());
    cell.Step();
    REQUIRE_FALSE(cell.holding());
  }
  MESSAGE("through the plugins: min d " << min_d * 1e3 << " mm, final d " << d * 1e3 << " mm");
  // the robot's joint lag (4 ms) is the inner-loop error d_c the paper leaves to the sliding mode
  CHECK(min_d > 0.002 - 0.0005);
  CHECK(d < 0.003);
  CHECK((cell.controller_output().flags & AVT_CONTROLLER_OUTPUT_HOLDING) == 0);

  // the deadman released: the controller holds, the robot stops
  cell.SetReference(Eigen::Vector3d(start).data(), false);
  cell.RunFor(0.05);
  CHECK((cell.controller_output().flags & AVT_CONTROLLER_OUTPUT_HOLDING) != 0);
  INFO(cell.controller_output().reason);
  CHECK(std::string(cell.controller_output().reason).find("deadman") != std::string::npos);
  // and with no more vision data at all it still holds, for that reason
  cell.RunFor(1.0);
  CHECK(std::string(cell.controller_output().reason).find("vision data stale") != std::string::npos);
  for (int i = 0; i < 6; ++i) CHECK(std::abs(cell.robot_state().q_dot[i]) < 1e-6);
}

TEST_CASE("a bad controller parameter names the file, line and key") {
  const avt::plugin_host::PluginRegistry registry({avt::test::TemplatePluginFile(), avt::test::ControllerPluginFile()});
  try {
    avt::plugin_host::CellRuntime cell(Cell("mode = \"fast\"\n"), registry);
    FAIL("no error");
  } catch (const avt::ConfigError& e) {
    CHECK(std::string(e.what()).find("plugins.controller.params.mode: must be \"robust\" or \"paper_exact\"") !=
          std::string::npos);
    CHECK(e.line() == 24);
  }
}

TEST_CASE("the automatic mode of the plugin treats a path with no operator") {
  const avt::test::DoorVision vision;
  std::string path = "automatic_path = [";
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i <= 4; ++i) {
    points.push_back(vision.SurfacePoint(-0.04 + 0.02 * i, -0.05) - 0.001 * vision.Normal(0.0, -0.05));
    for (int k = 0; k < 3; ++k) path += std::to_string(points.back()[k]) + (i == 4 && k == 2 ? "]\n" : ", ");
  }
  path += "automatic_dwell = 0.0\n";
  const avt::plugin_host::PluginRegistry registry({avt::test::TemplatePluginFile(), avt::test::ControllerPluginFile()});
  avt::plugin_host::CellRuntime cell(Cell(path), registry);
  cell.Activate();
  const auto chain = avt::test::Kr6Chain();
  avt::kinematics::JointVector q(6);
  double min_d = 1e9, closest_to_end = 1e9;
  for (int k = 0; k < 40 * 500; ++k) {
    cell.Step();
    if (!cell.robot_state_valid()) continue;
    for (int i = 0; i < 6; ++i) q[i] = cell.robot_state().q[i];
    double d;
    Eigen::Vector3d n;
    vision.Measure(chain.ForwardKinematics(q).translation(), &d, &n);
    min_d = std::min(min_d, d);
    closest_to_end = std::min(closest_to_end, (chain.ForwardKinematics(q).translation() - points.back()).norm());
    cell.SetVision(d, n.data());
    REQUIRE_FALSE(cell.holding());
  }
  const Eigen::Vector3d tool = chain.ForwardKinematics(q).translation();
  MESSAGE("automatic through the plugins: min d " << min_d * 1e3 << " mm, closest to the last point "
                                                  << closest_to_end * 1e3 << " mm");
  CHECK(min_d > 0.002 - 0.0005);
  CHECK(closest_to_end < 0.0035);  // eps_d above the last point, which is 1 mm inside the surface
  // done: the tool retreated 5 cm above the last point and stays
  CHECK((tool - (points.back() + Eigen::Vector3d(0, 0, 0.05))).norm() < 0.002);
}

TEST_CASE("the teleoperation cell's plugins (sim robot, sim F/T, sim stylus, controller) allocate nothing per period") {
  const auto dir = avt::test::BinaryDir() / "lib/avteleop/plugins";
  const avt::plugin_host::PluginRegistry registry(std::vector<std::filesystem::path>{
      dir / "avt_robot_sim.so", dir / "avt_wrench_sim.so", dir / "avt_haptic_sim.so",
      dir / "avt_controller_task_priority.so"});
  const auto cell_config = avt::config::LoadCellConfig(avt::test::SourceDir() / "assets/cells/teleoperation.toml");
  avt::plugin_host::CellRuntime cell(cell_config, registry);
  cell.Activate();
  cell.Step();
  REQUIRE(cell.robot_state_valid());
  // the operator holds the reference where the tool is; the door is far below
  avt::kinematics::JointVector q(6);
  for (int i = 0; i < 6; ++i) q[i] = cell.robot_state().q[i];
  const Eigen::Vector3d tool = avt::test::Kr6Chain().ForwardKinematics(q).translation();
  const double n[3] = {0.0, 0.0, -1.0};
  auto step = [&] {
    cell.BeginStep();
    const double force[3] = {0.1, 0.0, -0.1};
    cell.WriteHapticForce(force);
    cell.SetReference(tool.data(), true);
    cell.SetVision(0.3, n);
    cell.EndStep();
  };
  for (int k = 0; k < 500; ++k) step();  // warm up: every instance running, the controller engaged
  avt::test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) step();
  CHECK(counter.count() == 0);
  CHECK_FALSE(cell.holding());
  CHECK(cell.wrench_valid());
  CHECK(cell.haptic_valid());
}

// --- The robot named once (issue 20): [robot] is the single source; a plugin's own chain that is
// not the cell's robot is refused with both chains ---

namespace {

// The teleoperation cell's plugins over a cell file made of `robot_table` and `plugins`.
std::string ErrorOf(const std::string& name, const std::string& controller_params) {
  const auto dir = avt::test::ScratchDir("named_once_" + name);
  const auto assets = avt::test::SourceDir() / "assets";
  std::ofstream(dir / "cell.toml")
      << "[robot]\nurdf = \"" << (assets / "robots/kr6r900sixx/kr6r900sixx.urdf").string()
      << "\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\n"
      << "[workpiece]\nmesh = \"" << (assets / "workpieces/door_panel.obj").string() << "\"\n"
      << "[plugins.arm]\nplugin = \"org.avteleop.sim.robot\"\nperiod = 0.002\n"
      << "[plugins.controller]\nplugin = \"org.avteleop.controller.task_priority\"\nperiod = 0.01\n"
      << "[plugins.controller.params]\n" << controller_params;
  const auto plugins = avt::test::BinaryDir() / "lib/avteleop/plugins";
  const avt::plugin_host::PluginRegistry registry(
      std::vector<std::filesystem::path>{plugins / "avt_robot_sim.so", avt::test::ControllerPluginFile()});
  try {
    avt::plugin_host::CellRuntime cell(avt::config::LoadCellConfig(dir / "cell.toml"), registry,
                                       [](avt_log_severity_t, const std::string&, const std::string&) {});
  } catch (const avt::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the shipped cells name the robot once: every plugin takes the cell's robot from the host") {
  const auto dir = avt::test::BinaryDir() / "lib/avteleop/plugins";
  const avt::plugin_host::PluginRegistry registry(std::vector<std::filesystem::path>{
      dir / "avt_robot_sim.so", dir / "avt_wrench_sim.so", dir / "avt_haptic_sim.so",
      dir / "avt_controller_task_priority.so"});
  const auto cell_config = avt::config::LoadCellConfig(avt::test::SourceDir() / "assets/cells/teleoperation.toml");
  avt::plugin_host::CellRuntime cell(cell_config, registry);
  // no plugin of the file names a URDF, a link or the initial joints
  std::ifstream file(avt::test::SourceDir() / "assets/cells/teleoperation.toml");
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  CHECK(text.find("urdf =") == text.rfind("urdf ="));  // once: [robot]
  CHECK(text.find("initial =") == std::string::npos);
  cell.Activate();
  cell.Step();
  REQUIRE(cell.robot_state_valid());
  REQUIRE(cell.robot_state().joint_count == 6);
  // the simulated robot starts at the cell's [robot] home
  for (int i = 0; i < 6; ++i) CHECK(cell.robot_state().q[i] == doctest::Approx(cell_config.robot.home[static_cast<size_t>(i)]).epsilon(1e-6));
  cell.RunFor(0.5);
  CHECK(cell.wrench_valid());  // the F/T sensor's two chains (tool, sensor) from the cell too
  CHECK_FALSE(cell.holding());
}

TEST_CASE("a plugin given another robot's URDF, or another tool link, is refused with both chains") {
  const auto assets = avt::test::SourceDir() / "assets";
  // the cell's own chain, named again: accepted (the same robot)
  CHECK(ErrorOf("same", "urdf = \"" + (assets / "robots/kr6r900sixx/kr6r900sixx.urdf").string() +
                            "\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\n") == "");
  // nothing named: the cell's robot
  CHECK(ErrorOf("none", "mode = \"robust\"\n") == "");
  // a 4-joint ROS arm on the 6-joint KR6
  const std::string ros = ErrorOf("ros_arm", "mode = \"robust\"\nurdf = \"" +
                                                 (avt::test::SourceDir() / "tests/kinematics/data/ros/avt_test_arm/urdf/arm.urdf").string() +
                                                 "\"\nbase_link = \"base_link\"\ntip_link = \"tool0\"\n");
  INFO(ros);
  CHECK(ros.find("cell.toml:15: plugins.controller.params.urdf: names the chain base_link -> tool0, 4 joints (j1") != std::string::npos);
  CHECK(ros.find("from arm.urdf, but the cell's robot ([robot] in cell.toml) is base_link -> polisher_tcp, 6 joints (a1 [-2.967, 2.967]") != std::string::npos);
  CHECK(ros.find("from kr6r900sixx.urdf") != std::string::npos);
  CHECK(ros.find("name the robot once, in [robot]") != std::string::npos);
  // the KR6 itself, to its flange instead of the tool: the controller would place the wrong frame
  const std::string flange = ErrorOf("flange", "urdf = \"" + (assets / "robots/kr6r900sixx/kr6r900sixx.urdf").string() +
                                                   "\"\nbase_link = \"base_link\"\ntip_link = \"tool0\"\n");
  INFO(flange);
  CHECK(flange.find("names the chain base_link -> tool0, 6 joints") != std::string::npos);
}

TEST_CASE("avt.robot-model/1 writes no more than the reader's struct_size (an older, smaller reader)") {
  avt::plugin_host::HostClock clock;
  avt::plugin_host::InstanceHost host("check", {}, &clock, {});
  avt_robot_model_t model{};
  model.struct_size = sizeof model;
  model.joint_count = 2;
  model.urdf = "/robot.urdf";
  model.base_link = "base";
  model.tip_link = "tool";
  model.sensor_link = "";
  model.lower[0] = -1.0;
  host.SetRobotModel(&model, "[robot] in cell.toml");
  const auto* ext = static_cast<const avt_host_robot_model_t*>(host.host()->get_extension(host.host(), AVT_EXT_ROBOT_MODEL));
  REQUIRE(ext);
  // a reader whose struct ends before the limits
  avt_robot_model_t old{};
  old.struct_size = offsetof(avt_robot_model_t, lower);
  old.lower[0] = 42.0;  // beyond the reader's struct: must stay untouched
  REQUIRE(ext->get(host.host(), &old) == AVT_OK);
  CHECK(old.struct_size == offsetof(avt_robot_model_t, lower));
  CHECK(old.joint_count == 2);
  CHECK(std::string(old.tip_link) == "tool");
  CHECK(old.lower[0] == 42.0);
  // too small for even the strings: refused
  avt_robot_model_t tiny{};
  tiny.struct_size = 8;
  CHECK(ext->get(host.host(), &tiny) == AVT_ERROR_BAD_ARGUMENT);
  // a host without a cell offers none
  avt::plugin_host::InstanceHost bare("check", {}, &clock, {});
  CHECK(bare.host()->get_extension(bare.host(), AVT_EXT_ROBOT_MODEL) == nullptr);
}
