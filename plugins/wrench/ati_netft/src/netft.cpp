#include "avt/ati/netft.h"
#include "avt/plugins/rt_thread.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

namespace avt::ati {

using plugins::SleepUntil;

double NetFtClient::WallNow() { return plugins::MonotonicNow(); }

bool NetFtClient::Open(const NetFtClientConfig& config, std::string* error) {
  config_ = config;
  if (!plugins::ParseIpv4(config_.sensor_address, config_.sensor_port, &sensor_)) {
    *error = "address '" + config_.sensor_address + "' is not a numeric IPv4 address";
    return false;
  }
  if (!(config_.counts_per_force > 0.0) || !(config_.counts_per_torque > 0.0) || !(config_.silence_s > 0.0) ||
      !(config_.restart_s > 0.0)) {
    *error = "counts per unit, silence and restart must be positive";
    return false;
  }
  return socket_.Bind(config_.bind_address, config_.port, error);
}

bool NetFtClient::Request(RdtCommand command) {
  uint8_t out[kRdtRequestBytes];
  RdtRequest r;
  r.command = static_cast<uint16_t>(command);
  r.count = 0;
  EncodeRequest(r, out);
  requests_.fetch_add(1, std::memory_order_relaxed);
  return socket_.SendTo(reinterpret_cast<const char*>(out), sizeof out, sensor_);
}

bool NetFtClient::Bias() {
  biases_.fetch_add(1, std::memory_order_relaxed);
  return Request(RdtCommand::kSetSoftwareBias);
}

void NetFtClient::Start(Clock clock, void* context) {
  clock_ = clock;
  clock_context_ = context;
  stop_requested_ = false;
  running_ = true;
  thread_ = std::thread([this] { Run(); });
}

bool NetFtClient::WaitForData(double timeout_s) const {
  const double until = WallNow() + timeout_s;
  while (!have_data_.load()) {
    if (WallNow() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void NetFtClient::Stop() {
  if (!thread_.joinable()) return;
  stop_requested_ = true;
  thread_.join();
  Request(RdtCommand::kStop);
  running_ = false;
}

bool NetFtClient::Silent(double wall_now_s) const {
  if (!have_data_.load(std::memory_order_acquire)) return false;
  const double quiet = wall_now_s - last_arrival_wall_s_.load(std::memory_order_acquire);
  if (quiet <= config_.silence_s) return false;
  // records in the socket that the network thread has not read yet: the sensor streams, this PC
  // is late (as for RSI); a thread stuck past the restart time is silence whatever waits
  if (quiet <= config_.restart_s && socket_.Readable()) return false;
  return true;
}

NetFtStats NetFtClient::stats() const {
  NetFtStats s;
  s.records = records_.load();
  s.lost = lost_.load();
  s.gaps = gaps_.load();
  s.repeated = repeated_.load();
  s.malformed = malformed_.load();
  s.foreign = foreign_.load();
  s.requests = requests_.load();
  s.biases = biases_.load();
  s.bad_status = bad_status_.load();
  s.max_silence_s = max_silence_s_.load();
  return s;
}

void NetFtClient::Run() {
  plugins::RequestFifo(config_.rt_priority);  // best effort
  Begin();
  const double wait = std::max(0.001, config_.silence_s / 2.0);
  while (!stop_requested_.load(std::memory_order_relaxed)) ServeOne(wait);
  running_ = false;
}

void NetFtClient::Begin() {
  last_kernel_arrival_s_ = -1.0;  // a session's silences: not the time since the last one's records
  Request(RdtCommand::kStartRealTime);
  last_request_ = WallNow();
  requested_since_record_ = true;
}

void NetFtClient::ServeOne(double wait_s) {
  sockaddr_in from{};
  double kernel_in = 0.0;  // when the record reached this machine (CLOCK_REALTIME)
  const long n = socket_.Receive(reinterpret_cast<char*>(datagram_), sizeof datagram_, wait_s, &from, &kernel_in);
  const double now = WallNow();
  if (n == 0 || n == -1) {
    const bool stopped = !have_data_.load(std::memory_order_relaxed) || Silent(now);
    if (stopped && now - last_request_ > config_.restart_s) {
      Request(RdtCommand::kStartRealTime);
      last_request_ = now;
      requested_since_record_ = true;
    }
    return;
  }
  if (from.sin_addr.s_addr != sensor_.sin_addr.s_addr || from.sin_port != sensor_.sin_port) {
    foreign_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  RdtRecord r;
  if (n < 0 || static_cast<size_t>(n) > sizeof datagram_ || !DecodeRecord(datagram_, static_cast<size_t>(n), &r)) {
    malformed_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (have_sequence_) {
    if (r.rdt_sequence > last_sequence_) {
      if (r.rdt_sequence > last_sequence_ + 1) {
        gaps_.fetch_add(1, std::memory_order_relaxed);
        lost_.fetch_add(r.rdt_sequence - last_sequence_ - 1, std::memory_order_relaxed);
      }
    } else if (requested_since_record_) {
      base_ += last_sequence_;  // a new stream after our request: its records count from 1 again
    } else {
      repeated_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  // the silence before this record, on the kernel's stamps: a thread scheduled late does not
  // lengthen it; a restart's silence (the sensor stopped, we asked again) counts
  const double arrived = plugins::UdpSocket::ArrivalOnMonotonic(kernel_in, now);
  if (last_kernel_arrival_s_ >= 0.0 && arrived - last_kernel_arrival_s_ > max_silence_s_.load(std::memory_order_relaxed)) {
    max_silence_s_.store(arrived - last_kernel_arrival_s_, std::memory_order_relaxed);
  }
  last_kernel_arrival_s_ = arrived;
  have_sequence_ = true;
  last_sequence_ = r.rdt_sequence;
  requested_since_record_ = false;
  NetFtSample s;
  for (int i = 0; i < 3; ++i) {
    s.force[i] = static_cast<double>(r.counts[i]) / config_.counts_per_force;
    s.torque[i] = static_cast<double>(r.counts[3 + i]) / config_.counts_per_torque;
  }
  s.stamp_s = clock_(clock_context_);
  s.arrival_wall_s = now;
  s.sequence = base_ + r.rdt_sequence;
  s.status = r.status;
  if (r.status != 0) bad_status_.fetch_add(1, std::memory_order_relaxed);
  sample_.Write(s);
  records_.fetch_add(1, std::memory_order_relaxed);
  last_arrival_wall_s_.store(now, std::memory_order_release);
  have_data_.store(true, std::memory_order_release);
}

bool NetFtSimulator::Open(const NetFtSimConfig& config, std::string* error) {
  config_ = config;
  if (!(config_.rate_hz > 0.0 && config_.rate_hz <= 10000.0) || !(config_.counts_per_force > 0.0) ||
      !(config_.counts_per_torque > 0.0)) {
    *error = "the rate must be in (0, 10000] Hz and the counts per unit positive";
    return false;
  }
  rng_.seed(config_.seed);
  return socket_.Bind(config_.bind_address, config_.port, error);
}

std::string NetFtSimulator::Run(const std::atomic<bool>& stop) {
  plugins::RequestFifo(config_.rt_priority);  // best effort
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double period = 1.0 / config_.rate_hz;
  const double start = NetFtClient::WallNow();
  double next = start;
  sockaddr_in client{};
  uint32_t remaining = 0, rdt_sequence = 0, ft_sequence = 0;
  double bias[6] = {}, wrench[6] = {};
  uint8_t record[kRdtRecordBytes], held[kRdtRecordBytes];
  bool holding = false;
  uint8_t request[64];
  while (!stop.load()) {
    next += period;
    SleepUntil(next);
    const double t = next - start;
    if (config_.duration_s >= 0.0 && t >= config_.duration_s) return "the duration ended";
    ++ft_sequence;
    for (double& w : wrench) w = 0.0;
    if (source_) source_(t, wrench);
    // requests from the host (the sensor answers whoever asks, as a Net F/T does)
    for (;;) {
      sockaddr_in from{};
      const long n = socket_.Receive(reinterpret_cast<char*>(request), sizeof request, 0.0, &from);
      if (n == 0 || n == -1) break;
      RdtRequest r;
      if (n < 0 || !DecodeRequest(request, static_cast<size_t>(n), &r)) continue;
      if (r.command == static_cast<uint16_t>(RdtCommand::kStartRealTime)) {
        client = from;
        remaining = r.count;
        rdt_sequence = 0;
        streaming_ = true;
      } else if (r.command == static_cast<uint16_t>(RdtCommand::kStop)) {
        streaming_ = false;
      } else if (r.command == static_cast<uint16_t>(RdtCommand::kSetSoftwareBias)) {
        std::memcpy(bias, wrench, sizeof bias);
      }
    }
    if (!streaming_ || (config_.silent_after_s >= 0.0 && t >= config_.silent_after_s)) continue;
    RdtRecord r;
    r.rdt_sequence = ++rdt_sequence;
    r.ft_sequence = ft_sequence;
    r.status = config_.status;
    for (int i = 0; i < 6; ++i) {
      const double counts = std::round((wrench[i] - bias[i]) * (i < 3 ? config_.counts_per_force : config_.counts_per_torque));
      constexpr double kMax = std::numeric_limits<int32_t>::max();
      if (!(std::fabs(counts) <= kMax)) r.status |= 0x00010000u;  // the simulator's saturation bit
      r.counts[i] = static_cast<int32_t>(std::clamp(std::isfinite(counts) ? counts : 0.0, -kMax, kMax));
    }
    EncodeRecord(r, record);
    size_t size = sizeof record;
    if (config_.garble > 0.0 && uniform(rng_) < config_.garble) {
      size = static_cast<size_t>(uniform(rng_) * static_cast<double>(kRdtRecordBytes));  // cut short
    }
    if (config_.drop > 0.0 && uniform(rng_) < config_.drop) {
      // lost on the way
    } else if (!holding && config_.reorder > 0.0 && uniform(rng_) < config_.reorder && size == sizeof record) {
      std::memcpy(held, record, sizeof held);
      holding = true;
    } else {
      if (socket_.SendTo(reinterpret_cast<const char*>(record), size, client)) sent_.fetch_add(1);
      if (config_.duplicate > 0.0 && uniform(rng_) < config_.duplicate) socket_.SendTo(reinterpret_cast<const char*>(record), size, client);
      if (holding) {
        socket_.SendTo(reinterpret_cast<const char*>(held), sizeof held, client);
        holding = false;
      }
    }
    if (remaining > 0 && --remaining == 0) streaming_ = false;
  }
  return "asked to stop";
}

}  // namespace avt::ati
