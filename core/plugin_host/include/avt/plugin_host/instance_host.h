// The host services one plugin instance sees: its avt_host_t and the extensions behind it.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <set>
#include <string>
#include <thread>

#include "avt/abi.h"
#include "avt/config/document.h"

namespace avt::plugin_host {

// Where the host's log goes. Called on the main thread only (real-time messages are queued and
// handed over by DrainLog).
using LogSink = std::function<void(avt_log_severity_t severity, const std::string& source,
                                   const std::string& message)>;

// Prints "[avteleop] <source>: <message>" to stderr (warnings and errors) or stdout.
void StderrLogSink(avt_log_severity_t severity, const std::string& source, const std::string& message);

// Where messages go from a real-time loop (the cell pipeline's journal): copies `prefix` + `text`
// into a fixed-size queue; called with no allocation, no formatting, no I/O. `source`: the
// instance's name (or "cell").
using RtLogFn = void (*)(void* user, avt_log_severity_t severity, const char* source, const char* prefix,
                         const char* text);

// The time base shared by all instances of a cell.
class HostClock {
 public:
  HostClock();
  // Simulated: now() is what the runtime last set. Otherwise wall time since construction.
  void SetSimulated(bool simulated) { simulated_ = simulated; }
  bool simulated() const { return simulated_; }
  // Simulated time stepped at the wall clock's pace (--realtime, the GUI): now() is still the
  // tick count, but plugins are told the time is not simulated (avt.clock/1's is_simulated), so
  // that a simulated device may work on its own thread as a real one does. [main-thread, before
  // activation]
  void SetPaced(bool paced) { paced_ = paced; }
  bool paced() const { return paced_; }
  void Set(double time_s) { simulated_time_s_.store(time_s, std::memory_order_relaxed); }
  double now_s() const;

 private:
  bool simulated_ = true;
  bool paced_ = false;
  std::atomic<double> simulated_time_s_{0.0};
  double wall_start_s_ = 0.0;
};

// Marks the calling thread as the real-time thread while alive.
class RealTimeScope {
 public:
  RealTimeScope();
  ~RealTimeScope();
  static bool active();
};

// The simulated cell's truth behind avt.sim-scene/1 (the host's simulation implements it). Called
// on the real-time thread: implementations allocate nothing and take no locks.
class SimScene {
 public:
  virtual ~SimScene() = default;
  virtual bool WorkpiecePose(avt_pose_t* X_BW) const = 0;
  virtual uint32_t ObjectCount() const = 0;
  virtual bool Object(uint32_t index, avt_sim_object_t* object) const = 0;  // at the host's time
};

class InstanceHost {
 public:
  // `params` may be empty. `source` names the instance in logs ("robot (org.x.robot)").
  InstanceHost(std::string source, config::OpaqueTable params, const HostClock* clock, LogSink sink);
  InstanceHost(const InstanceHost&) = delete;
  InstanceHost& operator=(const InstanceHost&) = delete;

  const avt_host_t* host() const { return &host_; }
  const std::string& source() const { return source_; }

  // After the plugin's init: throws avt::ConfigError (file, line, key) for a parameter the plugin
  // rejected or (unless rejections_only) never read.
  void CheckParams(const std::string& plugin_id, bool rejections_only = false) const;

  // Hands real-time log messages to the sink. [main-thread]
  void DrainLog();
  // From now on DrainLog hands the messages to `fn` (no allocation) instead of the sink. [main-thread]
  void SetRtLog(RtLogFn fn, void* user) {
    rt_log_ = fn;
    rt_log_user_ = user;
  }
  // Where avt.cell-state/1 reads the robot state: the host's latest valid state, and whether there
  // is one (pointers that outlive this instance; null: the extension reports not ready).
  void SetCellState(const avt_joint_state_t* robot_state, const bool* robot_state_valid) {
    cell_robot_state_ = robot_state;
    cell_robot_state_valid_ = robot_state_valid;
  }
  // The workpiece avt.cell-state/1 reports (pose in B, mesh file).
  void SetWorkpiece(const avt_pose_t& X_BW, std::string mesh) {
    workpiece_pose_ = X_BW;
    workpiece_mesh_ = std::move(mesh);
  }

