#include "avt/plugin_host/conformance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>

#include "avt/plugin_host/plugin_instance.h"

namespace avt::plugin_host {

namespace {

std::string Ms(double seconds) {
  char text[32];
  if (seconds < 1e-3) {
    std::snprintf(text, sizeof text, "%.1f us", seconds * 1e6);
  } else {
    std::snprintf(text, sizeof text, "%.3f ms", seconds * 1e3);
  }
  return text;
}

}  // namespace

ConformanceReport CheckPluginFile(const std::filesystem::path& file, const ConformanceOptions& options) {
  ConformanceReport report;
  auto ok = [&](const std::string& line) { report.lines.push_back("ok: " + line); };
  auto bad = [&](const std::string& line) { report.lines.push_back("FAIL: " + line); };
  std::vector<std::string> messages;
  LogSink sink = [&](avt_log_severity_t severity, const std::string& source, const std::string& message) {
    if (severity >= AVT_LOG_WARNING) messages.push_back(source + ": " + message);
  };

  std::shared_ptr<PluginLibrary> library;
  try {
    library = PluginLibrary::Open(file);
  } catch (const ConfigError& e) {
    bad(e.reason());
    return report;
  }
  ok("loads; plugin ABI " + VersionString(library->abi_version()) + " (host " +
     std::to_string(AVT_ABI_VERSION_MAJOR) + "." + std::to_string(AVT_ABI_VERSION_MINOR) + ")");
  ok("entry, factory and " + std::to_string(library->descriptors().size()) + " descriptor(s) complete");

  bool all_passed = true;
  HostClock clock;
  for (const auto* desc : library->descriptors()) {
    const std::string id = desc->id;
    bool passed = true;
    std::vector<double> times;
    for (int cycle = 0; cycle < options.cycles && passed; ++cycle) {
      try {
        auto instance = PluginInstance::Create(library, id, "check", options.params, &clock, sink);
        instance->Activate(options.period_s);
        for (int k = 0; k < options.updates; ++k) {
          avt_update_context_t context{sizeof(avt_update_context_t), 0, static_cast<uint64_t>(k),
                                       k * options.period_s, options.period_s};
          clock.Set(context.time_s);
          if (!instance->Update(context)) {
            instance->FinishStop();
            bad(id + ": " + instance->stop_reason());
            passed = false;
            break;
          }
          times.push_back(instance->last_update_s());
          // the check holds a plugin to the wall clock's rule, whatever the clock: late three
          // updates in a row is a failure (a real cell would stop it)
          if (instance->overruns_in_a_row() >= PluginInstance::kOverrunsInARow) {
            char text[160];
            std::snprintf(text, sizeof text, "update over its period of %.3f ms %d times in a row (the last %.3f ms)",
                          options.period_s * 1e3, instance->overruns_in_a_row(), instance->last_update_s() * 1e3);
            bad(id + ": " + text);
            passed = false;
            break;
          }
        }
        // a robot must report a finite state of its own joint count, and take it back as a command
        if (passed && instance->robot()) {
          const auto* robot = instance->robot();
          avt_joint_state_t state{};
          const avt_status_t read = robot->read_state(instance->plugin(), &state);
          const uint32_t joints = robot->joint_count(instance->plugin());
          bool finite = true;
          for (uint32_t j = 0; j < state.joint_count && j < AVT_MAX_JOINTS; ++j) {
            finite = finite && std::isfinite(state.q[j]) && std::isfinite(state.q_dot[j]);
          }
          if (read != AVT_OK) {
            bad(id + ": read_state returned " + std::to_string(read) + " after " + std::to_string(options.updates) +
                " updates");
            passed = false;
          } else if (state.joint_count != joints) {
            bad(id + ": read_state gave " + std::to_string(state.joint_count) + " joints, joint_count says " +
                std::to_string(joints));
            passed = false;
          } else if (!finite) {
            bad(id + ": read_state gave non-finite joint values");
            passed = false;
          } else {
            avt_joint_command_t hold{};
            hold.struct_size = sizeof hold;
            hold.joint_count = joints;
            for (uint32_t j = 0; j < joints; ++j) hold.q_c[j] = state.q[j];
            const avt_status_t written = robot->write_command(instance->plugin(), &hold);
            if (written != AVT_OK) {
              bad(id + ": write_command refused its own current position (" + std::to_string(written) + ")");
              passed = false;
            }
          }
        }
        // a stylus must give sane limits, a finite state, take a zero force and refuse a NaN one
        if (passed && instance->haptic()) {
          const auto* haptic = instance->haptic();
          avt_haptic_limits_t limits{};
          limits.struct_size = sizeof limits;
          haptic->get_limits(instance->plugin(), &limits);
          bool limits_ok = std::isfinite(limits.max_stiffness_n_per_m) && limits.max_stiffness_n_per_m > 0.0;
          for (int i = 0; i < 3; ++i) {
            limits_ok = limits_ok && std::isfinite(limits.max_force_n[i]) && limits.max_force_n[i] > 0.0 &&
                        limits.workspace_min[i] < limits.workspace_max[i];
          }
          avt_haptic_state_t state{};
          state.struct_size = sizeof state;
          const avt_status_t read = haptic->read_state(instance->plugin(), &state);
          bool finite = std::isfinite(state.stamp_s);
          for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(state.stylus.position[i]) && std::isfinite(state.velocity[i]);
          const double zero[3] = {0.0, 0.0, 0.0};
          const double nan[3] = {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
          if (!limits_ok) {
            bad(id + ": get_limits gave a force limit or stiffness that is not positive, or an empty workspace");
            passed = false;
          } else if (read != AVT_OK) {
            bad(id + ": read_state returned " + std::to_string(read) + " after " + std::to_string(options.updates) +
                " updates");
            passed = false;
          } else if (!finite) {
            bad(id + ": read_state gave a non-finite stylus state");
            passed = false;
          } else if (haptic->write_force(instance->plugin(), zero) != AVT_OK) {
            bad(id + ": write_force refused a zero force");
            passed = false;
          } else if (haptic->write_force(instance->plugin(), nan) == AVT_OK) {
            bad(id + ": write_force accepted a NaN force (it must refuse it and render zero)");
            passed = false;
          }
          haptic->write_force(instance->plugin(), zero);
        }
        instance->Deactivate();
      } catch (const ConfigError& e) {
        bad(id + ": " + e.reason());
        passed = false;
      }
    }
    if (passed) {
      std::sort(times.begin(), times.end());
      ok(id + " (" + desc->kind + "): " + std::to_string(options.cycles) + " life cycles" +
         (desc->kind == std::string(AVT_PLUGIN_KIND_ROBOT)    ? " with a state/command round trip"
          : desc->kind == std::string(AVT_PLUGIN_KIND_HAPTIC) ? " with limits, a state and the force path"
                                                              : "") +
         ", update median " +
         Ms(times[times.size() / 2]) + ", max " + Ms(times.back()) + " against a period of " +
         Ms(options.period_s));
    }
    all_passed = all_passed && passed;
  }
  for (const auto& m : messages) report.lines.push_back("note: " + m);

  library.reset();
  try {
    PluginLibrary::Open(file);
    ok("unloads and loads again");
  } catch (const ConfigError& e) {
    bad("loading a second time: " + e.reason());
    all_passed = false;
  }
  report.passed = all_passed;
  return report;
}

}  // namespace avt::plugin_host
