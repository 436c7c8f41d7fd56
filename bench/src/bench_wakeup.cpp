// avteleop-bench wakeup [SECONDS]: how late this machine wakes a real-time thread. One SCHED_FIFO
// 99 thread per hardware thread sleeps to an absolute 1 ms deadline, again and again; the figure
// is how long after the deadline it runs (what cyclictest measures). A PC for RSI at 4 ms needs a
// worst case well under a cycle; the RSI plugin's silence_cycles and the cell's watchdog_periods
// must cover it (docs/DEPLOYMENT.md).
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <thread>
#include <vector>

#include "bench.h"

namespace avt::bench {
namespace {

double Now() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Wakeups {
  std::vector<double> late_s;      // one per wake-up
  std::vector<double> stall_at_s;  // when a wake-up was over 5 ms late
  bool fifo = false;
};

void Sleeper(double seconds, Wakeups* out) {
  sched_param p{};
  p.sched_priority = 99;
  out->fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  out->late_s.reserve(static_cast<size_t>(seconds * 1000.0) + 16);
  const double start = Now();
  double next = start;
  while (next - start < seconds) {
    next += 0.001;
    timespec ts;
    ts.tv_sec = static_cast<time_t>(next);
    ts.tv_nsec = static_cast<long>((next - static_cast<double>(ts.tv_sec)) * 1e9);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
    const double now = Now();
    const double late = now - next;
    out->late_s.push_back(late);
    if (late > 0.005) out->stall_at_s.push_back(next - start);
    if (now > next + 0.001) next = now;  // a stall: go on from now, not with a burst of catch-ups
  }
}

}  // namespace

int BenchWakeup(double seconds) {
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<Wakeups> results(threads);
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < threads; ++i) pool.emplace_back(Sleeper, seconds, &results[i]);
  for (auto& t : pool) t.join();
  std::printf("wakeup: %u SCHED_FIFO 99 thread(s) sleeping to a 1 ms absolute deadline for %.0f s\n", threads, seconds);
  for (unsigned i = 0; i < threads; ++i) {
    auto& r = results[i];
    std::sort(r.late_s.begin(), r.late_s.end());
    const size_t n = r.late_s.size();
    if (n == 0) continue;
    const auto over = [&](double limit) {
      return static_cast<size_t>(r.late_s.end() - std::upper_bound(r.late_s.begin(), r.late_s.end(), limit));
    };
    std::printf("thread %u (%s): %zu wake-ups, late p50 %.0f us  p99 %.0f us  p99.99 %.2f ms  max %.2f ms; "
                "over 1 ms %zu, over 5 ms %zu\n",
                i, r.fifo ? "SCHED_FIFO granted" : "SCHED_FIFO refused", n, r.late_s[n / 2] * 1e6,
                r.late_s[n * 99 / 100] * 1e6, r.late_s[std::min(n - 1, n * 9999 / 10000)] * 1e3, r.late_s.back() * 1e3,
                over(0.001), over(0.005));
    if (!r.stall_at_s.empty()) {
      std::printf("  over 5 ms at (s):");
      for (size_t k = 0; k < r.stall_at_s.size() && k < 20; ++k) std::printf(" %.2f", r.stall_at_s[k]);
      std::printf("%s\n", r.stall_at_s.size() > 20 ? " ..." : "");
    }
  }
  return 0;
}

}  // namespace avt::bench
