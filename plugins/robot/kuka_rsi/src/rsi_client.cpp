#include "avt/kuka/rsi_client.h"
#include "avt/plugins/rt_thread.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

namespace avt::kuka {

double RsiClient::WallNow() { return plugins::MonotonicNow(); }

bool RsiClient::Open(const RsiClientConfig& config, std::string* error) {
  config_ = config;
  if (!(config_.cycle_s > 0.0) || !(config_.command_period_s > 0.0) || !(config_.silence_cycles >= 1.0) ||
      !(config_.rsi_timeout >= 1.0)) {
    *error = "cycle, command period, silence and the RSI timeout must be positive (silence and timeout at least one cycle)";
    return false;
  }
  if (!config_.robot_address.empty()) {
    if (!plugins::ParseIpv4(config_.robot_address, 0, &robot_)) {
      *error = "robot_address '" + config_.robot_address + "' is not a numeric IPv4 address";
      return false;
    }
    robot_known_ = true;
  }
  if (config_.sen_type.empty() || config_.sen_type.size() > 64 ||
      config_.sen_type.find_first_of("\"<>&") != std::string::npos) {
    *error = "sen_type must be 1 to 64 characters without quotes or markup";
    return false;
  }
  if (!(config_.velocity_window_s >= 0.0)) {
    *error = "the velocity window must be >= 0 s";
    return false;
  }
  window_size_ = std::clamp(static_cast<int>(std::lround(config_.velocity_window_s / config_.cycle_s)) + 1, 2, kMaxWindow);
  return socket_.Bind(config_.bind_address, config_.port, error);
}

void RsiClient::Start(Clock clock, void* context) {
  clock_ = clock;
  clock_context_ = context;
  stop_requested_ = false;
  running_ = true;
  thread_ = std::thread([this] { Run(); });
}

bool RsiClient::WaitForRobot(double timeout_s) const {
  const double until = WallNow() + timeout_s;
  while (!have_telegram_.load()) {
    if (WallNow() > until || !running_.load()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void RsiClient::Stop() {
  if (!thread_.joinable()) return;
  stop_requested_ = true;
  thread_.join();
  running_ = false;
}

bool RsiClient::Silent(double wall_now_s) const {
  if (!have_telegram_.load(std::memory_order_acquire)) return false;
  const double quiet = wall_now_s - last_arrival_wall_s_.load(std::memory_order_acquire);
  if (quiet <= config_.silence_cycles * config_.cycle_s) return false;
  // A telegram is in the socket that the network thread has not read yet: the robot is talking,
  // this PC is late (the controller counts that, and past its Timeout stops RSI, after which
  // nothing more arrives). Measured in CI on a loaded 2-core VM: the thread 5 ms late once in
  // 95 s, which without this check was taken for the robot's silence and stopped the run. A
  // thread stuck longer than the controller's Timeout is silence whatever waits.
  if (quiet <= config_.rsi_timeout * config_.cycle_s && socket_.Readable()) return false;
  return true;
}

RsiStats RsiClient::stats() const {
  RsiStats s;
  s.telegrams = telegrams_.load();
  s.answers = answers_.load();
  s.late_answers = late_.load();
  s.rejected = rejected_.load();
  s.duplicates = duplicates_.load();
  s.out_of_order = out_of_order_.load();
  s.foreign = foreign_.load();
  s.missed = missed_.load();
  s.step_limited = step_limited_.load();
  s.resynced = resynced_.load();
  s.max_reply_s = max_reply_s_.load();
  s.max_gap_s = max_gap_s_.load();
  s.last_error = static_cast<TelegramError>(last_error_.load());
  for (size_t i = 0; i < s.rejected_by.size(); ++i) s.rejected_by[i] = rejected_by_[i].load();
  RsiState state;
  s.sessions = state_.Read(&state) ? state.session : 0;
  return s;
}

void RsiClient::ReplyHistogram(uint64_t* bins) const {
  for (int i = 0; i < kHistogramBins; ++i) bins[i] = histogram_[static_cast<size_t>(i)].load(std::memory_order_relaxed);
}

// The answer for the next telegram, up to its IPOC: corrections moved toward the latest command
void RsiClient::Prepare(double next_time_s) {
  RsiCommand command;
  prepared_commands_ = command_.writes();
  const bool have = in_session_ && command_.Read(&command);
  const bool stop = stop_requested_.load(std::memory_order_relaxed);
  bool at_limit = false, limited = false;
  for (int i = 0; i < kAxes; ++i) {
    double target = sent_deg_[i];
    // a command from before this session (a robot that restarted) is not followed: hold
    if (have && !stop && command.stamp_s >= session_start_s_) {
      const double dt = std::clamp(next_time_s - command.stamp_s, 0.0, config_.command_period_s);
      target = config_.convention.ToKuka(i, command.q[i] + command.q_dot[i] * dt) - start_deg_[i];
    }
    const double step = std::clamp(target - sent_deg_[i], -config_.max_step_deg[i], config_.max_step_deg[i]);
    if (step != target - sent_deg_[i]) limited = true;
    double next = sent_deg_[i] + step;
    if (next < config_.lower_deg[i] || next > config_.upper_deg[i]) {
      next = std::clamp(next, config_.lower_deg[i], config_.upper_deg[i]);
      at_limit = true;
    }
    next_deg_[i] = next;
  }
  if (limited) Count(step_limited_);
  next_at_limit_ = at_limit;
  next_stop_ = stop;
  SensorTelegram answer;
  answer.ipoc = 0;
  std::memcpy(answer.correction_deg, next_deg_, sizeof next_deg_);
  answer.stop = stop;
  const size_t length = FormatSensorTelegram(answer, config_.sen_type.c_str(), answer_, sizeof answer_);
  // the IPOC's digits start after "<IPOC>"; "0</IPOC></Sen>" is 14 bytes
  answer_prefix_ = length - 14;
}

void RsiClient::Run() {
  realtime_granted_ = plugins::RequestFifo(config_.rt_priority);
  Prepare(0.0);
  double stop_deadline = -1.0;
  for (;;) {
    if (stop_requested_.load(std::memory_order_relaxed)) {
      if (stop_deadline < 0.0) {
        stop_deadline = WallNow() + 3.0 * config_.cycle_s;
        Prepare(0.0);  // hold, with <Stop>1</Stop>
      } else if (WallNow() > stop_deadline) {
        break;
      }
    }
    if (!ServeOne(config_.cycle_s)) break;
  }
  running_ = false;
}

bool RsiClient::ServeOne(double wait_s) {
  const double cycle_ms = config_.cycle_s * 1000.0;
  sockaddr_in from{};
  double kernel_in = 0.0;  // when the telegram reached this machine (CLOCK_REALTIME)
  const long n = socket_.Receive(datagram_, sizeof datagram_, wait_s, &from, &kernel_in);
  if (n == 0 || n == -1) return true;
  // the arrival on the monotonic clock, from the kernel's stamp: the time this thread took to
  // be scheduled counts against the answer
  const double t_in = plugins::UdpSocket::ArrivalOnMonotonic(kernel_in, WallNow());
  if (robot_known_ && from.sin_addr.s_addr != robot_.sin_addr.s_addr) {
    Count(foreign_);
    return true;
  }
  RobotTelegram t;
  TelegramError e = TelegramError::kEmpty;
  if (n > 0) {
    e = static_cast<size_t>(n) > kMaxTelegramBytes ? TelegramError::kTooLong
                                                   : ParseRobotTelegram(datagram_, static_cast<size_t>(n), &t);
  }
  if (e != TelegramError::kNone) {
    Count(rejected_);
    rejected_by_[static_cast<size_t>(e)].fetch_add(1, std::memory_order_relaxed);
    last_error_.store(static_cast<uint8_t>(e), std::memory_order_relaxed);
    return true;
  }
  const bool have = have_telegram_.load(std::memory_order_relaxed);
  const bool new_session =
      !in_session_ || (have && t_in - last_arrival_wall_s_.load(std::memory_order_relaxed) >
                                   std::max(config_.rsi_timeout, config_.silence_cycles) * config_.cycle_s);
  if (!new_session && have) {
    const double gap = t_in - last_arrival_wall_s_.load(std::memory_order_relaxed);
    if (gap > max_gap_s_.load(std::memory_order_relaxed)) max_gap_s_.store(gap, std::memory_order_relaxed);
  }
  if (!new_session) {
    if (t.ipoc == last_ipoc_) {
      Count(duplicates_);
      return true;
    }
    if (t.ipoc < last_ipoc_) {
      Count(out_of_order_);
      return true;
    }
    if (config_.resync_from_setpoint && t.has_setpoint) {
      // did the controller apply the last answer? (4 decimals each way: 5e-4 deg apart is not it)
      bool applied = true;
      for (int i = 0; i < kAxes; ++i) {
        if (std::fabs(t.setpoint_deg[i] - start_deg_[i] - sent_deg_[i]) > 5e-4) applied = false;
      }
      if (!applied) {
        for (int i = 0; i < kAxes; ++i) sent_deg_[i] = t.setpoint_deg[i] - start_deg_[i];
        Prepare(clock_(clock_context_));
        Count(resynced_);
      }
    }
  } else {
    // RSI_ON #ABSOLUTE: corrections are offsets from where the axes were when RSI started
    for (int i = 0; i < kAxes; ++i) {
      start_deg_[i] = t.has_setpoint ? t.setpoint_deg[i] : t.actual_deg[i];
      sent_deg_[i] = 0.0;
    }
    window_count_ = 0;
    ++session_;
    in_session_ = true;
    session_start_s_ = clock_(clock_context_);
    robot_ = from;
    robot_known_ = true;
    Prepare(0.0);  // no correction yet
  }

  // a command that came after the answer was prepared: prepared again (a few microseconds), so
  // that a command reaches the robot in the next cycle, not the one after
  if (!new_session && command_.writes() != prepared_commands_) Prepare(clock_(clock_context_));

  // the answer: the prepared corrections and this telegram's IPOC
  const auto [end, ec] = std::to_chars(answer_ + answer_prefix_, answer_ + sizeof answer_ - 16, t.ipoc);
  size_t length = 0;
  if (ec == std::errc()) {
    std::memcpy(end, "</IPOC></Sen>", 13);
    length = static_cast<size_t>(end + 13 - answer_);
  }
  if (length && socket_.SendTo(answer_, length, from)) Count(answers_);
  const double reply = WallNow() - t_in;
  const auto bin = static_cast<size_t>(std::min(reply * 1e6, static_cast<double>(kHistogramBins - 1)));
  histogram_[bin].fetch_add(1, std::memory_order_relaxed);
  if (reply > config_.late_after_s) Count(late_);
  if (reply > max_reply_s_.load(std::memory_order_relaxed)) max_reply_s_.store(reply, std::memory_order_relaxed);
  std::memcpy(sent_deg_, next_deg_, sizeof sent_deg_);
  const bool sent_stop = next_stop_;

  // the state, in the URDF's joints
  uint64_t cycles = 1;
  if (new_session) off_cycle_in_a_row_ = 0;
  if (!new_session && cycle_ms > 0.0) {
    const double step = static_cast<double>(t.ipoc - last_ipoc_);
    const double whole = std::round(step / cycle_ms);
    cycles = std::max<uint64_t>(1, static_cast<uint64_t>(whole));
    if (cycles > 1) missed_.fetch_add(cycles - 1, std::memory_order_relaxed);
    // another cycle than configured: a step off the grid (4 ms telegrams for a 12 ms cycle), or
    // always several cycles (12 ms telegrams for a 4 ms cycle); a lost telegram now and then is
    // neither
    const bool off = whole < 1.0 || std::fabs(step - whole * cycle_ms) > 0.25 * cycle_ms || cycles > 1;
    off_cycle_in_a_row_ = !off ? 0 : (t.ipoc - last_ipoc_ == last_step_ ? off_cycle_in_a_row_ + 1 : 1);
    last_step_ = t.ipoc - last_ipoc_;
    if (off_cycle_in_a_row_ >= kOffCycleInARow && off_cycle_step_.load(std::memory_order_relaxed) == 0) {
      off_cycle_step_.store(t.ipoc - last_ipoc_, std::memory_order_release);
    }
  }
  RsiState s;
  for (int i = 0; i < kAxes; ++i) s.q[i] = config_.convention.ToUrdf(i, t.actual_deg[i]);
  // the velocity: a least-squares slope through the window's positions, one cycle apart (a
  // missed cycle starts the window again from the difference across the gap)
  if (new_session) {
    window_count_ = 0;
  } else if (cycles > 1) {
    const int last = (window_next_ + kMaxWindow - 1) % kMaxWindow;
    for (int i = 0; i < kAxes; ++i) s.q_dot[i] = (s.q[i] - window_q_[last][i]) / (static_cast<double>(cycles) * config_.cycle_s);
    window_count_ = 0;
  }
  std::memcpy(window_q_[window_next_], s.q, sizeof s.q);
  window_next_ = (window_next_ + 1) % kMaxWindow;
  window_count_ = std::min(window_count_ + 1, window_size_);
  if (window_count_ >= 2 && !(cycles > 1 && !new_session)) {
    const int count = window_count_;
    const double mean_index = 0.5 * (count - 1);
    double denominator = 0.0;
    for (int k = 0; k < count; ++k) denominator += (k - mean_index) * (k - mean_index);
    for (int i = 0; i < kAxes; ++i) {
      double numerator = 0.0;
      for (int k = 0; k < count; ++k) {  // k = 0 the oldest
        const int slot = (window_next_ - count + k + 2 * kMaxWindow) % kMaxWindow;
        numerator += (k - mean_index) * window_q_[slot][i];
      }
      s.q_dot[i] = numerator / denominator / config_.cycle_s;
    }
  } else if (window_count_ < 2) {
    for (int i = 0; i < kAxes; ++i) s.q_dot[i] = 0.0;
  }
  s.stamp_s = clock_(clock_context_);
  s.arrival_wall_s = t_in;
  s.ipoc = t.ipoc;
  s.session = session_;
  s.controller_late = t.late;
  s.at_limit = next_at_limit_;
  state_.Write(s);
  last_ipoc_ = t.ipoc;
  last_arrival_wall_s_.store(t_in, std::memory_order_release);
  have_telegram_.store(true, std::memory_order_release);
  Count(telegrams_);
  if (sent_stop) return false;
  Prepare(s.stamp_s + config_.cycle_s);
  return true;
}

}  // namespace avt::kuka
