// One plugin instance and its life cycle, guarded: the host never trusts a plugin.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "avt/abi.h"
#include "avt/plugin_host/instance_host.h"
#include "avt/plugin_host/plugin_library.h"

namespace avt::plugin_host {

enum class InstanceState { kInitialized, kActive, kStopped };

class PluginInstance {
 public:
  // Creates instance `name` of `plugin_id` from `library`, calls its init, checks that it provides
  // the complete extension its kind requires, and checks its parameters. Throws avt::ConfigError
  // naming the plugin file, the instance and the reason.
  static std::unique_ptr<PluginInstance> Create(std::shared_ptr<PluginLibrary> library,
                                                const std::string& plugin_id, const std::string& name,
                                                config::OpaqueTable params, const HostClock* clock,
                                                LogSink sink,
                                                const std::function<void(InstanceHost&)>& prepare_host = {});
  ~PluginInstance();  // deactivates if active, destroys

  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;

  // Activates at `period_s`; throws avt::ConfigError when the plugin refuses. [main-thread]
  void Activate(double period_s);
  // [main-thread]
  void Deactivate();

  // Runs one update and times it. Returns false when the instance must stop (its update returned
  // an error or overran its period); the reason is kept, and FinishStop() acts on it. Allocates
  // nothing. [rt-thread]
  // The budget is the period: an update over it is counted (overruns()); on the wall clock (the
  // host clock not simulated, or paced) the instance stops after
  // kOverrunsInARow overruns in a row, or one update longer than kOverrunFactor periods (a plugin that
  // hangs). A single late update is jitter — measured here: the simulated robot's 2 ms update once
  // "took" 3.6 ms of thread CPU time on this virtual machine, a plugin that does microseconds of work —
  // and the watchdogs of the streams it feeds already handle late data.
  // The budget is the period. On the wall clock it is measured in wall time; in simulated time in
  // the update's own CPU time (CLOCK_THREAD_CPUTIME_ID), so that the host being preempted on a
  // busy machine does not stop a plugin that did nothing wrong (measured: a 1 ms stylus update
  // "overran" now and then while a build ran beside the simulation).
  bool Update(const avt_update_context_t& context);
  // Call on the main thread after Update returned false: deactivates, logs the reason naming the
  // plugin file, and leaves the instance stopped.
  void FinishStop();
  // Stops the instance now for `reason` (e.g. a robot command it refused). [main-thread; the
  // host's part allocates nothing for a reason under 255 characters when the host logs through a
  // real-time hook (InstanceHost::SetRtLog): what the plugin's deactivate does is the plugin's]
  void Stop(std::string_view reason);

  InstanceState state() const { return state_; }
  bool running() const { return state_ == InstanceState::kActive && !stop_pending_; }
  const std::string& name() const { return name_; }
  const std::string& kind() const { return kind_; }
  const avt_plugin_descriptor_t& descriptor() const { return *desc_; }
  const PluginLibrary& library() const { return *library_; }
  const avt_plugin_t* plugin() const { return plugin_; }
  InstanceHost& host() { return *host_; }
  const std::string& stop_reason() const { return stop_reason_; }
  double period_s() const { return period_s_; }
  double last_update_s() const { return last_update_s_; }
  double max_update_s() const { return max_update_s_; }
  uint64_t overruns() const { return overruns_; }  // updates over their period, in all
  int overruns_in_a_row() const { return overruns_in_a_row_; }
  static constexpr int kOverrunsInARow = 3;
  static constexpr double kOverrunFactor = 10.0;

  // The extension tables, validated at creation; null when the kind does not have them.
  const avt_plugin_robot_t* robot() const { return robot_; }
  const avt_plugin_controller_t* controller() const { return controller_; }
  const avt_plugin_wrench_t* wrench() const { return wrench_; }
  const avt_plugin_haptic_t* haptic() const { return haptic_; }
  const avt_plugin_depth_t* depth() const { return depth_; }

 private:
  PluginInstance() = default;
  std::string Describe() const;  // "instance 'robot' (org.x.robot in /path/file.so)"

  std::shared_ptr<PluginLibrary> library_;
  const avt_plugin_descriptor_t* desc_ = nullptr;
  std::string name_, kind_;
  std::unique_ptr<InstanceHost> host_;
  const HostClock* clock_ = nullptr;
  const avt_plugin_t* plugin_ = nullptr;
  InstanceState state_ = InstanceState::kInitialized;
  double period_s_ = 0.0;
  double last_update_s_ = 0.0, max_update_s_ = 0.0;
  bool stop_pending_ = false;
  int overruns_in_a_row_ = 0;
  uint64_t overruns_ = 0;
  std::array<char, 160> pending_reason_{};
  std::string stop_reason_;
  const avt_plugin_robot_t* robot_ = nullptr;
  const avt_plugin_controller_t* controller_ = nullptr;
  const avt_plugin_wrench_t* wrench_ = nullptr;
  const avt_plugin_haptic_t* haptic_ = nullptr;
  const avt_plugin_depth_t* depth_ = nullptr;
};

}  // namespace avt::plugin_host
