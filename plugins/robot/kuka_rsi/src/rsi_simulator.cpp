#include "avt/kuka/rsi_simulator.h"
#include "avt/plugins/rt_thread.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

namespace avt::kuka {

using plugins::MonotonicNow;
using plugins::SleepUntil;
const auto Now = MonotonicNow;

bool RsiSimulator::Open(const RsiSimConfig& config, std::string* error) {
  config_ = config;
  if (!(config_.cycle_s > 0.0) || config_.timeout_count < 1 || !(config_.answer_window > 0.0 && config_.answer_window < 1.0)) {
    *error = "cycle must be positive, timeout at least 1, the answer window in (0, 1)";
    return false;
  }
  if (!plugins::ParseIpv4(config_.client_address, config_.client_port, &client_)) {
    *error = "'" + config_.client_address + "' is not a numeric IPv4 address";
    return false;
  }
  rng_.seed(config_.seed);
  std::memcpy(s_.q_deg, config_.initial_deg, sizeof s_.q_deg);
  return socket_.Bind(config_.bind_address, config_.port, error);
}

void RsiSimulator::Send(const char* data, size_t size) {
  if (socket_.SendTo(data, size, client_)) ++s_.telegrams_sent;
}

// One cycle of the robot's joint loop toward the setpoints (the model of the simulated robot
// plugin, in degrees): critically damped, the setpoints' rate as feed-forward (as a servo's
// interpolator has it), speed-limited, bounded tracking error, hard stops.
void RsiSimulator::Step(const double* setpoint_deg, const double* setpoint_rate) {
  const double w = 2.0 * M_PI * config_.bandwidth_hz;
  constexpr int kSubsteps = 4;
  const double dt = config_.cycle_s / kSubsteps;
  for (int k = 0; k < kSubsteps; ++k) {
    for (int i = 0; i < kAxes; ++i) {
      const double a = w * w * (setpoint_deg[i] - s_.q_deg[i]) + 2.0 * w * (setpoint_rate[i] - q_dot_[i]);
      q_dot_[i] = std::clamp(q_dot_[i] + a * dt, -config_.speed_deg_s[i], config_.speed_deg_s[i]);
      s_.q_deg[i] += q_dot_[i] * dt;
      s_.q_deg[i] = std::clamp(s_.q_deg[i], setpoint_deg[i] - config_.max_tracking_error_deg,
                               setpoint_deg[i] + config_.max_tracking_error_deg);
      if (s_.q_deg[i] <= config_.lower_deg[i] || s_.q_deg[i] >= config_.upper_deg[i]) {
        s_.q_deg[i] = std::clamp(s_.q_deg[i], config_.lower_deg[i], config_.upper_deg[i]);
        q_dot_[i] = 0.0;
      }
    }
  }
}

bool RsiSimulator::Status(RsiSimStatus* status) const {
  for (int attempt = 0; attempt < 1000; ++attempt) {  // a preempted writer: ~1 ms of yields at most
    if (status_.Read(status)) return true;
    if (status_.writes() == 0 && attempt > 0) return false;  // never written (not a write in progress)
    std::this_thread::yield();
  }
  return false;
}

std::string RsiSimulator::Run(const std::atomic<bool>& stop) {
  plugins::RequestFifo(config_.rt_priority);  // best effort: without, cycles jitter
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double start = Now();
  double cycle_start = start;
  const auto cycle_ms = static_cast<uint64_t>(std::lround(config_.cycle_s * 1000.0));
  uint64_t ipoc = 1000000;
  double start_deg[kAxes];
  std::memcpy(start_deg, config_.initial_deg, sizeof start_deg);
  char telegram[kMaxTelegramBytes], held[kMaxTelegramBytes], answer[kMaxTelegramBytes + 1];
  size_t held_size = 0;
  double previous_setpoint[kAxes] = {};
  bool have_previous = false;
  bool silent = false;
  std::string ended = "asked to stop";
  auto stop_robot = [&](const char* reason) {
    s_.stopped = true;
    std::snprintf(s_.reason, sizeof s_.reason, "%s", reason);
    for (double& v : q_dot_) v = 0.0;  // the brakes: the axes stand where they are
  };
  while (!stop.load()) {
    cycle_start += config_.cycle_s;
    SleepUntil(cycle_start);
    const double t = cycle_start - start;
    s_.time_s = t;
    if (config_.duration_s >= 0.0 && t >= config_.duration_s) {
      ended = "the duration ended";
      break;
    }
    if (s_.stopped && config_.exit_on_stop) {
      ended = s_.reason;
      break;
    }
    if (!s_.stopped && config_.stop_after_s >= 0.0 && t >= config_.stop_after_s) {
      stop_robot("the robot's own stop (an E-stop or a drive fault): RSI is off");
    }
    if (!silent && config_.silent_after_s >= 0.0 && t >= config_.silent_after_s) silent = true;
    ++s_.cycles;
    ipoc += cycle_ms;
    if (s_.stopped || silent) {  // nothing on the wire; the robot stands
      status_.Write(s_);
      continue;
    }

    // the state telegram
    RobotTelegram out;
    out.ipoc = ipoc;
    std::memcpy(out.actual_deg, s_.q_deg, sizeof out.actual_deg);
    out.has_setpoint = true;
    for (int i = 0; i < kAxes; ++i) out.setpoint_deg[i] = start_deg[i] + s_.correction_deg[i];
    out.late = static_cast<int64_t>(s_.late_total);
    size_t size = FormatRobotTelegram(out, telegram, sizeof telegram);
    if (config_.garble > 0.0 && uniform(rng_) < config_.garble) {
      // broken on the way: cut short, or its markup damaged (a flipped digit would parse: RSI
      // has no checksum, and nobody on the wire could tell)
      if (uniform(rng_) < 0.5) {
        size = 1 + static_cast<size_t>(uniform(rng_) * static_cast<double>(size - 2));
      } else {
        for (size_t k = 0; k < size; ++k) {
          if (telegram[k] == '<' || telegram[k] == '"') {
            if (uniform(rng_) < 0.3) telegram[k] = '#';
          }
        }
        telegram[0] = '#';
      }
    }
    const bool late = config_.late > 0.0 && uniform(rng_) < config_.late;
    if (late) SleepUntil(cycle_start + config_.late_s);
    const double sent_at = late ? cycle_start : Now();  // a late telegram's lateness is the wire's
    const bool drop = config_.drop > 0.0 && uniform(rng_) < config_.drop;
    const bool reorder = !drop && config_.reorder > 0.0 && uniform(rng_) < config_.reorder && held_size == 0;
    if (reorder) {
      std::memcpy(held, telegram, size);
      held_size = size;
    } else if (!drop) {
      Send(telegram, size);
      if (config_.duplicate > 0.0 && uniform(rng_) < config_.duplicate) Send(telegram, size);
      if (held_size) {  // the one held back last cycle, now behind this one
        Send(held, held_size);
        held_size = 0;
      }
    }

    // the answer with this IPOC, within the window: from the cycle's start, or from when the
    // telegram left if this process was late to send it (the PC is not blamed for our own delay)
    const double deadline = std::max(cycle_start, sent_at) + config_.answer_window * config_.cycle_s;
    bool answered = false;
    SensorTelegram in;
    for (;;) {
      const double left = deadline - Now();
      if (left <= 0.0) break;
      sockaddr_in from{};
      const long n = socket_.Receive(answer, sizeof answer, left, &from);
      if (n == 0) break;
      if (n < 0 || static_cast<size_t>(n) > kMaxTelegramBytes) {
        ++s_.bad_answers;
        continue;
      }
      SensorTelegram candidate;
      if (ParseSensorTelegram(answer, static_cast<size_t>(n), &candidate) != TelegramError::kNone) {
        ++s_.bad_answers;
        continue;
      }
      if (candidate.ipoc != ipoc) continue;  // an answer to an older telegram: too late
      in = candidate;
      answered = true;
      break;
    }
    if (answered) {
      ++s_.answers;
      s_.late_in_a_row = 0;
      bool over = false;
      for (int i = 0; i < kAxes; ++i) {
        const double applied =
            std::clamp(in.correction_deg[i], config_.correction_lower_deg[i], config_.correction_upper_deg[i]);
        s_.max_correction_step_deg[i] = std::max(s_.max_correction_step_deg[i], std::fabs(applied - s_.correction_deg[i]));
        s_.correction_deg[i] = applied;
        if (std::fabs(in.correction_deg[i]) > config_.monitor_deg[i]) over = true;
      }
      if (over) stop_robot("AXISCORRMON: a correction beyond its maximum; RSI stopped the robot");
      if (in.stop) stop_robot("the PC asked RSI to stop (<Stop>1</Stop>)");
    } else {
      ++s_.late_total;
      if (++s_.late_in_a_row >= config_.timeout_count) {
        char reason[160];
        std::snprintf(reason, sizeof reason, "RSI stopped: %d late answers in a row (the ETHERNET object's Timeout %d)",
                      s_.late_in_a_row, config_.timeout_count);
        stop_robot(reason);
      }
    }
    if (!s_.stopped) {
      double setpoint[kAxes], rate[kAxes];
      for (int i = 0; i < kAxes; ++i) {
        setpoint[i] = start_deg[i] + s_.correction_deg[i];
        rate[i] = have_previous ? std::clamp((setpoint[i] - previous_setpoint[i]) / config_.cycle_s,
                                             -config_.speed_deg_s[i], config_.speed_deg_s[i])
                                : 0.0;
        previous_setpoint[i] = setpoint[i];
      }
      have_previous = true;
      Step(setpoint, rate);
    }
    if (on_cycle_) on_cycle_(s_.q_deg, t);
    status_.Write(s_);
  }
  status_.Write(s_);
  return s_.stopped && ended == "asked to stop" ? std::string(s_.reason) : ended;
}

}  // namespace avt::kuka
