// The external PC's side of KUKA RSI: a network thread that answers every state telegram of the
// robot controller within its interpolation cycle, and a lock-free exchange with the host's
// control loop (joint state out, joint position commands in).
//
// The host commands joint positions every control period (10 ms, the paper's Ts); RSI wants one
// axis correction per interpolation cycle (4 ms IPO_FAST or 12 ms). The thread interpolates: each
// cycle's target is the latest command moved on by its feed-forward velocity to the next
// telegram's time (at most one command period ahead: a host that stops commanding stops the
// target), and the correction sent moves toward it by at most max_step_deg per cycle, inside the
// correction limits (those of the robot's AXISCORR object). The answer for the next telegram is
// prepared as soon as one is sent; when a telegram arrives only its IPOC is written in (and, when
// the host wrote a new command in between, the corrections are prepared again: a few microseconds). Where the
// telegram's ASPos shows that the controller did not apply the last answer (it came late and the
// controller held the one before), the step is taken from what it applies instead, so that a lost
// answer never makes a double step on the robot (resync_from_setpoint; this assumes ASPos is the
// axis setpoint with the correction of the previous cycle in it, as the simulator has it).
//
// Every datagram is checked (rsi_telegram.h): from the robot's address only, parsed strictly, a
// repeated or older IPOC not answered. Rejections are counted by reason and never move the robot.
// No telegram for silence_cycles cycles is a fault (the robot stopped talking: its own stop, RSI
// off, a cable). A silence longer than the controller's own limit (rsi_timeout cycles: RSI has
// stopped by then) ends the RSI session; the next telegram starts a new one, its corrections
// from the axes' position then. A shorter silence keeps the session: the controller held the
// last correction (HOLDON), and going on from it moves nothing by surprise.
//
// The network thread allocates nothing and takes no lock after Start; it asks for SCHED_FIFO.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include <netinet/in.h>

#include "avt/base/latest.h"
#include "avt/kuka/rsi_telegram.h"
#include "avt/plugins/udp_socket.h"

namespace avt::kuka {

struct RsiClientConfig {
  std::string bind_address = "0.0.0.0";
  uint16_t port = 49152;          // this PC's port (the Ethernet configuration's PORT)
  std::string robot_address;      // the controller's address; empty: the first sender is taken
  double cycle_s = 0.004;         // the controller's interpolation cycle: 0.004 or 0.012
  double command_period_s = 0.01; // the host's control period (how far a command is extrapolated)
  double silence_cycles = 2.0;    // no telegram for this long: the robot stopped talking
  bool resync_from_setpoint = true;
  // the joint velocity: the slope of a least-squares line through the axis positions of the last
  // velocity_window seconds; 0: the difference of the last two telegrams. RSI sends positions
  // only, at 4 decimals of a degree: one 4 ms difference carries +-4.4e-4 rad/s of quantisation
  // (measured: 6.7e-4 rad/s rms on a ramp; a 16 ms window, 2.1e-4). But the window's lag is worse
  // for the controller than the noise: with 16 ms, experiment 1's approach constraint (K2 = 2.5 s)
  // limit-cycled 10 mm above the door; with 0 it rests 2.2-2.8 mm above it (eps_d = 2 mm).
  double velocity_window_s = 0.0;
  double rsi_timeout = 100.0;     // the ETHERNET object's Timeout (cycles): a longer silence is a new session
  double late_after_s = 0.001;    // an answer slower than this (telegram in to answer out) is late
  double max_step_deg[kAxes] = {1, 1, 1, 1, 1, 1};  // the largest change of correction per cycle
  double lower_deg[kAxes] = {-90, -90, -90, -90, -90, -90};  // the correction's limits
  double upper_deg[kAxes] = {90, 90, 90, 90, 90, 90};
  JointConvention convention;
  std::string sen_type = "avteleop";  // <Sen Type=...>: the Ethernet configuration's SENTYPE
  int rt_priority = 90;               // SCHED_FIFO priority of the thread (0: do not ask): above the
                                      // haptic loop's 80 (its deadline is the robot's, and its work tiny)
};

// What the host reads: the latest telegram, in the URDF's joints.
struct RsiState {
  double q[kAxes] = {};      // rad
  double q_dot[kAxes] = {};  // rad/s, from consecutive telegrams
  double stamp_s = 0.0;      // host clock at arrival
  double arrival_wall_s = 0.0;
  uint64_t ipoc = 0;
  uint64_t session = 0;      // 1 for the first RSI session, +1 for each restart after a silence
  int64_t controller_late = -1;  // the controller's count of late answers (<Delay D>), -1: unknown
  bool at_limit = false;     // a correction is held at its limit
};

struct RsiCommand {
  double q[kAxes] = {};      // rad
  double q_dot[kAxes] = {};  // rad/s
  double stamp_s = 0.0;      // host clock
};

// Counters, readable from any thread while the client runs.
struct RsiStats {
  uint64_t telegrams = 0;     // accepted telegrams
  uint64_t answers = 0;
  uint64_t late_answers = 0;  // answers slower than late_after_s (from the kernel's arrival stamp)
  uint64_t rejected = 0;      // malformed telegrams (by reason: rejected_by[TelegramError])
  uint64_t duplicates = 0;    // an IPOC seen before
  uint64_t out_of_order = 0;  // an IPOC older than the last
  uint64_t foreign = 0;       // from another address than the robot's
  uint64_t missed = 0;        // cycles between accepted telegrams that never came
  uint64_t sessions = 0;
  uint64_t step_limited = 0;  // cycles in which max_step_deg held the correction back
  uint64_t resynced = 0;      // answers re-prepared from the controller's setpoint (a lost answer)
  double max_reply_s = 0.0;
  // the longest time between two telegrams of a session (kernel arrival stamps): the robot's
  // (or, in a test, its simulator's, or this machine's network stack's) silence, not this thread's
  double max_gap_s = 0.0;
  TelegramError last_error = TelegramError::kNone;
  std::array<uint64_t, 16> rejected_by{};
};

class RsiClient {
 public:
  static constexpr int kHistogramBins = 2000;     // reply times, 1 us bins up to 2 ms
  using Clock = double (*)(void* context);        // the host clock (thread-safe)

