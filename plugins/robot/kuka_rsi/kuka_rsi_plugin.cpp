// org.avteleop.kuka.rsi: a KUKA robot (KR C4 / KR C5 with the RobotSensorInterface option) over
// RSI's UDP/XML protocol. The network thread (rsi_client.h) answers the controller every
// interpolation cycle; the host's control loop reads the latest state and writes joint position
// commands through lock-free slots. README.md: the parameters, the files to install on the robot
// controller, and what an integrator checks before moving a real robot.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "avt/kinematics/chain.h"
#include "avt/kuka/rsi_client.h"
#include "avt/plugins/chain_params.h"
#include "avt/sdk/sdk.h"

namespace {

using avt::kuka::kAxes;

class KukaRsi final : public avt::sdk::RobotPlugin {
 public:
  using RobotPlugin::RobotPlugin;

  bool Init() override {
    chain_ = avt::plugins::ChainFromParams(host());
    if (!chain_) return false;
    if (chain_->num_joints() != kAxes) {
      host().Reject("tip_link", "the chain must have the 6 axes A1..A6 of a KUKA arm (external axes are not supported)");
      return false;
    }
    avt::kuka::RsiClientConfig& c = config_;
    c.cycle_s = host().Number("cycle", 0.004);
    if (!(std::fabs(c.cycle_s - 0.004) < 1e-9 || std::fabs(c.cycle_s - 0.012) < 1e-9)) {
      host().Reject("cycle", "must be 0.004 (IPO_FAST) or 0.012 (IPO), the controller's RSI cycle");
      return false;
    }
    const int64_t port = host().Integer("port", 49152);
    if (port < 1 || port > 65535) {
      host().Reject("port", "must be a UDP port, 1..65535");
      return false;
    }
    c.port = static_cast<uint16_t>(port);
    c.bind_address = host().String("bind", "0.0.0.0");
    c.robot_address = host().String("robot_address", "");
    c.silence_cycles = host().Number("silence_cycles", 2.0);
    c.rsi_timeout = host().Number("rsi_timeout", 100.0);
    c.resync_from_setpoint = host().Bool("resync_from_setpoint", true);
    c.velocity_window_s = host().Number("velocity_window", 0.0);
    if (!(c.velocity_window_s >= 0.0 && c.velocity_window_s <= 0.06)) {
      host().Reject("velocity_window", "must be in [0, 0.06] s (0: the difference of two telegrams)");
      return false;
    }
    c.late_after_s = host().Number("late_after", 0.001);
    c.rt_priority = static_cast<int>(host().Integer("rt_priority", 90));
    c.sen_type = host().String("sen_type", "avteleop");
    connect_timeout_s_ = host().Number("connect_timeout", 5.0);
    if (!(c.rsi_timeout >= 1.0)) {
      host().Reject("rsi_timeout", "must be at least 1 (cycles; the Timeout of the ETHERNET object in the RSI context)");
      return false;
    }
    if (!(c.silence_cycles >= 1.0) || !(c.late_after_s > 0.0) || !(connect_timeout_s_ > 0.0) || c.rt_priority < 0 ||
        c.rt_priority > 99) {
      host().Reject(!(c.silence_cycles >= 1.0) ? "silence_cycles" : !(c.late_after_s > 0.0) ? "late_after"
                    : !(connect_timeout_s_ > 0.0)                 ? "connect_timeout"
                                                                 : "rt_priority",
                    "out of range (silence_cycles >= 1, late_after and connect_timeout > 0, rt_priority 0..99)");
      return false;
    }
    // the joint conventions, the URDF's limits in the controller's degrees
    if (!Six("joint_sign", std::vector<double>(kAxes, 1.0), c.convention.sign) ||
        !Six("joint_offset", std::vector<double>(kAxes, 0.0), c.convention.offset_rad)) {
      return false;
    }
    for (int i = 0; i < kAxes; ++i) {
      if (c.convention.sign[i] != 1.0 && c.convention.sign[i] != -1.0) {
        host().Reject("joint_sign", "each sign must be 1 or -1");
        return false;
      }
    }
    std::vector<double> step(kAxes);
    for (int i = 0; i < kAxes; ++i) {
      const auto& j = chain_->joint(i);
      lower_[i] = j.lower;
      upper_[i] = j.upper;
      // default: the axis's speed limit (URDF) over one cycle
      step[static_cast<size_t>(i)] = (std::isfinite(j.velocity) && j.velocity > 0 ? j.velocity : 1.0) * c.cycle_s * 180.0 / M_PI;
    }
    if (!Six("max_step", step, c.max_step_deg) ||
        !Six("correction_lower", std::vector<double>(kAxes, -90.0), c.lower_deg) ||
        !Six("correction_upper", std::vector<double>(kAxes, 90.0), c.upper_deg)) {
      return false;
    }
    for (int i = 0; i < kAxes; ++i) {
      if (!(c.max_step_deg[i] > 0.0) || !(c.lower_deg[i] <= 0.0 && c.upper_deg[i] >= 0.0)) {
        host().Reject(!(c.max_step_deg[i] > 0.0) ? "max_step" : "correction_lower",
                      "max_step must be positive; the correction limits must hold 0 (lower <= 0 <= upper)");
        return false;
      }
    }
    std::string error;
    if (!client_.Open(c, &error)) {
      host().Reject(error.find("robot_address") != std::string::npos ? "robot_address" : "port", error.c_str());
      return false;
    }
    return true;
  }

