// One plugin instance and its life cycle, guarded: the host never trusts a plugin.
#pragma once

#include <array>
#include <cstdint>
#include <ctime>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "avt/abi.h"
#include "avt/plugin_host/instance_host.h"
#include "avt/plugin_host/plugin_library.h"

namespace avt::plugin_host {

// kStopped: the host stopped it (an error status, an overrun on the wall clock, a refused
// command); kEnded: the plugin said its stream ended normally (AVT_ENDED: a replay at its end).
enum class InstanceState { kInitialized, kActive, kStopped, kEnded };

// The real-time entry points of the ABI, each timed by the host on its own.
enum class Entry : uint8_t { kUpdate, kStep, kReadState, kWriteCommand, kRead, kWriteForce, kAcquireFrame, kReleaseFrame };
inline constexpr size_t kEntryCount = 8;
// "update", "step", "read_state", ... (the ABI's names)
const char* EntryName(Entry entry);
// "AVT_ERROR_NOT_FINITE", "AVT_ENDED", ... or "status N" for one the ABI does not define.
const char* StatusName(avt_status_t status);

// What the host measured of one entry point of one instance. Times are the budget's clock: wall
// time on the wall clock, the call's own CPU time in simulated time.
struct EntryTiming {
  uint64_t calls = 0;
  uint64_t overruns = 0;    // calls longer than the instance's period
  uint64_t not_ready = 0;   // calls that answered AVT_ERROR_NOT_READY
  int in_a_row = 0;         // overruns in a row, now
  double last_s = 0.0, max_s = 0.0, total_s = 0.0;
};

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

  // The real-time calls into the plugin. Each runs inside the host's real-time scope (the thread
  // check's is_rt_thread() is true there), is timed, and its status interpreted; none allocates.
  // [rt-thread: the cell's loop, never two calls into one instance at once]
  //
  // Timing. Every call's budget is the instance's period. On the wall clock (the host clock not
  // simulated, or paced: --realtime, the GUI, the two sites) it is measured in wall time, so a
  // plugin that sleeps or blocks is caught; in simulated time in the call's own CPU time
  // (CLOCK_THREAD_CPUTIME_ID), so that the host being preempted on a busy machine does not count
  // (measured: a 1 ms stylus update "overran" now and then while a build ran beside the
  // simulation). A call over the budget is counted (timing(entry).overruns). On the wall clock the
  // instance stops after kOverrunsInARow overruns in a row of one entry point, or one call longer
  // than kOverrunFactor periods (a plugin that hangs); in simulated time an overrun changes nothing
  // the cell computes and is only counted (acting on it made a run's outcome depend on the
  // machine's load). A single late call is jitter — the simulated robot's 2 ms update once "took"
  // 3.6 ms of thread CPU time on this virtual machine — and the watchdogs of the streams it feeds
  // handle late data.
  //
  // Statuses. AVT_OK and the positive statuses the ABI reserves go on. AVT_ERROR_NOT_READY ("not
  // yet") never stops an instance: it is counted, and the data is missing this period (the
  // controller's: the robot holds). AVT_ENDED ends the instance normally (state kEnded, logged as
  // information, not a fault). Any other negative status from update or step stops the instance;
  // from a read it means no usable data this period (the stream's watchdog judges), from
  // write_command a refused command (the host holds the robot).
  //
  // When the instance must stop or end, stop_pending() is true and the call returns what the
  // plugin said; FinishStop() acts on it.
  // Returns false when the instance must stop or end.
  bool Update(const avt_update_context_t& context);
  avt_status_t Step(const avt_controller_input_t* input, avt_controller_output_t* output);
  avt_status_t ReadRobotState(avt_joint_state_t* state);
  avt_status_t WriteCommand(const avt_joint_command_t* command);
  avt_status_t ReadWrench(avt_wrench_sample_t* sample);
  avt_status_t ReadHapticState(avt_haptic_state_t* state);
  avt_status_t WriteForce(const double force[3]);
  avt_status_t AcquireFrame(avt_depth_frame_t* frame);
  void ReleaseFrame(const avt_depth_frame_t* frame);
  bool stop_pending() const { return stop_pending_; }
  // Call after a call above set stop_pending(): deactivates, logs the reason naming the plugin
  // file, and leaves the instance stopped (or ended). [the thread that made the call]
  void FinishStop();
  // Stops the instance now for `reason` (e.g. a robot command it refused). [main-thread; the
  // host's part allocates nothing for a reason under 255 characters when the host logs through a
  // real-time hook (InstanceHost::SetRtLog): what the plugin's deactivate does is the plugin's]
  void Stop(std::string_view reason);

  InstanceState state() const { return state_; }
  bool running() const { return state_ == InstanceState::kActive && !stop_pending_; }
  bool ended() const { return state_ == InstanceState::kEnded; }
  const std::string& name() const { return name_; }
  const std::string& kind() const { return kind_; }
  const avt_plugin_descriptor_t& descriptor() const { return *desc_; }
  const PluginLibrary& library() const { return *library_; }
  const avt_plugin_t* plugin() const { return plugin_; }
  InstanceHost& host() { return *host_; }
  const std::string& stop_reason() const { return stop_reason_; }
  double period_s() const { return period_s_; }
  // what the host measured of each entry point (see Update)
  const EntryTiming& timing(Entry entry) const { return timing_[static_cast<size_t>(entry)]; }
  double last_update_s() const { return timing(Entry::kUpdate).last_s; }
  double max_update_s() const { return timing(Entry::kUpdate).max_s; }
  uint64_t overruns() const;  // calls over their period, every entry point together
  int overruns_in_a_row() const { return timing(Entry::kUpdate).in_a_row; }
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
  // Starts a timed real-time call; End accounts for it and interprets its status.
  struct CallStart {
    timespec cpu{};
    int64_t wall_ns = 0;
    bool cpu_clock = false;
  };
  CallStart Begin() const;
  void End(Entry entry, const CallStart& start, avt_status_t status);

  std::shared_ptr<PluginLibrary> library_;
  const avt_plugin_descriptor_t* desc_ = nullptr;
  std::string name_, kind_;
  std::unique_ptr<InstanceHost> host_;
  const HostClock* clock_ = nullptr;
  const avt_plugin_t* plugin_ = nullptr;
  InstanceState state_ = InstanceState::kInitialized;
  double period_s_ = 0.0;
  std::array<EntryTiming, kEntryCount> timing_{};
  bool stop_pending_ = false;
  bool end_pending_ = false;  // the pending stop is the plugin's AVT_ENDED
  std::array<char, 160> pending_reason_{};
  std::string stop_reason_;
  const avt_plugin_robot_t* robot_ = nullptr;
  const avt_plugin_controller_t* controller_ = nullptr;
  const avt_plugin_wrench_t* wrench_ = nullptr;
  const avt_plugin_haptic_t* haptic_ = nullptr;
  const avt_plugin_depth_t* depth_ = nullptr;
};

}  // namespace avt::plugin_host
