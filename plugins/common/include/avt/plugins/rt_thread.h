// The timing pieces the device drivers' threads and their simulators share: the monotonic clock
// in seconds, an absolute sleep on it, and a SCHED_FIFO request for the calling thread.
#pragma once

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>

namespace avt::plugins {

inline double MonotonicNow() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

inline void SleepUntil(double t) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(t);
  ts.tv_nsec = static_cast<long>((t - static_cast<double>(ts.tv_sec)) * 1e9);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// true when granted; priority <= 0 asks for nothing (false)
inline bool RequestFifo(int priority) {
  if (priority <= 0) return false;
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

}  // namespace avt::plugins
