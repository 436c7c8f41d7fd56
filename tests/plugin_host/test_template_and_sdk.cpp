// The template plugin (built with the C++ SDK) through the host, and the conformance check.
#include <doctest/doctest.h>

#include <cmath>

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
}

TEST_CASE("conformance check: the template and the good test file pass, broken files fail with reasons") {
  const auto template_report = CheckPluginFile(avt::test::TemplatePlugin());
  CHECK(template_report.passed);
  const auto good = CheckPluginFile(avt::test::TestPlugin("good"));
  CHECK(good.passed);
  for (const char* variant : {"wrong_major", "null_update", "overrun", "update_error", "plugin_init", "no_entry",
                              "nan_state"}) {
    const auto report = CheckPluginFile(avt::test::TestPlugin(variant));
    std::string all;
    for (const auto& line : report.lines) all += line + "\n";
    INFO(variant << "\n" << all);
    CHECK_FALSE(report.passed);
    CHECK(all.find("FAIL: ") != std::string::npos);
  }
}
