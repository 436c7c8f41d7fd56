// Watchdogs on the cell's data streams: robot state, F/T, vision, haptic device, operator link.
//
// A stream is healthy while fresh samples keep arriving: each sample carries the stamp its source
// gave it (the source's clock, or the host's when the source has none) and whether all of its
// values are finite. The watchdog fires
//   - kLate:      no sample at all for longer than the timeout,
//   - kStale:     samples arrive but their stamp does not advance (a frozen source repeating itself)
//                 for longer than the timeout, or the newest stamp is older than max_age,
//   - kNotFinite: the newest sample has a NaN or an infinity,
//   - kNeverSeen: nothing has arrived since the watchdog was armed and the timeout has passed,
//   - kDeviceFault: the newest sample is the device's own fault report (a robot controller that
//                 stopped talking to its driver, a sensor with an error status): the data may be
//                 finite and fresh, the device says it is not to be trusted.
// The timeout defaults to 1.5 stream periods: checked every base period of the cell (the
// shortest plugin period), a fault fires within two periods of its stream. Sample() and Check()
// allocate nothing and take no lock (they run on the loop that owns the stream).
#pragma once

#include <cstdint>

namespace avt::safety {

enum class StreamFault : uint8_t { kNone = 0, kLate, kStale, kNotFinite, kNeverSeen, kDeviceFault };
const char* StreamFaultText(StreamFault fault);

class StreamWatchdog {
 public:
  // period_s: the stream's nominal period; timeout_s: how long without a fresh sample (<= 0:
  // 1.5 periods); max_age_s: how old the newest stamp may be (<= 0: no age check, for sources
  // whose clock is not the host's).
  void Configure(double period_s, double timeout_s = 0.0, double max_age_s = 0.0);
  // Starts watching at `now_s`; until the first sample the stream counts as not yet seen.
  void Arm(double now_s);
  void Disarm() { armed_ = false; }
  // The stream is not late before its first sample, only after it: for a stream whose absence
  // cannot move the robot (the operator's commands carry the deadman: none, no engagement) and
  // that only starts once the other site is up (a network link).
  void SetFromFirstSample(bool on) { from_first_sample_ = on; }
  bool armed() const { return armed_; }

  // One sample arrived at host time now_s, stamped stamp_s by its source; device_fault: the
  // source flagged it as a fault.
  void Sample(double now_s, double stamp_s, bool finite, bool device_fault = false);

  StreamFault Check(double now_s) const;

  double period_s() const { return period_s_; }
  double timeout_s() const { return timeout_s_; }
  double last_fresh_s() const { return last_fresh_s_; }

 private:
  double period_s_ = 0.01;
  double timeout_s_ = 0.015;
  double max_age_s_ = 0.0;
  bool armed_ = false;
  bool seen_ = false;
  bool from_first_sample_ = false;
  bool finite_ = true;
  bool device_fault_ = false;
  bool repeating_ = false;  // the last samples did not advance the stamp
  double armed_at_s_ = 0.0;
  double last_stamp_s_ = 0.0;
  double last_fresh_s_ = 0.0;  // host time of the last sample with a new stamp
};

}  // namespace avt::safety
