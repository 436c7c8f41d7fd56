// The safety supervisor: one state machine over the paper's states (Section 3.2) and the
// watchdogs of every stream. It decides, every base period of the cell, whether the operator
// drives the robot, what reference the controller gets, and how the robot stops.
//
//   kFar       blue    the stylus is not close enough to the end-effector to engage
//   kNear      green   close enough (within engage_distance): pressing the deadman engages
//   kEngaged   darker  the deadman is held and the robot follows the stylus
//   kCollision red     the compensated F/T force went above the threshold: the robot stops
//   kRetreat   orange  after a collision, the operator moves the tool away; motion towards the
//                      collision is removed from the reference
//   kStopped   purple  a watchdog fired, the operator aborted, or vision stopped the robot (an
//                      intrusion, a workpiece being re-registered) — our addition: the paper has no
//                      colour for it; the robot stops and stays stopped until the cause is gone
//                      and the deadman has been released
//
// Choices where the paper is silent (stated in docs/SAFETY.md):
// - Engaging needs the deadman pressed while the stylus is near; a deadman already held when the
//   stylus arrives, or held through a collision or a fault, must be released and pressed again.
// - Retreat-only: the reference is clipped to the half-space behind the plane through the
//   tool's position at the collision, normal to the force direction; motion along the plane is
//   allowed (the paper forbids only motion "forward into the direction in which the collision was
//   met"). Red turns orange once the stylus commands at least retreat_epsilon of motion away.
// - Once the force is back under the release threshold (hysteresis: release_ratio x the threshold;
//   the paper says "under the threshold value", but a tool stopped pressing just under it would
//   flicker red/green and stay pressing) the state is blue or green, never engaged.
//
// Step() allocates nothing and takes no lock.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "avt/safety/watchdog.h"

namespace avt::safety {

enum class State : uint8_t { kFar = 0, kNear, kEngaged, kCollision, kRetreat, kStopped };
inline constexpr int kNumStates = 6;
const char* StateName(State state);  // "far", "near", "engaged", "collision", "retreat", "stopped"

struct Rgb {
  uint8_t r, g, b;
  bool operator==(const Rgb&) const = default;
};
// The state indicator's colour (sRGB, 8 bits per channel), one per state.
Rgb StateColor(State state);

enum class Stream : uint8_t { kRobotState = 0, kWrench, kVision, kHaptic, kOperatorLink };
inline constexpr int kNumStreams = 5;
const char* StreamName(Stream stream);  // "robot_state", "wrench", "vision", "haptic", "operator_link"

// How the robot is brought to rest.
enum class StopKind : uint8_t {
  kNone = 0,     // the controller follows the reference
  kControlled,   // the controller decelerates to rest at the joint acceleration limits
  kHold,         // the host commands the last measured position, bypassing the controller
};

struct SupervisorParams {
  double engage_distance = 0.02;   // m: stylus (mapped into B) to tool, to engage
  double force_threshold = 20.0;   // N: compensated F/T force magnitude that means a collision
  double retreat_epsilon = 0.001;  // m: how far away the stylus must command to start retreating
  double release_ratio = 0.5;      // the collision ends below release_ratio x force_threshold
};

struct SupervisorInput {
  double time_s = 0.0;
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();  // m, B: the operator's reference, mapped
  bool deadman = false;
  // false: the deadman's state is not known (no command has come yet): `deadman` is false, but it
  // does not count as the release that engaging needs first (a robot site that starts, or
  // restarts, while the operator holds the deadman must not engage on it)
  bool deadman_known = true;
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();    // m, B: measured
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N, B: compensated force of the surroundings on the tool
  bool force_valid = false;  // false: no F/T sensor in the cell, or no compensated reading yet
  // Vision's stop (static text, null when none): an intrusion in the workspace when the cell config
  // asks for the stop, or a workpiece not (yet, or no longer) registered. kStopped with a
  // controlled stop while it lasts; the deadman must be released before engaging again.
  const char* vision_stop = nullptr;
  // The host ends the run (a signal, the window closed; static text, null when none): kStopped
  // with a controlled stop, before any other cause but an abort.
  const char* external_stop = nullptr;
};

struct SupervisorOutput {
  State state = State::kFar;
  StopKind stop = StopKind::kControlled;
  bool engaged = false;                              // the controller's engaged flag
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero();   // m, B: the reference for the controller
  bool feedback = false;           // Eq. (10) is rendered: the operator drives the robot
  Stream fault_stream = Stream::kRobotState;  // valid when fault != kNone
  StreamFault fault = StreamFault::kNone;
  const char* reason = "";         // why the robot is stopped (static text), "" when it is not
};

class Supervisor {
 public:
  explicit Supervisor(const SupervisorParams& params = {});

  // Watch `stream` (period and optional timeout/age as StreamWatchdog::Configure). Streams that are
  // not watched never fire. [main-thread, before Start]
  // `from_first_sample`: StreamWatchdog::SetFromFirstSample.
  void Watch(Stream stream, double period_s, double timeout_s = 0.0, double max_age_s = 0.0,
             bool from_first_sample = false);
  // Arms every watched stream at `now_s` and starts in kFar.
  void Start(double now_s);

  // A sample of `stream` arrived (see StreamWatchdog::Sample).
  void Feed(Stream stream, double now_s, double stamp_s, bool finite, bool device_fault = false) {
    watchdogs_[static_cast<int>(stream)].Sample(now_s, stamp_s, finite, device_fault);
  }
  // The operator's abort: latched until Reset(). Always stops the robot by a host hold.
  void Abort() { aborted_ = true; }
  // Clears an abort (the operator acknowledges); the deadman must be released before engaging.
  void Reset() { aborted_ = false; rearm_ = true; }

  const SupervisorOutput& Step(const SupervisorInput& in);

  const SupervisorOutput& output() const { return out_; }
  State state() const { return out_.state; }
  bool aborted() const { return aborted_; }
  // Where and which way the last collision was met (B): the tool position and the unit force.
  const Eigen::Vector3d& collision_point() const { return collision_point_; }
  const Eigen::Vector3d& collision_direction() const { return collision_direction_; }
  const StreamWatchdog& watchdog(Stream stream) const { return watchdogs_[static_cast<int>(stream)]; }
  const SupervisorParams& params() const { return params_; }
  // Number of state changes so far and the time of the last one.
  uint64_t transitions() const { return transitions_; }
  double last_transition_s() const { return last_transition_s_; }

 private:
  void Enter(State state, double now_s);
  State Idle(const SupervisorInput& in) const;  // kFar or kNear for the stylus where it is

  SupervisorParams params_;
  std::array<StreamWatchdog, kNumStreams> watchdogs_{};
  SupervisorOutput out_;
  bool aborted_ = false;
  bool rearm_ = true;            // the deadman must be seen released before engaging
  Eigen::Vector3d collision_point_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d collision_direction_ = Eigen::Vector3d::UnitZ();
  uint64_t transitions_ = 0;
  double last_transition_s_ = 0.0;
};

}  // namespace avt::safety
