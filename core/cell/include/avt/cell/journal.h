// Everything a period reports, handed off the real-time path: the period records (the CSV log),
// the supervisor's state changes, the host's and the plugins' messages. The loop pushes fixed-size
// items into lock-free rings (no allocation, no formatting, no I/O, no lock); Drain() formats and
// writes them — on a writer thread of its own on the wall clock (Start()), or called by the loop's
// owner between periods in simulated time (deterministic, and nothing is real-time there).
//
// A full ring drops the item and counts it (the loop never waits); the counts are printed at the
// end. A write error on the log stops the log, loudly, and the run's summary says so; it never
// touches the robot's path.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>

#include "avt/abi/ext/log.h"
#include "avt/base/spsc_ring.h"
#include "avt/cell/period_record.h"
#include "avt/safety/supervisor.h"

namespace avt::cell {

struct JournalEvent {
  enum class Kind : uint8_t { kMessage, kTransition };
  Kind kind = Kind::kMessage;
  avt_log_severity_t severity = AVT_LOG_INFO;
  double t = 0.0;
  safety::State from = safety::State::kFar, to = safety::State::kFar;
  char source[48] = {};
  char text[208] = {};  // a message, or the transition's reason
};

// Where the journal's writer hands every item besides the CSV log and the terminal: the run's
// recording (avt::record::SessionRecorder). Called on the writer's thread (or the loop's owner's,
// in simulated time), never on the loop.
class JournalSink {
 public:
  virtual ~JournalSink() = default;
  virtual void OnRecord(const PeriodRecord& record) = 0;
  virtual void OnEvent(const JournalEvent& event) = 0;
  virtual void OnDrained() = 0;  // after each Drain: time to close a chunk that is due
};

class Journal {
 public:
  static constexpr size_t kRecords = 1024, kEvents = 512;
  static constexpr double kFlushPeriodS = 0.05;  // Drain flushes the log this often (wall time): rows on disk within 0.1 s

  Journal();
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // The log file (none: records are counted, not written). False with log().error() when it cannot
  // be created. [before the loop]
  bool OpenLog(const std::filesystem::path& file, int joints);
  // A sink that gets every record and event too, in the order added (not owned; it outlives
  // Finish): the recording, the treatment map. At most kSinks. [before the loop]
  static constexpr size_t kSinks = 4;
  void AddSink(JournalSink* sink);
  // Starts the writer thread (the wall clock). [before the loop]
  void Start();
  // Stops the writer thread after a last Drain, closes the log (with `SetLastLine`'s line last).
  // [after the loop]
  void Finish();
  // A last line for the log, a '#' comment saying why the run ended early. [after the loop]
  void SetLastLine(std::string line) { last_line_ = std::move(line); }

  // [the loop] allocation-free
  PeriodRecord* ClaimRecord() { return records_.Claim(); }
  void CommitRecord() { records_.Commit(); }
  void Transition(double t, safety::State from, safety::State to, const char* reason);
  // `prefix` and `text` are joined (either may be null); the source is copied.
  void Message(double t, avt_log_severity_t severity, const char* source, const char* prefix, const char* text);
  // The plugin host's real-time log hook (plugin_host::RtLogFn), with `user` this journal.
  static void RtLog(void* user, avt_log_severity_t severity, const char* source, const char* prefix, const char* text);
  void SetClock(const double* now_s) { now_s_ = now_s; }

  // [the writer] formats and writes what has arrived; false once the log has failed.
  bool Drain();

  const CsvLog& log() const { return log_; }
  uint64_t dropped_records() const { return records_.dropped(); }
  uint64_t dropped_events() const { return events_.dropped(); }

 private:
  void Print(const JournalEvent& e);
  SpscRing<PeriodRecord> records_;
  SpscRing<JournalEvent> events_;
  CsvLog log_;
  bool has_log_ = false;
  std::array<JournalSink*, kSinks> sinks_{};
  size_t num_sinks_ = 0;
  bool reported_failure_ = false;
  std::string last_line_;
  const double* now_s_ = nullptr;
  std::chrono::steady_clock::time_point last_flush_{};
  std::atomic<bool> quit_{false};
  std::thread writer_;
};

}  // namespace avt::cell
