// Running the plugins of a cell: rates, routing, and what happens when a plugin misbehaves.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>

#include "avt/config/cell_config.h"
#include "avt/plugin_host/cell_runtime.h"
#include "plugin_fixtures.h"

using avt::plugin_host::CellRuntime;
using avt::plugin_host::PluginRegistry;

namespace {

// A cell file with the default robot and door and the given [plugins.*] text.
avt::config::CellConfig Cell(const std::string& name, const std::string& plugins) {
  const auto dir = avt::test::ScratchDir("cell_" + name);
  const auto assets = avt::test::SourceDir() / "assets";
  std::ofstream(dir / "cell.toml")
      << "[robot]\nurdf = \"" << (assets / "robots/kr6r900sixx/kr6r900sixx.urdf").string()
      << "\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\n"
      << "[workpiece]\nmesh = \"" << (assets / "workpieces/door_panel.obj").string() << "\"\n"
      << plugins;
  return avt::config::LoadCellConfig(dir / "cell.toml");
}

std::string Plugins(const std::string& robot_variant, const std::string& controller_extra = "") {
  return "[plugins.arm]\nplugin = \"org.avteleop.test.robot\"\nperiod = 0.002\n"
         "[plugins.arm.params]\njoints = 3\n"
         "[plugins.brain]\nplugin = \"org.avteleop.test.controller\"\nperiod = 0.01\n"
         "[plugins.brain.params]\njoints = 3\ntarget = [0.5, -0.25, 1.0]\nspeed = 1.0\n" +
         controller_extra;
  (void)robot_variant;
}

PluginRegistry Registry(const std::string& robot_variant) {
  // the robot comes from the variant under test; the controller from the good file
  return PluginRegistry({avt::test::TestPlugin(robot_variant), avt::test::TestPlugin("good")});
}

}  // namespace

TEST_CASE("each instance runs at its own period; state goes to the controller, its command to the robot") {
  avt::test::CapturedLog log;
  const auto registry = Registry("good");
  CellRuntime cell(Cell("routing", Plugins("good")), registry, log.sink());
  CHECK(cell.base_period_s() == doctest::Approx(0.002));
  cell.Activate();
  double previous[3] = {0, 0, 0};
  for (int k = 0; k < 5 * 200; ++k) {  // 2 s
    cell.Step();
    if (!cell.robot_state_valid()) continue;
    for (int i = 0; i < 3; ++i) {
      // the controller walks at 1 rad/s: never more than 0.01 rad per 10 ms control period
      CHECK(std::abs(cell.robot_state().q[i] - previous[i]) <= 0.01 + 1e-12);
      previous[i] = cell.robot_state().q[i];
    }
  }
  INFO(log.All());
  CHECK(cell.robot_state().q[0] == doctest::Approx(0.5));
  CHECK(cell.robot_state().q[1] == doctest::Approx(-0.25));
  CHECK(cell.robot_state().q[2] == doctest::Approx(1.0));
  CHECK_FALSE(cell.holding());
  CHECK(cell.time_s() == doctest::Approx(2.0 - 0.002));
  for (const auto& line : log.lines) CHECK_MESSAGE(line.rfind(std::to_string(AVT_LOG_INFO) + " ", 0) == 0, line);  // nothing worse than information
}

TEST_CASE("in simulated time a late update is counted, never acted on: the outcome does not depend on the load") {
  avt::test::CapturedLog log;
  const auto registry = Registry("overrun");
  CellRuntime cell(Cell("overrun", Plugins("overrun")), registry, log.sink());
  cell.Activate();
  cell.RunFor(0.5);
  const auto* arm = cell.Find("arm");
  REQUIRE(arm);
  CHECK(arm->running());
  CHECK(arm->overruns() == 4);  // tick 5, ticks 20-22
  CHECK_FALSE(cell.holding());
}

TEST_CASE("on the wall clock a robot whose update overruns its period three times in a row is stopped, named, and the host keeps running") {
  avt::test::CapturedLog log;
  const auto registry = Registry("overrun");
  CellRuntime cell(Cell("overrun", Plugins("overrun")), registry, log.sink());
  cell.SetPacedToWallClock(true);
  cell.Activate();
  // one update three periods long (tick 5): jitter, counted, tolerated
  cell.RunFor(0.03);
  const auto* arm = cell.Find("arm");
  REQUIRE(arm);
  CHECK(arm->running());
  CHECK(arm->overruns() == 1);
  // three in a row (ticks 20-22): stopped
  cell.RunFor(0.47);
  CHECK(arm->state() == avt::plugin_host::InstanceState::kStopped);
  INFO(log.All());
  CHECK(arm->stop_reason().find("over its period of 2.000 ms (3 in a row") != std::string::npos);
  CHECK(log.Contains("test_plugin_overrun.so"));
  CHECK(cell.holding());
  CHECK(cell.Find("brain")->running());  // the rest of the cell still runs
  CHECK(cell.tick() == 250);
}

