#include "avt/safety/watchdog.h"

namespace avt::safety {

const char* StreamFaultText(StreamFault fault) {
  switch (fault) {
    case StreamFault::kNone: return "ok";
    case StreamFault::kLate: return "late (no sample within the timeout)";
    case StreamFault::kStale: return "stale (the stamp stopped advancing or is too old)";
    case StreamFault::kNotFinite: return "not finite (NaN or infinity)";
    case StreamFault::kNeverSeen: return "never seen (no sample since the start)";
    case StreamFault::kDeviceFault: return "the device reports a fault";
  }
  return "unknown";
}

void StreamWatchdog::Configure(double period_s, double timeout_s, double max_age_s) {
  period_s_ = period_s;
  timeout_s_ = timeout_s > 0.0 ? timeout_s : 1.5 * period_s;
  max_age_s_ = max_age_s;
}

void StreamWatchdog::Arm(double now_s) {
  armed_ = true;
  seen_ = false;
  finite_ = true;
  device_fault_ = false;
  repeating_ = false;
  armed_at_s_ = now_s;
  last_fresh_s_ = now_s;
}

void StreamWatchdog::Sample(double now_s, double stamp_s, bool finite, bool device_fault) {
  if (!armed_) return;
  finite_ = finite && stamp_s == stamp_s;
  device_fault_ = device_fault;
  if (!seen_ || stamp_s > last_stamp_s_) {
    seen_ = true;
    repeating_ = false;
    last_stamp_s_ = stamp_s;
    last_fresh_s_ = now_s;
  } else {
    repeating_ = true;
  }
}

StreamFault StreamWatchdog::Check(double now_s) const {
  if (!armed_) return StreamFault::kNone;
  // a small tolerance so that "exactly 1.5 periods" in simulated time does not flip on round-off
  const double tolerance = 1e-9;
  if (!seen_) {
    if (from_first_sample_) return StreamFault::kNone;
    return now_s - armed_at_s_ > timeout_s_ + tolerance ? StreamFault::kNeverSeen : StreamFault::kNone;
  }
  if (device_fault_) return StreamFault::kDeviceFault;
  if (!finite_) return StreamFault::kNotFinite;
  if (now_s - last_fresh_s_ > timeout_s_ + tolerance) return repeating_ ? StreamFault::kStale : StreamFault::kLate;
  if (max_age_s_ > 0.0 && now_s - last_stamp_s_ > max_age_s_ + tolerance) return StreamFault::kStale;
  return StreamFault::kNone;
}

}  // namespace avt::safety
