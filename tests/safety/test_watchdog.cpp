#include <cmath>
#include <initializer_list>
#include <limits>

#include <doctest/doctest.h>

#include "avt/safety/watchdog.h"

using avt::safety::StreamFault;
using avt::safety::StreamWatchdog;

namespace {

// Feeds a stream of period T checked every `check` seconds; the stream stops (or freezes, or
// turns NaN) at t_fault. Returns how long after the last good sample the watchdog fired.
double FiresAfter(double T, double check, StreamFault kind, StreamFault* seen) {
  StreamWatchdog w;
  w.Configure(T);
  w.Arm(0.0);
  const double t_fault = 1.0;
  double last_good = 0.0;
  const long ratio = std::lround(T / check);
  for (long k = 0; k < 100000; ++k) {
    const double t = static_cast<double>(k) * check;
    if (k % ratio == 0) {
      if (t < t_fault) {
        w.Sample(t, t, true);
        last_good = t;
      } else if (kind == StreamFault::kStale) {
        w.Sample(t, last_good, true);  // the same stamp over and over
      } else if (kind == StreamFault::kNotFinite) {
        w.Sample(t, t, false);
      }
    }
    const StreamFault f = w.Check(t);
    if (t < t_fault) REQUIRE(f == StreamFault::kNone);
    if (f != StreamFault::kNone) {
      *seen = f;
      return t - last_good;
    }
  }
  return INFINITY;
}

}  // namespace

TEST_CASE("each watchdog fault fires within two periods of its stream") {
  struct Case { double period, check; };
  // the cell's streams: haptic 1 kHz checked at 1 kHz, robot 500 Hz, F/T and vision 100 Hz
  for (const Case c : {Case{0.001, 0.001}, Case{0.002, 0.001}, Case{0.01, 0.001}, Case{0.01, 0.002}}) {
    for (const StreamFault kind : {StreamFault::kLate, StreamFault::kStale, StreamFault::kNotFinite}) {
      StreamFault seen = StreamFault::kNone;
      const double after = FiresAfter(c.period, c.check, kind, &seen);
      CAPTURE(c.period);
      CAPTURE(static_cast<int>(kind));
      CHECK(seen == kind);
      CHECK(after <= 2.0 * c.period + 1e-9);
      if (kind != StreamFault::kNotFinite) CHECK(after > c.period);  // not before a sample is even due
    }
  }
}

TEST_CASE("a watchdog that never sees its stream fires; a disarmed one never does") {
  StreamWatchdog w;
  w.Configure(0.01);
  w.Arm(5.0);
  CHECK(w.Check(5.01) == StreamFault::kNone);
  CHECK(w.Check(5.016) == StreamFault::kNeverSeen);
  w.Disarm();
  CHECK(w.Check(100.0) == StreamFault::kNone);
}

TEST_CASE("a stream that recovers clears its fault; an old stamp is stale") {
  StreamWatchdog w;
  w.Configure(0.01, 0.0, 0.05);
  w.Arm(0.0);
  w.Sample(0.0, 0.0, false);
  CHECK(w.Check(0.0) == StreamFault::kNotFinite);
  w.Sample(0.01, 0.01, true);
  CHECK(w.Check(0.01) == StreamFault::kNone);
  // samples keep arriving but they were taken 60 ms ago: older than max_age
  w.Sample(0.08, 0.02, true);
  CHECK(w.Check(0.08) == StreamFault::kStale);
  w.Sample(0.09, std::numeric_limits<double>::quiet_NaN(), true);
  CHECK(w.Check(0.09) == StreamFault::kNotFinite);
}

TEST_CASE("a watchdog from the first sample: silent before it, late after it as any other") {
  // a network link's commands start when the other site is up: before the first one nothing can
  // engage (the deadman travels in them), after it a gap is a lost link
  StreamWatchdog w;
  w.Configure(0.001, 0.05);
  w.SetFromFirstSample(true);
  w.Arm(0.0);
  CHECK(w.Check(10.0) == StreamFault::kNone);
  w.Sample(10.0, 10.0, true);
  CHECK(w.Check(10.04) == StreamFault::kNone);
  CHECK(w.Check(10.06) == StreamFault::kLate);
  w.Sample(10.07, 10.07, false);
  CHECK(w.Check(10.07) == StreamFault::kNotFinite);
}
