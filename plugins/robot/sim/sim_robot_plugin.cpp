// The simulated robot of the embedded default cell: the URDF's joints behind a modelled inner
// joint loop (the manufacturer's controller of the paper's Fig. 4).
//
// Each joint tracks the commanded q_c (with the commanded q_dot_c as feed-forward) as a critically
// damped second-order system of bandwidth `bandwidth_hz`; its speed is limited by the URDF, its
// position by the URDF's limits (hard stops), and its tracking error |q - q_c| by
// `max_tracking_error` (the bounded d_c the paper assumes). The joint state is published every
// period of the instance (its configured rate).
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "avt/kinematics/chain.h"
#include "avt/plugins/chain_params.h"
#include "avt/sdk/sdk.h"

namespace {

class SimRobot final : public avt::sdk::RobotPlugin {
 public:
  using RobotPlugin::RobotPlugin;

  // Parameters: urdf, base_link, tip_link (default: the cell's robot, avt.robot-model/1; a host
  // without one needs them); initial (rad, one per joint; default: the cell's [robot] home, else
  // mid-range); bandwidth_hz (8); max_tracking_error (rad, 0.05).
  bool Init() override {
    chain_ = avt::plugins::ChainFromParams(host());
    if (!chain_) return false;
    n_ = static_cast<uint32_t>(chain_->num_joints());
    avt_robot_model_t model;
    const bool cell_home = host().RobotModel(&model) && model.joint_count == n_;
    for (uint32_t i = 0; i < n_; ++i) {
      const auto& j = chain_->joint(static_cast<int>(i));
      lower_[i] = j.lower;
      upper_[i] = j.upper;
      speed_[i] = j.velocity;
      initial_[i] = cell_home ? model.home[i] : std::isfinite(j.lower) ? 0.5 * (j.lower + j.upper) : 0.0;
    }
    const auto initial = host().Numbers("initial", {});
    if (!initial.empty()) {
      if (initial.size() != n_) {
        host().Reject("initial", "needs one value per joint of the URDF chain");
        return false;
      }
      for (uint32_t i = 0; i < n_; ++i) {
        if (initial[i] < lower_[i] || initial[i] > upper_[i]) {
          host().Reject("initial", "is outside the joint limits");
          return false;
        }
        initial_[i] = initial[i];
      }
    }
    bandwidth_hz_ = host().Number("bandwidth_hz", 8.0);
    max_error_ = host().Number("max_tracking_error", 0.05);
    if (!(bandwidth_hz_ > 0.0) || !(max_error_ > 0.0)) {
      host().Reject(!(bandwidth_hz_ > 0.0) ? "bandwidth_hz" : "max_tracking_error", "must be positive");
      return false;
    }
    return true;
  }

  bool Activate(double period_s) override {
    period_s_ = period_s;
    q_ = initial_;
    q_dot_.fill(0.0);
    q_c_ = q_;
    q_dot_c_.fill(0.0);
    has_state_ = false;
    return true;
  }

  avt_status_t Update(const avt_update_context_t& context) override {
    const double w = 2.0 * M_PI * bandwidth_hz_;
    // a few sub-steps keep the integration accurate at w * dt ~ 0.1
    constexpr int kSubsteps = 4;
    const double dt = period_s_ / kSubsteps;
    for (int k = 0; k < kSubsteps; ++k) {
      for (uint32_t i = 0; i < n_; ++i) {
        const double a = w * w * (q_c_[i] - q_[i]) + 2.0 * w * (q_dot_c_[i] - q_dot_[i]);
        q_dot_[i] = std::clamp(q_dot_[i] + a * dt, -speed_[i], speed_[i]);
        q_[i] += q_dot_[i] * dt;
        // the inner loop's error stays bounded (d_c), and the hard stops hold
        q_[i] = std::clamp(q_[i], q_c_[i] - max_error_, q_c_[i] + max_error_);
        if (q_[i] <= lower_[i] || q_[i] >= upper_[i]) {
          q_[i] = std::clamp(q_[i], lower_[i], upper_[i]);
          q_dot_[i] = 0.0;
        }
      }
    }
    stamp_s_ = context.time_s;
    has_state_ = true;
    return AVT_OK;
  }

  uint32_t JointCount() const override { return n_; }

  avt_status_t ReadState(avt_joint_state_t* state) override {
    if (!has_state_) return AVT_ERROR_NOT_READY;
    state->struct_size = sizeof(avt_joint_state_t);
    state->joint_count = n_;
    state->stamp_s = stamp_s_;
    state->flags = AVT_ROBOT_STATE_VALID;
    for (uint32_t i = 0; i < AVT_MAX_JOINTS; ++i) {
      state->q[i] = i < n_ ? q_[i] : 0.0;
      state->q_dot[i] = i < n_ ? q_dot_[i] : 0.0;
      if (i < n_ && (q_[i] <= lower_[i] || q_[i] >= upper_[i])) state->flags |= AVT_ROBOT_STATE_AT_LIMIT;
    }
    return AVT_OK;
  }

  avt_status_t WriteCommand(const avt_joint_command_t& command) override {
    if (command.joint_count != n_) return AVT_ERROR_BAD_ARGUMENT;
    for (uint32_t i = 0; i < n_; ++i) {
      if (!std::isfinite(command.q_c[i]) || !std::isfinite(command.q_dot_c[i])) return AVT_ERROR_NOT_FINITE;
      if (command.q_c[i] < lower_[i] || command.q_c[i] > upper_[i]) return AVT_ERROR_LIMIT;
    }
    for (uint32_t i = 0; i < n_; ++i) {
      q_c_[i] = command.q_c[i];
      q_dot_c_[i] = std::clamp(command.q_dot_c[i], -speed_[i], speed_[i]);
    }
    return AVT_OK;
  }

 private:
  std::optional<avt::kinematics::Chain> chain_;
  uint32_t n_ = 0;
  double period_s_ = 0.004, bandwidth_hz_ = 8.0, max_error_ = 0.05, stamp_s_ = 0.0;
  bool has_state_ = false;
  std::array<double, AVT_MAX_JOINTS> lower_{}, upper_{}, speed_{}, initial_{}, q_{}, q_dot_{}, q_c_{}, q_dot_c_{};
};

const avt_plugin_descriptor_t kSimRobot = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.sim.robot",
    "Simulated robot (URDF joints behind a second-order joint loop)",
    "avteleop",
    "1.0.0",
    "The embedded default's robot: URDF limits, a critically damped inner loop with bounded error.",
    AVT_PLUGIN_KIND_ROBOT,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kSimRobot, &avt::sdk::Create<SimRobot>});
