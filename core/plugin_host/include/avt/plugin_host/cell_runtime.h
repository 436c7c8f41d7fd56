// The plugins of one cell, run together: each instance's update at its period, the robot state
// routed to the controller, the controller's command routed to the robot.
//
// Order within a period: devices (robot, F/T, stylus, cameras) update first, then the robot state
// is read, then the controller steps, then its command is written to the robot. When the
// controller is missing, stopped, or returns a command that is not finite, the robot is commanded
// to hold its last valid position (zero velocity) and the reason is logged once.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "avt/config/cell_config.h"
#include "avt/plugin_host/discovery.h"
#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/robot_model.h"

namespace avt::plugin_host {

// Which of a cell's plugins a runtime runs: all of them (one process), the robot site's (every
// plugin but the haptic devices: `avteleop cell`) or the operator site's (the haptic devices only:
// `avteleop station`). Both sites read the same cell file.
enum class Site { kBoth, kRobot, kOperator };

// The kind (AVT_PLUGIN_KIND_*) of the plugin `plugin_id` names, from its file's descriptor,
// without creating an instance. Throws avt::ConfigError as CellRuntime does for an unknown id.
std::string PluginKind(const PluginRegistry& registry, const std::string& plugin_id);

class CellRuntime {
 public:
  // Creates and initialises every [plugins.*] instance of `cell`. Throws avt::ConfigError naming
  // the config file, the instance and the reason (unknown id, two robots, a period that is not a
  // multiple of the shortest one, init failed, ...).
  // `sim_scene`: the simulated cell's truth offered to plugins as avt.sim-scene/1 (null: not
  // offered); it must outlive the runtime.
  // `site`: which of the plugins run here (the base period is the shortest of those).
  // `paced`: the cell will be stepped at the wall clock's pace (--realtime, the GUI, the sites):
  // plugins see is_simulated false from their init on (HostClock::SetPaced).
  CellRuntime(const config::CellConfig& cell, const PluginRegistry& registry, LogSink sink = StderrLogSink,
              const SimScene* sim_scene = nullptr, Site site = Site::kBoth, bool paced = false);
  ~CellRuntime();
  // instances point into it (the cell state they are offered): never copied or moved
  CellRuntime(const CellRuntime&) = delete;
  CellRuntime& operator=(const CellRuntime&) = delete;

  // The same as the constructor's `paced`, for a runtime made without it; plugins initialised
  // before it saw is_simulated true in init (prefer the constructor). [main-thread, before Activate]
  void SetPacedToWallClock(bool paced) { clock_.SetPaced(paced); }
  // Activates every instance at its period. [main-thread]
  void Activate();
  // Deactivates every running instance. [main-thread]
  void Deactivate();

  // Advances one base period (the shortest instance period) in simulated time: BeginStep() then
  // EndStep(). Between the two, the host's supervisor sees this period's device data and sets the
  // controller's inputs (SetReference, SetVision, ForceHold) before the controller runs.
  void Step();
  // The clock, every device's update, the reads of the robot, F/T sensor and stylus.
  void BeginStep();
  // The controller (when due) and the command to the robot; then the clock moves on.
  void EndStep();
  // While on, every command is a hold of the last measured position, whatever the controller
  // says (the supervisor's abort and robot-state faults): the stop that always works.
  void ForceHold(bool on, const char* reason = "forced hold");
  // Attaches a simulated operator (avt.sim-operator/1) for every instance. [main-thread]
  void SetSimOperator(InstanceHost::SimHandFn fn, void* user);
  // Steps until the clock reaches `duration_s` more.
  void RunFor(double duration_s);

  double time_s() const { return clock_.now_s(); }
  double base_period_s() const { return base_period_s_; }
  uint64_t tick() const { return tick_; }

  // Inputs of the controller from the operator's side and from vision (until those are plugins
  // of their own). p_ref in m in B; n unit in B; d in m.
  void SetReference(const double p_ref[3], bool engaged);
  void SetVision(double d, const double n[3]);