TEST_CASE("an update that returns an error stops that instance") {
  avt::test::CapturedLog log;
  const auto registry = Registry("update_error");
  CellRuntime cell(Cell("update_error", Plugins("update_error")), registry, log.sink());
  cell.Activate();
  cell.RunFor(0.1);
  CHECK(cell.Find("arm")->state() == avt::plugin_host::InstanceState::kStopped);
  CHECK(cell.Find("arm")->stop_reason().find("update returned error -6") != std::string::npos);
}

TEST_CASE("NaN in the robot state never reaches the controller: the robot is held") {
  avt::test::CapturedLog log;
  const auto registry = Registry("nan_state");
  CellRuntime cell(Cell("nan", Plugins("nan_state")), registry, log.sink());
  cell.Activate();
  cell.RunFor(0.03);  // 15 robot periods, all valid
  CHECK_FALSE(cell.holding());
  const double q_before = cell.robot_state().q[1];
  cell.RunFor(0.1);
  CHECK(cell.holding());
  CHECK(std::string(cell.hold_reason()).find("not finite") != std::string::npos);
  // the hold command is the last valid position, at zero velocity
  CHECK(std::isfinite(cell.last_command().q_c[0]));
  CHECK(cell.last_command().q_dot_c[1] == 0.0);
  CHECK(std::abs(cell.last_command().q_c[1] - q_before) < 0.05);
  CHECK(log.Contains("robot held"));
}

TEST_CASE("a bad plugin section of a cell config names the file, the key and the line") {
  const auto registry = Registry("good");
  auto error_of = [&](const std::string& name, const std::string& plugins) {
    try {
      CellRuntime cell(Cell(name, plugins), registry, avt::test::CapturedLog().sink());
    } catch (const avt::ConfigError& e) {
      return std::string(e.what());
    }
    FAIL("no error for " << name);
    return std::string();
  };
  std::string message = error_of("unknown_id", "[plugins.arm]\nplugin = \"org.example.robot\"\n");
  CHECK(message.find("plugins.arm.plugin: no plugin with id 'org.example.robot'") != std::string::npos);
  message = error_of("two_robots",
                     "[plugins.a]\nplugin = \"org.avteleop.test.robot\"\n[plugins.b]\nplugin = \"org.avteleop.test.robot\"\n");
  CHECK(message.find("a cell has one robot") != std::string::npos);
  message = error_of("odd_period", Plugins("good").replace(Plugins("good").find("period = 0.01"), 13, "period = 0.003"));
  CHECK(message.find("plugins.brain.period: must be a whole multiple") != std::string::npos);
  message = error_of("bad_param", Plugins("good") + "gain = 3\n");
  CHECK(message.find("plugins.brain.params.gain: unknown parameter") != std::string::npos);
  INFO(message);
  CHECK(message.find("cell.toml:19: plugins.brain.params.gain") != std::string::npos);
}

TEST_CASE("a period of the cell runtime allocates nothing once running") {
  avt::test::CapturedLog log;
  const auto registry = Registry("good");
  CellRuntime cell(Cell("no_alloc", Plugins("good")), registry, log.sink());
  cell.Activate();
  cell.RunFor(0.1);  // first periods: the robot state appears, the controller starts
  const double p_ref[3] = {0.0, 0.0, 0.0};
  const double n[3] = {0.0, 0.0, -1.0};
  avt::test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    cell.SetReference(p_ref, true);
    cell.SetVision(0.05, n);
    cell.Step();
  }
  CHECK(counter.count() == 0);
  CHECK_FALSE(cell.holding());
}

TEST_CASE("a robot state flagged AVT_ROBOT_STATE_FAULT is not followed: the robot is held") {
  avt::test::CapturedLog log;
  const auto registry = Registry("state_fault");
  CellRuntime cell(Cell("state_fault", Plugins("state_fault")), registry, log.sink());
  CHECK(cell.robot_joint_count() == 3);  // the test cell's robot: joints = 3
  cell.Activate();
  cell.RunFor(0.03);
  CHECK_FALSE(cell.robot_fault());
  CHECK(cell.robot_state_valid());
  CHECK_FALSE(cell.holding());
  cell.RunFor(0.1);
  CHECK(cell.robot_fault());
  CHECK(cell.robot_state_read());       // it answers...
  CHECK_FALSE(cell.robot_state_valid());  // ...but its state is not followed
  CHECK(cell.holding());
}

