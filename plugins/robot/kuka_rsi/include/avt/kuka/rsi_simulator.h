// A KUKA robot controller running RSI, as seen on the wire: every interpolation cycle it sends
// the state telegram (AIPos, ASPos, Delay, IPOC) to the external PC, waits for the answer with
// the same IPOC until the end of its window in the cycle, applies the answer's axis corrections
// (#ABSOLUTE, clamped to the AXISCORR limits), and drives a simulated KR6's joints (a critically
// damped joint loop behind the setpoints, speed-limited, at the joint limits' hard stops).
// A late or missing answer keeps the last correction (HOLDON) and is counted; after timeout_count
// of them in a row RSI stops the robot, as the ETHERNET object's Timeout does. A correction beyond
// the AXISCORRMON maximum, or <Stop>1</Stop> from the PC, stops it too. Faults on the wire can be
// injected: lost, duplicated, reordered, garbled and late telegrams, a controller that goes
// silent, the robot's own stop.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <random>
#include <string>

#include <netinet/in.h>

#include "avt/base/latest.h"
#include "avt/kuka/rsi_telegram.h"
#include "avt/plugins/udp_socket.h"

namespace avt::kuka {

struct RsiSimConfig {
  std::string bind_address = "127.0.0.1";
  uint16_t port = 0;                       // the controller's own port (0: any)
  std::string client_address = "127.0.0.1";
  uint16_t client_port = 49152;            // the external PC (the Ethernet configuration's PORT)
  double cycle_s = 0.004;                  // IPO_FAST 4 ms, or 12 ms
  double answer_window = 0.9;              // the part of the cycle an answer may take
  int timeout_count = 100;                 // late answers in a row before RSI stops
  double initial_deg[kAxes] = {0, -90, 90, 0, 90, 0};
  double lower_deg[kAxes] = {-170, -190, -120, -185, -120, -350};   // the axes' software limits
  double upper_deg[kAxes] = {170, 45, 156, 185, 120, 350};
  double speed_deg_s[kAxes] = {360, 300, 360, 381, 388, 615};
  double correction_lower_deg[kAxes] = {-90, -90, -90, -90, -90, -90};  // AXISCORR
  double correction_upper_deg[kAxes] = {90, 90, 90, 90, 90, 90};
  double monitor_deg[kAxes] = {95, 95, 95, 95, 95, 95};               // AXISCORRMON
  double bandwidth_hz = 8.0;
  double max_tracking_error_deg = 2.8648;  // 0.05 rad, as the simulated robot plugin
  // faults on the wire (probabilities per cycle)
  double drop = 0.0, duplicate = 0.0, reorder = 0.0, garble = 0.0, late = 0.0;
  double late_s = 0.006;                   // how late a late telegram is sent
  double silent_after_s = -1.0;            // the controller stops sending (a cable, a crash)
  double stop_after_s = -1.0;              // the robot's own stop (an E-stop, a drive fault)
  uint32_t seed = 1;
  double duration_s = -1.0;                // < 0: until asked to stop
  bool exit_on_stop = false;               // end Run when RSI has stopped
  int rt_priority = 80;                    // SCHED_FIFO for the cycle (a controller is real-time); 0: no
};

struct RsiSimStatus {
  double q_deg[kAxes] = {};
  double correction_deg[kAxes] = {};
  double max_correction_step_deg[kAxes] = {};  // the largest change between two answers' corrections
  double time_s = 0.0;
  uint64_t cycles = 0, telegrams_sent = 0, answers = 0, late_total = 0, bad_answers = 0;
  int late_in_a_row = 0;
  bool stopped = false;
  char reason[160] = "";
};

class RsiSimulator {
 public:
  bool Open(const RsiSimConfig& config, std::string* error);
  // Runs the cycles until *stop, the duration, or (exit_on_stop) RSI's stop. Returns why it ended.
  std::string Run(const std::atomic<bool>& stop);
  // The state after the last cycle; false before the first. Waits out a write in progress: the
  // simulator's thread may be preempted in one (by the PC's RSI thread at a higher priority: a
  // CI run, 2026-12-21, read no status 0.5 s into a run with a single try). [any thread]
  bool Status(RsiSimStatus* status) const;
  uint16_t local_port() const { return socket_.local_port(); }
  // Called each cycle with the joints (degrees) after the step (the Net F/T simulator's robot).
  void OnCycle(std::function<void(const double* q_deg, double time_s)> fn) { on_cycle_ = std::move(fn); }

 private:
  void Send(const char* data, size_t size);
  void Step(const double* setpoint_deg, const double* setpoint_rate);

  RsiSimConfig config_;
  plugins::UdpSocket socket_;
  sockaddr_in client_{};
  std::mt19937 rng_;
  RsiSimStatus s_;
  double q_dot_[kAxes] = {};
  Latest<RsiSimStatus> status_;
  std::function<void(const double*, double)> on_cycle_;
};

}  // namespace avt::kuka
