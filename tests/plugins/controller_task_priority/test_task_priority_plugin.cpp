// The controller plugin in a cell: the template robot, the controller, the door as vision sees it.
#include <doctest/doctest.h>

#include <fstream>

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