TEST_CASE("with a real-time log hook, a plugin stopped mid-run costs the host no allocation") {
  avt::test::CapturedLog log;
  const auto registry = Registry("update_error");
  CellRuntime cell(Cell("update_error", Plugins("update_error")), registry, log.sink());
  static int messages = 0;
  messages = 0;
  cell.SetRtLog([](void*, avt_log_severity_t, const char*, const char*, const char*) { ++messages; }, nullptr);
  cell.Activate();
  cell.RunFor(0.004);  // the first periods (the controller's first step)
  REQUIRE(cell.Find("arm")->running());
  size_t allocations = 0;
  {
    avt::test::AllocationCounter counter;
    cell.RunFor(0.1);  // the robot's update fails at tick 10: stopped, logged, the robot held
    allocations = counter.count();
  }
  CHECK(cell.Find("arm")->state() == avt::plugin_host::InstanceState::kStopped);
  CHECK(cell.Find("arm")->stop_reason().find("update returned error -6") != std::string::npos);
  CHECK(messages >= 1);
  CHECK(allocations == 0);
}

// --- The contract of ABI 1.3: the real-time calls in the real-time scope, each timed, "not yet"
// and "ended" as statuses of their own (issue 20) ---

namespace {

using avt::plugin_host::Entry;
using avt::plugin_host::InstanceState;

// every plugin of the file `variant` (the robot and the controller both)
PluginRegistry Only(const std::string& variant) { return PluginRegistry({avt::test::TestPlugin(variant)}); }

// The "rt scope: N of M real-time calls inside, init outside" line of instance `name`.
std::string ScopeLine(const avt::test::CapturedLog& log, const std::string& name) {
  for (const auto& line : log.lines) {
    if (line.find(name + " (") != std::string::npos && line.find("rt scope:") != std::string::npos) return line;
  }
  return "";
}

}  // namespace

TEST_CASE("every real-time call runs inside the host's real-time scope, and the life-cycle calls do not") {
  avt::test::CapturedLog log;
  const auto registry = Registry("good");
  {
    CellRuntime cell(Cell("rt_scope", Plugins("good")), registry, log.sink());
    cell.Activate();
    cell.RunFor(0.2);  // update, read_state, write_command (robot); update, step (controller)
    cell.Deactivate();
  }
  INFO(log.All());
  // the robot: 100 updates, 100 read_state, 20 write_command; the controller: 20 updates, 20 steps
  CHECK(ScopeLine(log, "arm").find("rt scope: 220 of 220 real-time calls inside, init outside") != std::string::npos);
  CHECK(ScopeLine(log, "brain").find("rt scope: 40 of 40 real-time calls inside, init outside") != std::string::npos);
}

TEST_CASE("on the wall clock a plugin that sleeps in update is caught in wall time; in simulated time it costs nothing") {
  {
    avt::test::CapturedLog log;
    const auto registry = Registry("sleep_update");
    CellRuntime cell(Cell("sleep_paced", Plugins("sleep_update")), registry, log.sink());
    cell.SetPacedToWallClock(true);
    cell.Activate();
    cell.RunFor(0.1);
    const auto* arm = cell.Find("arm");
    INFO(log.All());
    CHECK(arm->state() == InstanceState::kStopped);
    CHECK(arm->stop_reason().find("update took") != std::string::npos);
    CHECK(arm->stop_reason().find("ms of wall time, over its period of 2.000 ms (3 in a row") != std::string::npos);
  }
  {
    avt::test::CapturedLog log;
    const auto registry = Registry("sleep_update");
    CellRuntime cell(Cell("sleep_sim", Plugins("sleep_update")), registry, log.sink());
    cell.Activate();
    cell.RunFor(0.1);
    CHECK(cell.Find("arm")->running());  // asleep is no CPU time: the simulation does not wait on it
    CHECK(cell.Find("arm")->timing(Entry::kUpdate).overruns == 0);
  }
}

