// The host's side of an ATI Net F/T (NetFtClient) and a Net F/T as seen on the wire
// (NetFtSimulator, behind `avteleop-sim netft`).
//
// The client asks the sensor to stream (RDT command 2, unbounded), takes its records on a thread of
// its own (from the sensor's address only, exactly 36 bytes, counts turned into N and N m by the
// calibration's counts per unit), counts sequence gaps, repeats and malformed datagrams, and calls
// the stream stopped after `silence_s` without a record; it asks again every `restart_s` while
// the stream is stopped. A record whose status is not 0 is kept but marked (the sensor reports a
// condition: saturation, a failed gauge). Bias (RDT command 0x42) is sent on request. The thread
// allocates nothing after Start.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <thread>

#include <netinet/in.h>

#include "avt/ati/rdt.h"
#include "avt/base/latest.h"
#include "avt/plugins/udp_socket.h"

namespace avt::ati {

struct NetFtClientConfig {
  std::string sensor_address;        // the Net F/T's IPv4 address
  uint16_t sensor_port = 49152;      // RDT's port on the sensor
  std::string bind_address = "0.0.0.0";
  uint16_t port = 0;                 // this PC's port (0: any)
  double counts_per_force = 1000000.0;   // counts per N (the calibration's)
  double counts_per_torque = 1000000.0;  // counts per N m
  double silence_s = 0.02;           // no record for this long: the stream has stopped
  double restart_s = 0.5;            // while stopped, ask again this often
  int rt_priority = 70;              // SCHED_FIFO of the thread (0: do not ask)
};

struct NetFtSample {
  double force[3] = {};   // N, sensor frame
  double torque[3] = {};  // N m
  double stamp_s = 0.0;   // host clock at arrival
  double arrival_wall_s = 0.0;
  uint64_t sequence = 0;  // rdt_sequence, continued across stream restarts
  uint32_t status = 0;    // the sensor's status word (0: healthy)
};

struct NetFtStats {
  uint64_t records = 0, lost = 0, gaps = 0, repeated = 0, malformed = 0, foreign = 0, requests = 0,
           biases = 0, bad_status = 0;
  // the longest time between two records taken in (the kernel's arrival stamps): the sensor's (or,
  // in a test, its simulator's, or this machine's network stack's) silence, not this thread's lateness
  double max_silence_s = 0.0;
};

class NetFtClient {
 public:
  using Clock = double (*)(void* context);
  NetFtClient() = default;
  NetFtClient(const NetFtClient&) = delete;
  NetFtClient& operator=(const NetFtClient&) = delete;
  ~NetFtClient() { Stop(); }

  bool Open(const NetFtClientConfig& config, std::string* error);
  void Start(Clock clock, void* context);
  bool WaitForData(double timeout_s) const;
  // Asks the sensor to stop streaming and ends the thread.
  void Stop();
  // Asks the sensor to bias itself (its reading now becomes zero). [any thread]
  bool Bias();

  bool ReadSample(NetFtSample* sample) const { return sample_.Read(sample); }
  bool Silent(double wall_now_s) const;
  NetFtStats stats() const;
  uint16_t local_port() const { return socket_.local_port(); }
  static double WallNow();

  // The thread's work, public for the tests (which run it on their own thread to count its
  // allocations): Begin asks the sensor to stream; ServeOne waits up to wait_s for one record
  // and takes it (or asks again when the stream has stopped). [the receiving thread]
  void SetClock(Clock clock, void* context) {
    clock_ = clock;
    clock_context_ = context;
  }
  void Begin();
  void ServeOne(double wait_s);

 private:
  void Run();
  bool Request(RdtCommand command);

  NetFtClientConfig config_;
  plugins::UdpSocket socket_;
  sockaddr_in sensor_{};
  Clock clock_ = nullptr;
  void* clock_context_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false}, stop_requested_{false}, have_data_{false};
  std::atomic<double> last_arrival_wall_s_{0.0}, max_silence_s_{0.0};
  Latest<NetFtSample> sample_;
  // the receiving thread's own
  uint8_t datagram_[64];
  double last_request_ = 0.0;
  double last_kernel_arrival_s_ = -1.0;  // the last record's arrival (kernel stamp, monotonic clock)
  bool requested_since_record_ = true, have_sequence_ = false;
  uint32_t last_sequence_ = 0;
  uint64_t base_ = 0;  // the sequence of the records before the current stream
  std::atomic<uint64_t> records_{0}, lost_{0}, gaps_{0}, repeated_{0}, malformed_{0}, foreign_{0}, requests_{0},
      biases_{0}, bad_status_{0};
};

struct NetFtSimConfig {
  std::string bind_address = "127.0.0.1";
  uint16_t port = 49152;               // the sensor's RDT port
  double rate_hz = 1000.0;             // the RDT output rate (the sensor's setting)
  double counts_per_force = 1000000.0;
  double counts_per_torque = 1000000.0;
  // faults on the wire (probabilities per record)
  double drop = 0.0, duplicate = 0.0, reorder = 0.0, garble = 0.0;
  double silent_after_s = -1.0;        // the sensor stops streaming (a cable, a power loss)
  uint32_t status = 0;                 // a status word to report in every record (a condition)
  uint32_t seed = 1;
  double duration_s = -1.0;
  int rt_priority = 70;
};

class NetFtSimulator {
 public:
  // The load on the sensor at time t (s since the start): force (N) and torque (N m), sensor frame.
  using Source = std::function<void(double t, double wrench[6])>;
  bool Open(const NetFtSimConfig& config, std::string* error);
  void SetSource(Source source) { source_ = std::move(source); }
  std::string Run(const std::atomic<bool>& stop);
  uint16_t local_port() const { return socket_.local_port(); }
  uint64_t records_sent() const { return sent_.load(); }
  bool streaming() const { return streaming_.load(); }

 private:
  NetFtSimConfig config_;
  plugins::UdpSocket socket_;
  Source source_;
  std::mt19937 rng_;
  std::atomic<uint64_t> sent_{0};
  std::atomic<bool> streaming_{false};
};

}  // namespace avt::ati