  // Where avt.sim-operator/1 gets the simulated hand: fn(user, hand) at the host's time; null
  // (the default): the extension reports not ready.
  using SimHandFn = avt_status_t (*)(void* user, avt_sim_hand_t* hand);
  void SetSimOperator(SimHandFn fn, void* user) {
    sim_hand_fn_ = fn;
    sim_hand_user_ = user;
  }

  // Where avt.sim-scene/1 gets the simulated cell's truth; null (the default): the extension is
  // not offered (a cell without a simulation behind it).
  void SetSimScene(const SimScene* scene) { sim_scene_ = scene; }

  // The cell's robot behind avt.robot-model/1 (its strings and the struct outlive this instance)
  // and where it was named ("[robot] in cell.toml:6"); null (the default): not offered.
  void SetRobotModel(const avt_robot_model_t* model, std::string named_in) {
    robot_model_ = model;
    robot_model_named_in_ = std::move(named_in);
  }

  // Logs on behalf of the host itself, as this instance's source.
  void Log(avt_log_severity_t severity, const std::string& message) const;
  // The same, through the real-time hook when one is set (no allocation), else the sink.
  void LogText(avt_log_severity_t severity, const char* message) const;

 private:
  static const void* GetExtension(const avt_host_t* host, const char* id);
  static InstanceHost* Self(const avt_host_t* host);
  const toml::node* Param(const char* key);

  // the C callbacks
  static void LogCallback(const avt_host_t* host, avt_log_severity_t severity, const char* message);
  static double NowCallback(const avt_host_t* host);
  static bool IsSimulatedCallback(const avt_host_t* host);
  static bool GetNumber(const avt_host_t* host, const char* key, double* value);
  static bool GetInteger(const avt_host_t* host, const char* key, int64_t* value);
  static bool GetBool(const avt_host_t* host, const char* key, bool* value);
  static int64_t GetString(const avt_host_t* host, const char* key, char* buffer, size_t capacity);
  static int64_t GetPath(const avt_host_t* host, const char* key, char* buffer, size_t capacity);
  static int64_t GetNumbers(const avt_host_t* host, const char* key, double* values, size_t capacity);
  static void Reject(const avt_host_t* host, const char* key, const char* reason);
  static bool IsMainThread(const avt_host_t* host);
  static avt_status_t RobotStateCallback(const avt_host_t* host, avt_joint_state_t* state);
  static int64_t WorkpieceCallback(const avt_host_t* host, avt_pose_t* X_BW, char* mesh_path, size_t capacity);
  static bool IsRtThread(const avt_host_t* host);
  static avt_status_t RobotModelCallback(const avt_host_t* host, avt_robot_model_t* model);
  static bool DeclareChainCallback(const avt_host_t* host, const avt_robot_model_t* chain);
  static avt_status_t SimHandCallback(const avt_host_t* host, avt_sim_hand_t* hand);
  static avt_status_t SimWorkpieceCallback(const avt_host_t* host, avt_pose_t* X_BW);
  static uint32_t SimObjectCountCallback(const avt_host_t* host);
  static avt_status_t SimObjectCallback(const avt_host_t* host, uint32_t index, avt_sim_object_t* object);

  struct RtMessage {
    avt_log_severity_t severity;
    std::array<char, 256> text;
  };
  static constexpr size_t kRtQueue = 64;

  SimHandFn sim_hand_fn_ = nullptr;
  const SimScene* sim_scene_ = nullptr;
  const avt_robot_model_t* robot_model_ = nullptr;
  std::string robot_model_named_in_;
  void* sim_hand_user_ = nullptr;
  avt_host_t host_{};
  std::string source_;
  config::OpaqueTable params_;
  std::set<std::string> read_params_;
  std::string rejected_key_, rejected_reason_;
  void WrongType(const char* key, const std::string& expected, const std::string& found);
  const HostClock* clock_;
  const avt_joint_state_t* cell_robot_state_ = nullptr;
  const bool* cell_robot_state_valid_ = nullptr;
  avt_pose_t workpiece_pose_{};
  std::string workpiece_mesh_;
  LogSink sink_;
  RtLogFn rt_log_ = nullptr;
  void* rt_log_user_ = nullptr;
  std::thread::id main_thread_;
  // single producer (the instance's real-time thread), single consumer (the main thread)
  std::array<RtMessage, kRtQueue> rt_queue_{};
  std::atomic<size_t> rt_head_{0}, rt_tail_{0};
  std::atomic<size_t> rt_dropped_{0};
};

}  // namespace avt::plugin_host