  bool Activate(double period_s) override {
    if (host().Simulated()) {
      host().Log(AVT_LOG_ERROR, "a real robot needs the wall clock: run with --realtime, `avteleop cell` or the GUI");
      return false;
    }
    client_.SetCommandPeriod(std::max(period_s, 0.01));
    client_.Start(&KukaRsi::HostNow, this);
    if (!client_.WaitForRobot(connect_timeout_s_)) {
      client_.Stop();
      char message[256];
      std::snprintf(message, sizeof message,
                    "no RSI telegram on udp %s:%u within %.1f s: is the RSI program running on the controller "
                    "(RSI_ON), and is this PC's address the Ethernet configuration's IP_NUMBER?",
                    config_.bind_address.c_str(), static_cast<unsigned>(client_.local_port()), connect_timeout_s_);
      host().Log(AVT_LOG_ERROR, message);
      return false;
    }
    if (config_.rt_priority > 0 && !client_.realtime_granted()) {
      host().Log(AVT_LOG_WARNING, "the RSI thread runs without SCHED_FIFO (no permission): late answers are likelier");
    }
    reported_silent_ = false;
    reported_rejected_ = 0;
    return true;
  }

  void Deactivate() override {
    client_.Stop();
    const auto s = client_.stats();
    char message[400];
    std::snprintf(message, sizeof message,
                  "RSI: %llu telegrams (longest gap %.3f ms), %llu answers (%llu late, slowest %.3f ms), %llu rejected "
                  "(last: %s), %llu duplicates, %llu out of order, %llu from another sender, %llu cycles missed, %llu sessions",
                  static_cast<unsigned long long>(s.telegrams), s.max_gap_s * 1e3, static_cast<unsigned long long>(s.answers),
                  static_cast<unsigned long long>(s.late_answers), s.max_reply_s * 1e3,
                  static_cast<unsigned long long>(s.rejected), avt::kuka::ToString(s.last_error),
                  static_cast<unsigned long long>(s.duplicates), static_cast<unsigned long long>(s.out_of_order),
                  static_cast<unsigned long long>(s.foreign), static_cast<unsigned long long>(s.missed),
                  static_cast<unsigned long long>(s.sessions));
    host().Log(AVT_LOG_INFO, message);
  }

  // The messages of the network thread's findings, from the host's thread (no allocation).
  avt_status_t Update(const avt_update_context_t&) override {
    const bool silent = client_.Silent(avt::kuka::RsiClient::WallNow());
    if (silent != reported_silent_) {
      reported_silent_ = silent;
      avt::kuka::RsiState s;
      const bool have = client_.ReadState(&s);
      if (silent) {
        std::snprintf(message_, sizeof message_,
                      "the robot controller stopped sending RSI telegrams (last IPOC %llu, %.0f ms ago; it counted "
                      "%lld late answers): RSI is off, the robot stopped, or the link is down",
                      static_cast<unsigned long long>(have ? s.ipoc : 0),
                      have ? (avt::kuka::RsiClient::WallNow() - s.arrival_wall_s) * 1e3 : 0.0,
                      static_cast<long long>(have ? s.controller_late : -1));
        host().Log(AVT_LOG_ERROR, message_);
      } else {
        std::snprintf(message_, sizeof message_, "RSI telegrams again: session %llu",
                      static_cast<unsigned long long>(have ? s.session : 0));
        host().Log(AVT_LOG_WARNING, message_);
      }
    }
    const uint64_t off_cycle = client_.off_cycle_step();
    if (off_cycle != 0 && !reported_off_cycle_) {
      reported_off_cycle_ = true;
      std::snprintf(message_, sizeof message_,
                    "RSI telegrams come %llu ms apart (their IPOC), but `cycle` is %.0f ms: the velocities would "
                    "be wrong, the state is a fault; set plugins.robot.params.cycle to the RSI context's cycle "
                    "(0.004 IPO_FAST, 0.012 IPO)",
                    static_cast<unsigned long long>(off_cycle), client_.config().cycle_s * 1e3);
      host().Log(AVT_LOG_ERROR, message_);
    }
    const auto stats = client_.stats();
    if (stats.rejected != reported_rejected_) {
      std::snprintf(message_, sizeof message_, "%llu RSI telegram(s) rejected (last: %s); they moved nothing",
                    static_cast<unsigned long long>(stats.rejected - reported_rejected_),
                    avt::kuka::ToString(stats.last_error));
      reported_rejected_ = stats.rejected;
      host().Log(AVT_LOG_WARNING, message_);
    }
    return AVT_OK;
  }

