#include "avt/cell/journal.h"

#include <stdexcept>

#include <chrono>
#include <cstring>

namespace avt::cell {

namespace {

void Copy(char* out, size_t size, const char* a, const char* b = nullptr) {
  size_t n = 0;
  for (const char* part : {a, b}) {
    for (const char* c = part ? part : ""; *c && n + 1 < size; ++c) out[n++] = *c;
  }
  out[n] = '\0';
}

}  // namespace

Journal::Journal() : records_(kRecords), events_(kEvents) {}

void Journal::AddSink(JournalSink* sink) {
  if (sink == nullptr) return;
  if (num_sinks_ == kSinks) throw std::logic_error("Journal::AddSink: more than kSinks sinks");
  sinks_[num_sinks_++] = sink;
}

Journal::~Journal() { Finish(); }

bool Journal::OpenLog(const std::filesystem::path& file, int joints) {
  has_log_ = true;
  return log_.Open(file, joints);
}

void Journal::Start() {
  if (writer_.joinable()) return;
  quit_.store(false);
  writer_ = std::thread([this] {
    while (!quit_.load(std::memory_order_acquire)) {
      Drain();
      std::this_thread::sleep_for(std::chrono::duration<double>(kFlushPeriodS));
    }
  });
}

void Journal::Finish() {
  if (writer_.joinable()) {
    quit_.store(true, std::memory_order_release);
    writer_.join();
  }
  Drain();
  if (records_.dropped() || events_.dropped()) {
    std::fprintf(stderr, "[avteleop] journal: %llu log rows and %llu messages dropped (the writer fell behind)\n",
                 static_cast<unsigned long long>(records_.dropped()), static_cast<unsigned long long>(events_.dropped()));
  }
  if (log_.is_open() && !last_line_.empty()) log_.WriteLine(last_line_);
  if (log_.is_open()) log_.Close();
  if (log_.failed() && !reported_failure_) {
    std::fprintf(stderr, "[avteleop] error: the log stopped: %s\n", log_.error().c_str());
    reported_failure_ = true;
  }
}

void Journal::Transition(double t, safety::State from, safety::State to, const char* reason) {
  JournalEvent* e = events_.Claim();
  if (!e) return;
  e->kind = JournalEvent::Kind::kTransition;
  e->t = t;
  e->from = from;
  e->to = to;
  e->source[0] = '\0';
  Copy(e->text, sizeof e->text, reason);
  events_.Commit();
}

void Journal::Message(double t, avt_log_severity_t severity, const char* source, const char* prefix, const char* text) {
  JournalEvent* e = events_.Claim();
  if (!e) return;
  e->kind = JournalEvent::Kind::kMessage;
  e->severity = severity;
  e->t = t;
  Copy(e->source, sizeof e->source, source);
  Copy(e->text, sizeof e->text, prefix, text);
  events_.Commit();
}

void Journal::RtLog(void* user, avt_log_severity_t severity, const char* source, const char* prefix, const char* text) {
  auto* self = static_cast<Journal*>(user);
  self->Message(self->now_s_ ? *self->now_s_ : 0.0, severity, source, prefix, text);
}

void Journal::Print(const JournalEvent& e) {
  if (e.kind == JournalEvent::Kind::kTransition) {
    std::fprintf(stderr, "[%8.3f s] supervisor: %s -> %s%s%s%s\n", e.t, safety::StateName(e.from),
                 safety::StateName(e.to), e.text[0] ? " (" : "", e.text, e.text[0] ? ")" : "");
    return;
  }
  static const char* kNames[] = {"debug", "info", "warning", "error"};
  const bool loud = e.severity >= AVT_LOG_WARNING;
  std::fprintf(loud ? stderr : stdout, "[avteleop] %s: %s%s%s\n", e.source, loud ? kNames[e.severity] : "",
               loud ? ": " : "", e.text);
}

bool Journal::Drain() {
  // the events first: a state change is printed before the rows that follow it are written
  while (const JournalEvent* e = events_.Peek()) {
    Print(*e);
    for (size_t i = 0; i < num_sinks_; ++i) sinks_[i]->OnEvent(*e);
    events_.Release();
  }
  while (const PeriodRecord* r = records_.Peek()) {
    if (has_log_ && log_.is_open()) log_.Write(*r);
    for (size_t i = 0; i < num_sinks_; ++i) sinks_[i]->OnRecord(*r);
    records_.Release();
  }
  for (size_t i = 0; i < num_sinks_; ++i) sinks_[i]->OnDrained();
  // on disk within kFlushPeriodS of wall time, whoever drains: the writer thread, or the loop's
  // owner between simulated periods (a run killed with SIGKILL loses at most that much; the
  // rows' content does not depend on when they are flushed)
  const auto now = std::chrono::steady_clock::now();
  if (log_.is_open() && now - last_flush_ >= std::chrono::duration<double>(kFlushPeriodS)) {
    log_.Flush();
    last_flush_ = now;
  }
  if (log_.failed() && !reported_failure_) {
    std::fprintf(stderr, "[avteleop] error: the log stopped: %s\n", log_.error().c_str());
    reported_failure_ = true;
  }
  return !log_.failed();
}

}  // namespace avt::cell