  const avt_joint_state_t& robot_state() const { return robot_state_; }
  bool robot_state_valid() const { return robot_state_valid_; }
  const avt_controller_output_t& controller_output() const { return controller_output_; }
  bool has_controller() const { return controller_ != nullptr; }
  bool has_robot() const { return robot_ != nullptr; }
  double controller_period_s() const { return static_cast<double>(controller_ratio_) * base_period_s_; }
  // True when the controller ran in the last Step (once per controller period).
  bool controller_stepped() const { return controller_stepped_; }
  const avt_joint_command_t& last_command() const { return command_; }
  // The latest F/T sample (raw, as the sensor gave it) and whether it is valid and finite.
  const avt_wrench_sample_t& wrench() const { return wrench_; }
  bool wrench_valid() const { return wrench_valid_; }
  // The stylus (when the cell has a haptic device): its latest state, whether it was read this
  // period, and the force to render. [between BeginStep and EndStep]
  bool has_haptic() const { return haptic_ != nullptr; }
  const avt_haptic_state_t& haptic_state() const { return haptic_state_; }
  bool haptic_valid() const { return haptic_valid_; }
  avt_status_t WriteHapticForce(const double force[3]);
  const avt_haptic_limits_t& haptic_limits() const { return haptic_limits_; }
  double haptic_period_s() const { return static_cast<double>(haptic_ratio_) * base_period_s_; }
  double robot_period_s() const { return static_cast<double>(robot_ratio_) * base_period_s_; }
  double wrench_period_s() const { return static_cast<double>(wrench_ratio_) * base_period_s_; }
  bool has_wrench() const { return wrench_sensor_ != nullptr; }
  // Whether a read this period returned data at all (finite or not): the watchdogs tell "late"
  // (nothing came) from "not finite" (something came, with NaN in it).
  bool robot_state_read() const { return robot_state_read_; }
  bool wrench_read() const { return wrench_read_; }
  // True when the last command written was a hold (no usable controller output).
  bool holding() const { return holding_; }
  // why (static text; "" when not holding)
  const char* hold_reason() const { return hold_reason_; }
  // The robot plugin's joint count (its joint_count()); 0 without a robot.
  uint32_t robot_joint_count() const;
  // The last state read carried AVT_ROBOT_STATE_FAULT: the robot's controller reports a fault or a
  // stop. Such a state is not valid (robot_state_valid() is false): the robot is not followed.
  bool robot_fault() const { return robot_fault_; }
  // Messages of the runtime and of every instance go to `fn` from now on, without allocating (the
  // cell pipeline's journal). [main-thread, before Activate]
  void SetRtLog(RtLogFn fn, void* user);

  // The depth cameras (avt.depth/1), in the cell file's order: calibration read at creation, the
  // frame acquired this period (fresh) — valid until EndStep, which releases it.
  struct DepthCamera {
    PluginInstance* instance = nullptr;
    avt_depth_intrinsics_t intrinsics{};
    avt_pose_t X_BC{};
    avt_depth_frame_t frame{};
    bool fresh = false;
    uint64_t frames = 0, rejected = 0;  // acquired; refused (wrong size, null data)
  };
  const std::vector<DepthCamera>& depth_cameras() const { return depth_; }

  // The cell's robot as plugins get it (avt.robot-model/1: its home resolved); null without one.
  const RobotModel* robot_model() const { return robot_model_.get(); }

  const std::vector<std::unique_ptr<PluginInstance>>& instances() const { return instances_; }
  PluginInstance* Find(const std::string& name) const;

 private:
  void UpdateInstance(PluginInstance& instance, uint64_t ratio);
  // After a real-time call: stops (or ends) the instance when that call said so.
  static void Settle(PluginInstance& instance);
  void ReadRobot();
  void ReadWrench();
  void ReadHaptic();
  void ReadDepth();
  void ReleaseDepth();
  void StepController();
  void Hold(const char* reason);

  HostClock clock_;
  LogSink sink_;
  // avt.robot-model/1: the cell's [robot] (null: the cell names none)
  std::unique_ptr<RobotModel> robot_model_;
  std::string robot_named_in_;
  std::vector<std::unique_ptr<PluginInstance>> instances_;  // devices first, the controller last
  std::vector<uint64_t> ratios_;                            // period / base period, per instance
  PluginInstance* robot_ = nullptr;
  PluginInstance* controller_ = nullptr;
  PluginInstance* wrench_sensor_ = nullptr;
  PluginInstance* haptic_ = nullptr;
  std::vector<DepthCamera> depth_;
  avt_haptic_state_t haptic_state_{};
  avt_haptic_limits_t haptic_limits_{};
  bool haptic_valid_ = false;
  bool robot_state_read_ = false, wrench_read_ = false;
  bool forced_hold_ = false;
  const char* forced_hold_reason_ = "forced hold";
  uint64_t haptic_ratio_ = 1, robot_ratio_ = 1, wrench_ratio_ = 1;
  avt_wrench_sample_t wrench_{};
  bool wrench_valid_ = false;
  double base_period_s_ = 0.01;
  uint64_t tick_ = 0;
  uint64_t controller_ratio_ = 1;

  avt_joint_state_t robot_state_{};
  bool robot_state_valid_ = false;
  avt_joint_state_t last_valid_state_{};
  bool have_valid_state_ = false;
  avt_controller_input_t controller_input_{};
  avt_controller_output_t controller_output_{};
  avt_joint_command_t command_{};
  bool holding_ = false;
  bool controller_stepped_ = false;
  const char* hold_reason_ = "";
  bool robot_fault_ = false;
  RtLogFn rt_log_ = nullptr;
  void* rt_log_user_ = nullptr;
  const char* logged_hold_reason_ = nullptr;
};

}  // namespace avt::plugin_host