  uint32_t JointCount() const override { return kAxes; }

  avt_status_t ReadState(avt_joint_state_t* state) override {
    avt::kuka::RsiState s;
    if (!client_.ReadState(&s)) return AVT_ERROR_NOT_READY;
    state->struct_size = sizeof(avt_joint_state_t);
    state->joint_count = kAxes;
    state->stamp_s = s.stamp_s;
    const bool silent = client_.Silent(avt::kuka::RsiClient::WallNow());
    state->flags = silent || client_.off_cycle_step() != 0 ? AVT_ROBOT_STATE_FAULT : AVT_ROBOT_STATE_VALID;
    if (s.at_limit) state->flags |= AVT_ROBOT_STATE_AT_LIMIT;
    for (uint32_t i = 0; i < AVT_MAX_JOINTS; ++i) {
      state->q[i] = i < kAxes ? s.q[i] : 0.0;
      state->q_dot[i] = i < kAxes && !silent ? s.q_dot[i] : 0.0;
      if (i < kAxes && (s.q[i] <= lower_[i] || s.q[i] >= upper_[i])) state->flags |= AVT_ROBOT_STATE_AT_LIMIT;
    }
    return AVT_OK;
  }

  avt_status_t WriteCommand(const avt_joint_command_t& command) override {
    if (command.joint_count != kAxes) return AVT_ERROR_BAD_ARGUMENT;
    avt::kuka::RsiCommand c;
    for (int i = 0; i < kAxes; ++i) {
      if (!std::isfinite(command.q_c[i]) || !std::isfinite(command.q_dot_c[i]) || !std::isfinite(command.stamp_s)) {
        return AVT_ERROR_NOT_FINITE;
      }
      if (command.q_c[i] < lower_[i] || command.q_c[i] > upper_[i]) return AVT_ERROR_LIMIT;
      c.q[i] = command.q_c[i];
      c.q_dot[i] = command.q_dot_c[i];
    }
    c.stamp_s = host().Now();
    client_.WriteCommand(c);
    return AVT_OK;
  }

 private:
  static double HostNow(void* self) { return static_cast<KukaRsi*>(self)->host().Now(); }

  bool Six(const char* key, const std::vector<double>& fallback, double* out) {
    const auto values = host().Numbers(key, fallback);
    if (values.size() != static_cast<size_t>(kAxes)) {
      host().Reject(key, "needs 6 numbers, one per axis A1..A6");
      return false;
    }
    for (int i = 0; i < kAxes; ++i) {
      if (!std::isfinite(values[static_cast<size_t>(i)])) {
        host().Reject(key, "must be finite");
        return false;
      }
      out[i] = values[static_cast<size_t>(i)];
    }
    return true;
  }

  std::optional<avt::kinematics::Chain> chain_;
  avt::kuka::RsiClientConfig config_;
  avt::kuka::RsiClient client_;
  double connect_timeout_s_ = 5.0;
  std::array<double, kAxes> lower_{}, upper_{};
  bool reported_silent_ = false, reported_off_cycle_ = false;
  uint64_t reported_rejected_ = 0;
  char message_[512];
};

const avt_plugin_descriptor_t kKukaRsi = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.kuka.rsi",
    "KUKA robot over the RobotSensorInterface (RSI, UDP/XML)",
    "avteleop",
    "1.0.0",
    "A KR C4/KR C5 with RSI: axis corrections every 4 or 12 ms from the host's joint commands.",
    AVT_PLUGIN_KIND_ROBOT,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kKukaRsi, &avt::sdk::Create<KukaRsi>});