  RsiClient() = default;
  RsiClient(const RsiClient&) = delete;
  RsiClient& operator=(const RsiClient&) = delete;
  ~RsiClient() { Stop(); }

  // Binds the port. false with *error naming the address and port.
  bool Open(const RsiClientConfig& config, std::string* error);
  // The host's control period, known at activation (how far a command is extrapolated). [before Start]
  void SetCommandPeriod(double period_s) { config_.command_period_s = period_s; }
  // Starts the network thread. clock(context) gives the host's time for stamps.
  void Start(Clock clock, void* context);
  // Waits for the first telegram (RSI_ON on the controller). [main-thread]
  bool WaitForRobot(double timeout_s) const;
  // Answers the next telegram with <Stop>1</Stop> (waits at most three cycles for it), then ends
  // the thread. [main-thread]
  void Stop();

  // [any thread, lock-free]
  bool ReadState(RsiState* state) const { return state_.Read(state); }
  void WriteCommand(const RsiCommand& command) { command_.Write(command); }
  // Whether the robot has stopped talking: no telegram for silence_cycles cycles after one came,
  // and none waiting in the socket (a network thread behind is this PC late, not the robot
  // silent, up to the controller's Timeout: rsi_timeout cycles).
  bool Silent(double wall_now_s) const;
  // The IPOC step (ms) of telegrams that do not come every `cycle`: kOffCycleInARow in a row the
  // same step, off the cycle's grid or several cycles: the controller runs another RSI cycle than
  // the plugin was told, and every velocity it reports would be wrong by their ratio (a lossy
  // link's gaps vary, and are counted as missed cycles instead). Latched until the plugin is
  // deactivated (0: none); the plugin reports it as a fault.
  uint64_t off_cycle_step() const { return off_cycle_step_.load(std::memory_order_acquire); }
  static constexpr int kOffCycleInARow = 10;
  RsiStats stats() const;
  // Reply times so far (telegram taken in by the kernel to answer sent: the thread's wake-up
  // counts): bins of 1 us, the last one the rest.
  void ReplyHistogram(uint64_t* bins) const;
  const RsiClientConfig& config() const { return config_; }
  bool realtime_granted() const { return realtime_granted_.load(); }
  uint16_t local_port() const { return socket_.local_port(); }

  static double WallNow();  // CLOCK_MONOTONIC, s

  // One turn of the network thread: waits up to wait_s for a datagram, answers it when it is a
  // telegram. false once the answer carried <Stop>1</Stop>. Public for the tests (which run it on
  // their own thread to count its allocations); Start runs it in a loop. [the network thread]
  bool ServeOne(double wait_s);
  // The clock before Start (for ServeOne on the caller's thread). [before Start]
  void SetClock(Clock clock, void* context) {
    clock_ = clock;
    clock_context_ = context;
  }

 private:
  void Run();
  void Prepare(double next_time_s);
  void Count(std::atomic<uint64_t>& counter) { counter.fetch_add(1, std::memory_order_relaxed); }

  RsiClientConfig config_;
  plugins::UdpSocket socket_;
  sockaddr_in robot_{};
  bool robot_known_ = false;
  Clock clock_ = nullptr;
  void* clock_context_ = nullptr;
  std::thread thread_;
  std::atomic<bool> running_{false}, stop_requested_{false}, stopped_by_us_{false};
  std::atomic<bool> realtime_granted_{false};
  std::atomic<double> last_arrival_wall_s_{0.0};
  std::atomic<bool> have_telegram_{false};
  Latest<RsiState> state_;
  Latest<RsiCommand> command_;

  // the network thread's own
  double start_deg_[kAxes] = {};
  double sent_deg_[kAxes] = {};   // the correction last sent
  double next_deg_[kAxes] = {};   // the correction prepared for the next telegram
  bool next_at_limit_ = false, next_stop_ = false;
  double session_start_s_ = 0.0;  // host clock when this session's first telegram came
  uint64_t prepared_commands_ = 0;  // the command's write count when the answer was prepared
  static constexpr int kMaxWindow = 16;
  double window_q_[kMaxWindow][kAxes] = {};  // the last positions (rad), a ring
  int window_count_ = 0, window_next_ = 0, window_size_ = 2;
  uint64_t last_ipoc_ = 0;
  int off_cycle_in_a_row_ = 0;
  uint64_t last_step_ = 0;
  std::atomic<uint64_t> off_cycle_step_{0};
  uint64_t session_ = 0;
  bool in_session_ = false;
  char answer_[512];
  size_t answer_prefix_ = 0;      // the prepared answer up to <IPOC>
  char datagram_[kMaxTelegramBytes + 1];

  std::atomic<uint64_t> telegrams_{0}, answers_{0}, late_{0}, rejected_{0}, duplicates_{0}, out_of_order_{0},
      foreign_{0}, missed_{0}, step_limited_{0}, resynced_{0};
  std::atomic<double> max_reply_s_{0.0}, max_gap_s_{0.0};
  std::atomic<uint8_t> last_error_{0};
  std::array<std::atomic<uint64_t>, 16> rejected_by_{};
  std::array<std::atomic<uint64_t>, kHistogramBins> histogram_{};
};

}  // namespace avt::kuka
