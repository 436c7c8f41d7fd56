#include <HD/hd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <doctest/doctest.h>

#include "avt/base/error.h"
#include "avt/config/document.h"
#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/plugin_library.h"

using namespace avt;

namespace {

struct Log {
  std::string all;
  plugin_host::LogSink sink() {
    return [this](avt_log_severity_t, const std::string& source, const std::string& message) {
      all += source + ": " + message + "\n";
    };
  }
};

std::unique_ptr<plugin_host::PluginInstance> Open(std::shared_ptr<plugin_host::PluginLibrary> lib,
                                                  plugin_host::HostClock* clock, Log* log) {
  return plugin_host::PluginInstance::Create(lib, "org.avteleop.openhaptics", "stylus", {}, clock, log->sink());
}

void WaitTicks(unsigned long n) {
  const unsigned long start = fake_hd_servo_ticks();
  for (int i = 0; i < 2000 && fake_hd_servo_ticks() < start + n; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace

TEST_CASE("the OpenHaptics plugin against a fake HD device: units, limits, deadman, force, faults") {
  std::shared_ptr<plugin_host::PluginLibrary> lib = plugin_host::PluginLibrary::Open(AVT_FAKE_OH_PLUGIN);
  plugin_host::HostClock clock;
  Log log;
  auto stylus = Open(lib, &clock, &log);
  INFO(log.all);
  CHECK(log.all.find("opened Touch (fake)") != std::string::npos);
  const avt_plugin_haptic_t* haptic = stylus->haptic();
  REQUIRE(haptic);

  // limits: mm -> m, N/mm -> N/m, the smaller of the device's 3.3 N and max_force (1 N)
  avt_haptic_limits_t limits{};
  limits.struct_size = sizeof limits;
  haptic->get_limits(stylus->plugin(), &limits);
  CHECK(limits.workspace_min[0] == doctest::Approx(-0.080));
  CHECK(limits.workspace_max[2] == doctest::Approx(0.035));
  CHECK(limits.max_stiffness_n_per_m == doctest::Approx(1020.0));
  CHECK(limits.max_force_n[1] == doctest::Approx(1.0));

  stylus->Activate(0.001);
  const double p[3] = {12.0, -5.0, 30.0}, v[3] = {100.0, 0.0, -50.0};
  fake_hd_set_stylus(p, v, HD_DEVICE_BUTTON_1);
  WaitTicks(5);
  avt_haptic_state_t state{};
  state.struct_size = sizeof state;
  REQUIRE(haptic->read_state(stylus->plugin(), &state) == AVT_OK);
  CHECK(state.stylus.position[0] == doctest::Approx(0.012));
  CHECK(state.stylus.position[2] == doctest::Approx(0.030));
  CHECK(state.velocity[0] == doctest::Approx(0.1));
  CHECK(state.stylus.orientation[0] == doctest::Approx(1.0));
  CHECK(state.buttons == AVT_HAPTIC_BUTTON_DEADMAN);
  fake_hd_set_stylus(p, v, HD_DEVICE_BUTTON_2);  // the other button is not the deadman
  WaitTicks(5);
  REQUIRE(haptic->read_state(stylus->plugin(), &state) == AVT_OK);
  CHECK(state.buttons == 0u);

  // the force reaches the device in the servo loop, saturated at the limit
  const double f[3] = {0.5, -2.0, 0.0};
  CHECK(haptic->write_force(stylus->plugin(), f) == AVT_OK);
  WaitTicks(5);
  double rendered[3];
  fake_hd_last_force(rendered);
  CHECK(rendered[0] == doctest::Approx(0.5));
  CHECK(rendered[1] == doctest::Approx(-1.0));
  // NaN: refused, zero rendered
  const double bad[3] = {std::numeric_limits<double>::quiet_NaN(), 0.2, 0.0};
  CHECK(haptic->write_force(stylus->plugin(), bad) == AVT_ERROR_NOT_FINITE);
  WaitTicks(5);
  fake_hd_last_force(rendered);
  CHECK(rendered[0] == 0.0);
  CHECK(rendered[1] == 0.0);

  // a device fault in the servo loop: read_state says so (the haptic watchdog stops the robot)
  fake_hd_fail_servo(1);
  WaitTicks(5);
  CHECK(haptic->read_state(stylus->plugin(), &state) == AVT_ERROR_DEVICE);
  fake_hd_fail_servo(0);
  WaitTicks(5);
  CHECK(haptic->read_state(stylus->plugin(), &state) == AVT_OK);
  stylus->Deactivate();
  stylus.reset();

  // no device: the instance is not created and the log says which device and why
  fake_hd_fail_open(1);
  Log failed;
  CHECK_THROWS_AS(Open(lib, &clock, &failed), ConfigError);
  CHECK(failed.all.find("cannot open the haptic device 'default': communication error") != std::string::npos);
  fake_hd_fail_open(0);
}
