// The haptic loop on its own thread: every period (1 ms) it reads the stylus, runs the
// HapticRenderer (Eq. (10), the wall, passivity), writes the force, and publishes the stylus for
// the control loop (100 Hz) and the render loop (the display's rate). The exchange is lock-free
// (avt::Latest): the control loop writes the tool sample and the supervisor's feedback flag, and
// reads the stylus; nobody waits for anybody.
//
// Simulated runs step the same renderer from the cell's simulated clock instead (app/src/cell_run.cpp);
// this loop is for runs on the wall clock: real devices, the desktop GUI, the benchmark.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "avt/base/latest.h"
#include "avt/haptics/haptic_renderer.h"
#include "avt/haptics/simulated_stylus.h"

namespace avt::haptics {

// The device behind the loop. All calls come from the loop's thread. [haptic-thread]
class HapticDevice {
 public:
  virtual ~HapticDevice() = default;
  // Advances the device (a plugin's update; a real device's servo frame). False: it failed.
  virtual bool Update(double now_s, double period_s) = 0;
  // The stylus in D (m, m/s), its buttons (AVT_HAPTIC_BUTTON_*) and stamp; false: no fresh state.
  virtual bool Read(Eigen::Vector3d* p, Eigen::Vector3d* v, uint32_t* buttons, double* stamp_s) = 0;
  virtual void Write(const Eigen::Vector3d& force) = 0;
};

// A simulated stylus as the loop's device: the SimulatedStylus model, the hand at `hand(t)`
// (nullptr: the hand holds the stylus at the device's origin), `buttons` held.
class SimulatedStylusDevice final : public HapticDevice {
 public:
  using Hand = Eigen::Vector3d (*)(double t);
  explicit SimulatedStylusDevice(Hand hand = nullptr, uint32_t buttons = 1u, const StylusModel& model = {})
      : stylus_(model), hand_(hand), buttons_(buttons) {}
  bool Update(double now_s, double period_s) override {
    stylus_.Step(hand_ ? hand_(now_s) : Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), period_s);
    stamp_ = now_s;
    return true;
  }
  bool Read(Eigen::Vector3d* p, Eigen::Vector3d* v, uint32_t* buttons, double* stamp_s) override {
    *p = stylus_.position();
    *v = stylus_.velocity();
    *buttons = buttons_;
    *stamp_s = stamp_;
    return true;
  }
  void Write(const Eigen::Vector3d& force) override { stylus_.SetForce(force); }

 private:
  SimulatedStylus stylus_;
  Hand hand_;
  uint32_t buttons_;
  double stamp_ = 0.0;
};

// What the loop publishes every period.
struct StylusSample {
  Eigen::Vector3d stylus_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N, D: rendered
  uint32_t buttons = 0;
  bool valid = false;  // false: the device gave no state this period
  bool contact = false;
  double stamp_s = 0.0;
  uint64_t tick = 0;
};

// What the control loop tells the haptic loop.
struct HapticCommand {
  bool feedback = false;  // the supervisor's: Eq. (10) on
  double zoom = 1.0;
};

class HapticLoop {
 public:
  // `renderer` and `device` must outlive the loop. period_s: 0.001 for 1 kHz.
  HapticLoop(HapticRenderer* renderer, HapticDevice* device, double period_s = 0.001);
  ~HapticLoop();

  // Starts the thread. realtime: try SCHED_FIFO (priority 80); whether it was granted is in
  // realtime_granted(). record_periods: keep that many measured periods for statistics.
  void Start(bool realtime = true, size_t record_periods = 0);
  void Stop();
  bool running() const { return running_.load(std::memory_order_acquire); }
  bool realtime_granted() const { return realtime_granted_.load(std::memory_order_acquire); }

  // [control / render threads]
  void SetTool(const ToolSample& tool);
  void SetCommand(const HapticCommand& command) { command_.Write(command); }
  bool Stylus(StylusSample* out) const;

  // After Stop(): the measured periods (s) between successive ticks, in order.
  const std::vector<double>& periods() const { return periods_; }
  uint64_t ticks() const { return ticks_.load(std::memory_order_acquire); }
  uint64_t device_failures() const { return failures_.load(std::memory_order_acquire); }

 private:
  void Run();

  HapticRenderer* renderer_;
  HapticDevice* device_;
  double period_s_;
  std::thread thread_;
  std::atomic<bool> running_{false}, stop_{false}, want_realtime_{false}, realtime_granted_{false};
  std::atomic<uint64_t> ticks_{0}, failures_{0};
  // plain words on the wire (Eigen types are not trivially copyable)
  struct ToolWire {
    double p[3], v[3], a[3], stamp_s;
    bool valid;
  };
  struct StylusWire {
    double stylus_B[3], force[3], stamp_s;
    uint64_t tick;
    uint32_t buttons;
    bool valid, contact;
  };
  Latest<ToolWire> tool_;
  Latest<HapticCommand> command_;
  Latest<StylusWire> stylus_;
  std::vector<double> periods_;  // sized at Start, written by the loop thread only
  size_t record_ = 0;
};

}  // namespace avt::haptics
