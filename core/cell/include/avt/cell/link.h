// The seam between the two sites (docs/ARCHITECTURE.md, "The seam between the two sites"): the
// messages that cross it, the Link interface that carries them, and the in-process link of a
// one-process run (a delay line each way, `[teleop] link_delay`).
//
// The messages are plain, fixed-size values: what a network link serialises, a sequence number and
// the sender's stamp included. A robot site never reads the operator site's objects and the other
// way round; everything one site knows of the other came through a Link.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avt/haptics/haptic_renderer.h"
#include "avt/safety/supervisor.h"

namespace avt::cell {

// operator site -> robot site, every haptic (or base) period
struct OperatorCommand {
  uint64_t sequence = 0;
  double stamp_s = 0.0;                              // s, when the operator site sent it
  // The stylus this period (mapped into B: the tool-position reference) and its deadman, valid when
  // `stylus_read` and `stylus_finite`. The stylus's own health travels with it, for the robot
  // site's watchdog: a command arrives (the link is up) while the stylus may have stopped answering.
  bool stylus_read = false;    // a reading of the stylus was taken this period
  bool stylus_finite = false;  // ... and all of it was finite
  double stylus_stamp_s = 0.0; // s, the stylus's own stamp
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();
  bool deadman = false;
  double speed_factor = 1.0;                         // the velocity reduction (paper Section 3.2), (0, 1]
  // Requests as counters (each press increments): a lost or merged message loses no request, and a
  // repeated one is not taken twice.
  uint32_t aborts = 0;       // the operator's abort (latched by the supervisor until a reset)
  uint32_t resets = 0;       // the operator acknowledges an abort
  uint32_t reregisters = 0;  // register the workpiece again
};

// robot site -> operator site, every base period
struct CellFeedback {
  uint64_t sequence = 0;
  double stamp_s = 0.0;             // s, when the robot site sent it
  haptics::ToolSample tool;         // the tool's position, velocity and acceleration (Eq. (10))
  safety::State state = safety::State::kFar;  // the state indicator
  bool feedback = false;            // Eq. (10) is on: the operator drives the robot
  double d = 0.0;                   // m, {d, n}'s distance
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N, B: the compensated contact force (0 without F/T)
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();  // the workpiece where vision has it
  uint64_t workpiece_version = 0;   // increments when X_BW changes (a registration)
  int joints = 0;                   // the robot's measured joints (the station renders the arm)
  std::array<double, 7> q{};        // rad, the first `joints`
  char reason[96] = {};             // why the supervisor stopped or holds the robot ("" when it does not)
};

// What carries the seam's messages. An implementation decides delay, loss and order; Receive
// returns the newest message that has arrived since the last call (false: none).
class Link {
 public:
  virtual ~Link() = default;
  virtual void SendCommand(double now_s, const OperatorCommand& command) = 0;
  virtual bool ReceiveCommand(double now_s, OperatorCommand* command) = 0;
  virtual void SendFeedback(double now_s, const CellFeedback& feedback) = 0;
  virtual bool ReceiveFeedback(double now_s, CellFeedback* feedback) = 0;
};

// A fixed delay, fixed capacity: no allocation once constructed. The oldest item is overwritten
// when more than the capacity are in flight.
template <typename T>
class DelayLine {
 public:
  DelayLine(double delay_s, double period_s)
      : delay_s_(delay_s), items_(static_cast<size_t>(std::ceil(delay_s / period_s)) + 4) {}
  void Push(double t, const T& value) {
    items_[head_ % items_.size()] = {t, value};
    ++head_;
    if (head_ - tail_ > items_.size()) tail_ = head_ - items_.size();
  }
  // The newest item sent at least delay_s before now; false when none arrived since the last call.
  bool Receive(double now, T* out) {
    bool got = false;
    while (tail_ < head_ && items_[tail_ % items_.size()].t + delay_s_ <= now + 1e-9) {
      *out = items_[tail_ % items_.size()].value;
      ++tail_;
      got = true;
    }
    return got;
  }

 private:
  struct Item {
    double t = 0.0;
    T value{};
  };
  double delay_s_;
  std::vector<Item> items_;
  size_t head_ = 0, tail_ = 0;
};

// The one-process link: `delay_s` each way, no loss. `period_s`: the fastest sender's period
// (sizes the lines).
class InProcessLink final : public Link {
 public:
  InProcessLink(double delay_s, double period_s) : to_robot_(delay_s, period_s), to_operator_(delay_s, period_s) {}
  void SendCommand(double now_s, const OperatorCommand& command) override { to_robot_.Push(now_s, command); }
  bool ReceiveCommand(double now_s, OperatorCommand* command) override { return to_robot_.Receive(now_s, command); }
  void SendFeedback(double now_s, const CellFeedback& feedback) override { to_operator_.Push(now_s, feedback); }
  bool ReceiveFeedback(double now_s, CellFeedback* feedback) override { return to_operator_.Receive(now_s, feedback); }

 private:
  DelayLine<OperatorCommand> to_robot_;
  DelayLine<CellFeedback> to_operator_;
};

}  // namespace avt::cell
