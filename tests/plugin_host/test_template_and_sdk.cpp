// The template plugin (built with the C++ SDK) through the host, and the conformance check.
#include <doctest/doctest.h>

#include <utility>
#include <vector>

#include <cmath>
#include <cstddef>

#include "avt/plugin_host/conformance.h"
#include "avt/plugin_host/plugin_instance.h"
#include "plugin_fixtures.h"

using avt::plugin_host::CheckPluginFile;

TEST_CASE("the template robot follows commands with its lag and refuses bad ones") {
  std::shared_ptr<avt::plugin_host::PluginLibrary> lib = avt::plugin_host::PluginLibrary::Open(avt::test::TemplatePlugin());
  avt::plugin_host::HostClock clock;
  avt::test::CapturedLog log;
  auto doc = avt::config::Document::ParseString("[p]\njoints = 2\ntime_constant = 0.05\nmax_speed = 100.0\n"
                                                "lower = [-1, -1]\nupper = [1, 1]\n", "cell.toml");
  auto robot = avt::plugin_host::PluginInstance::Create(lib, "org.avteleop.template.robot", "arm",
                                                        doc->root().TakeOpaqueTable("p"), &clock, log.sink());
  robot->Activate(0.01);
  const auto* ext = robot->robot();
  REQUIRE(ext);
  CHECK(ext->joint_count(robot->plugin()) == 2);
  avt_joint_state_t state{};
  CHECK(ext->read_state(robot->plugin(), &state) == AVT_ERROR_NOT_READY);

  avt_joint_command_t command{};
  command.struct_size = sizeof command;
  command.joint_count = 2;
  command.q_c[0] = 0.8;
  command.q_c[1] = -0.4;
  REQUIRE(ext->write_command(robot->plugin(), &command) == AVT_OK);
  for (int k = 0; k < 5; ++k) robot->Update({sizeof(avt_update_context_t), 0, static_cast<uint64_t>(k), k * 0.01, 0.01});
  REQUIRE(ext->read_state(robot->plugin(), &state) == AVT_OK);
  // after one time constant (5 periods of 10 ms = 50 ms) a first-order lag covers 1 - 1/e
  CHECK(state.q[0] == doctest::Approx(0.8 * (1 - std::exp(-1.0))).epsilon(1e-9));
  CHECK(state.q[1] == doctest::Approx(-0.4 * (1 - std::exp(-1.0))).epsilon(1e-9));

  command.q_c[0] = 1.5;  // beyond the upper limit
  CHECK(ext->write_command(robot->plugin(), &command) == AVT_ERROR_LIMIT);
  command.q_c[0] = std::nan("");
  CHECK(ext->write_command(robot->plugin(), &command) == AVT_ERROR_NOT_FINITE);
  command.joint_count = 3;
  CHECK(ext->write_command(robot->plugin(), &command) == AVT_ERROR_BAD_ARGUMENT);

  // ABI 1.3: struct_size is the reader's capacity. A reader whose struct ends before q_dot (an
  // older, smaller one) gets what fits and nothing beyond it; 0 (a reader before 1.3) the whole
  avt_joint_state_t old{};
  old.struct_size = offsetof(avt_joint_state_t, q_dot);
  old.q_dot[0] = 42.0;
  old.flags = 7u;
  REQUIRE(ext->read_state(robot->plugin(), &old) == AVT_OK);
  CHECK(old.struct_size == offsetof(avt_joint_state_t, q_dot));
  CHECK(old.joint_count == 2);
  CHECK(old.q[0] == state.q[0]);
  CHECK(old.q_dot[0] == 42.0);  // beyond the reader's struct: untouched
  CHECK(old.flags == 7u);
  avt_joint_state_t whole{};
  REQUIRE(ext->read_state(robot->plugin(), &whole) == AVT_OK);
  CHECK(whole.struct_size == sizeof whole);
  CHECK(whole.flags == AVT_ROBOT_STATE_VALID);
  avt_joint_state_t tiny{};
  tiny.struct_size = 4;  // not even its own header
  CHECK(ext->read_state(robot->plugin(), &tiny) == AVT_ERROR_BAD_ARGUMENT);
}

TEST_CASE("conformance check: the template and the good test file pass, broken files fail with reasons") {
  const auto template_report = CheckPluginFile(avt::test::TemplatePlugin());
  CHECK(template_report.passed);
  // the good file's controller is stepped from a state of the robot it controls ([check] robot_q)
  avt::plugin_host::ConformanceOptions options;
  options.robot_q = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const auto good = CheckPluginFile(avt::test::TestPlugin("good"), options);
  std::string good_text;
  for (const auto& line : good.lines) good_text += line + "\n";
  INFO(good_text);
  CHECK(good.passed);
  // the whole surface, item by item, each entry point timed
  for (const char* item : {"ok: org.avteleop.test.robot: write_command refuses a NaN command (AVT_ERROR_NOT_FINITE (-4))",
                           "ok: org.avteleop.test.robot: write_command refuses a command outside the joint limits (AVT_ERROR_LIMIT (-7))",
                           "ok: org.avteleop.test.robot: after the refused commands the state is finite",
                           "ok: org.avteleop.test.robot: read_state writes within the reader's struct_size (an older reader's 80 of 152 bytes)",
                           "ok: org.avteleop.test.robot: read_state timed: 6",
                           "ok: org.avteleop.test.controller: step gives a finite command of 6 joints",
                           "ok: org.avteleop.test.controller: a NaN joint state gives no NaN command (AVT_ERROR_NOT_FINITE (-4))",
                           "ok: org.avteleop.test.controller: it refused the NaN joint state with an error and was stopped",
                           "ok: org.avteleop.test.controller: step timed: 6"}) {
    CHECK_MESSAGE(good_text.find(item) != std::string::npos, item);
  }
  // each broken file fails, saying why
  const std::vector<std::pair<const char*, const char*>> broken = {
      {"wrong_major", "major version"},
      {"null_update", "null function: update"},
      {"overrun", "update over its period"},
      {"update_error", "update returned error -6 (AVT_ERROR_DEVICE)"},
      {"plugin_init", "init failed"},
      {"no_entry", "avt_plugin_entry"},
      {"nan_state", "read_state gave non-finite joint values"},
      {"slow_read", "read_state over its period of 10.000 ms 3 times in a row"},
      {"accepts_any", "write_command accepted a command with NaN"},
      {"slow_step", "step over its period of 10.000 ms 3 times in a row"},
  };
  for (const auto& [variant, reason] : broken) {
    const auto report = CheckPluginFile(avt::test::TestPlugin(variant), options);
    std::string all;
    for (const auto& line : report.lines) all += line + "\n";
    INFO(variant << "\n" << all);
    CHECK_FALSE(report.passed);
    CHECK(all.find("FAIL: ") != std::string::npos);
    CHECK(all.find(reason) != std::string::npos);
  }
  // a controller checked without a robot state to step from: said, and a failure
  const auto no_state = CheckPluginFile(avt::test::TestPlugin("good"));
  std::string text;
  for (const auto& line : no_state.lines) text += line + "\n";
  INFO(text);
  CHECK_FALSE(no_state.passed);
  CHECK(text.find("FAIL: org.avteleop.test.controller: a controller is checked from a joint state") != std::string::npos);
}