TEST_CASE("read_state and step are timed like update: stopped on the wall clock, counted in simulated time") {
  {
    avt::test::CapturedLog log;
    const auto registry = Registry("slow_read");
    CellRuntime cell(Cell("slow_read_paced", Plugins("slow_read")), registry, log.sink());
    cell.SetPacedToWallClock(true);
    cell.Activate();
    cell.RunFor(0.1);
    const auto* arm = cell.Find("arm");
    INFO(log.All());
    CHECK(arm->state() == InstanceState::kStopped);
    CHECK(arm->stop_reason().find("read_state took") != std::string::npos);
    CHECK(cell.holding());
  }
  {
    avt::test::CapturedLog log;
    const auto registry = Registry("slow_read");
    CellRuntime cell(Cell("slow_read_sim", Plugins("slow_read")), registry, log.sink());
    cell.Activate();
    cell.RunFor(0.1);
    const auto* arm = cell.Find("arm");
    CHECK(arm->running());
    CHECK(arm->timing(Entry::kReadState).overruns >= 25);  // updates 20..49
    CHECK(arm->timing(Entry::kReadState).max_s >= 1.5 * 0.002);
    CHECK(arm->timing(Entry::kUpdate).overruns == 0);
  }
  {
    avt::test::CapturedLog log;
    const auto registry = Only("slow_step");
    CellRuntime cell(Cell("slow_step_paced", Plugins("good")), registry, log.sink());
    cell.SetPacedToWallClock(true);
    cell.Activate();
    cell.RunFor(0.3);
    const auto* brain = cell.Find("brain");
    INFO(log.All());
    CHECK(brain->state() == InstanceState::kStopped);
    CHECK(brain->stop_reason().find("step took") != std::string::npos);
    CHECK(brain->stop_reason().find("over its period of 10.000 ms (3 in a row") != std::string::npos);
    CHECK(cell.holding());
    CHECK(std::string(cell.hold_reason()) == "the controller is stopped");
  }
  {
    avt::test::CapturedLog log;
    const auto registry = Only("slow_step");
    CellRuntime cell(Cell("slow_step_sim", Plugins("good")), registry, log.sink());
    cell.Activate();
    cell.RunFor(0.3);
    const auto* brain = cell.Find("brain");
    CHECK(brain->running());
    CHECK(brain->timing(Entry::kStep).calls == 30);
    CHECK(brain->timing(Entry::kStep).overruns == 21);  // steps 10..30
    CHECK_FALSE(cell.holding());
  }
}

TEST_CASE("a controller's AVT_ERROR_NOT_READY holds the robot for that period and stops nothing") {
  avt::test::CapturedLog log;
  const auto registry = Only("step_not_ready");
  CellRuntime cell(Cell("not_ready", Plugins("good")), registry, log.sink());
  cell.Activate();
  cell.RunFor(0.05);  // steps 1-5: not yet
  INFO(log.All());
  CHECK(cell.holding());
  CHECK(std::string(cell.hold_reason()).find("not ready yet") != std::string::npos);
  CHECK(cell.Find("brain")->running());
  cell.RunFor(2.0);  // from step 11 on it commands: the robot reaches the target
  CHECK(cell.Find("brain")->running());
  CHECK(cell.Find("brain")->timing(Entry::kStep).not_ready == 10);
  CHECK_FALSE(cell.holding());
  CHECK(cell.robot_state().q[0] == doctest::Approx(0.5));
}

TEST_CASE("AVT_ENDED ends an instance normally: deactivated, said, not a stop; the robot holds after its controller ends") {
  avt::test::CapturedLog log;
  const auto registry = Only("step_ended");
  CellRuntime cell(Cell("ended", Plugins("good")), registry, log.sink());
  cell.Activate();
  cell.RunFor(0.5);
  const auto* brain = cell.Find("brain");
  INFO(log.All());
  CHECK(brain->state() == InstanceState::kEnded);
  CHECK(brain->ended());
  CHECK(brain->stop_reason().find("step reported the end of its stream (AVT_ENDED) at t = 0.2") != std::string::npos);
  CHECK(log.Contains("ended: step reported the end"));
  CHECK(cell.holding());
  CHECK(std::string(cell.hold_reason()) == "the controller ended");
  CHECK(cell.Find("arm")->running());
}

TEST_CASE("a plugin sees one is_simulated from init to activate (issue 20: paced runs told init true)") {
  for (const bool paced : {false, true}) {
    avt::test::CapturedLog log;
    const auto registry = Registry("good");
    CellRuntime cell(Cell(paced ? "paced_clock" : "sim_clock", Plugins("good")), registry, log.sink(), nullptr,
                     avt::plugin_host::Site::kBoth, paced);
    cell.Activate();
    INFO(log.All());
    CHECK(log.Contains(paced ? "clock: is_simulated 0 at init, 0 at activate" : "clock: is_simulated 1 at init, 1 at activate"));
  }
}
