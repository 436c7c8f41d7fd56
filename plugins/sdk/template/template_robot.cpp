// The avteleop plugin template: a robot whose joints follow the commanded positions with a
// first-order lag, bounded in speed, within position limits. Copy this folder to start a plugin
// of your own (docs/PLUGINS.md): rename the class and the id, replace Update/ReadState/
// WriteCommand with your device's protocol, keep the checks.
#include <algorithm>
#include <array>
#include <cmath>

#include "avt/sdk/sdk.h"

namespace {

class TemplateRobot final : public avt::sdk::RobotPlugin {
 public:
  using RobotPlugin::RobotPlugin;

  // Parameters (all optional), from [plugins.<name>.params] of the cell config:
  //   joints        integer, 1..8                    (6)
  //   time_constant s, of the joint lag, > 0          (0.02)
  //   max_speed     rad/s, per joint, > 0             (3.0)
  //   initial       rad, `joints` values              (zeros)
  //   lower, upper  rad, `joints` values each         (-pi, pi)
  bool Init() override {
    const int64_t joints = host().Integer("joints", 6);
    if (joints < 1 || joints > AVT_MAX_JOINTS) {
      host().Reject("joints", "must be between 1 and 8");
      return false;
    }
    joints_ = static_cast<uint32_t>(joints);
    time_constant_ = host().Number("time_constant", 0.02);
    if (!(time_constant_ > 0.0)) {
      host().Reject("time_constant", "must be positive");
      return false;
    }
    max_speed_ = host().Number("max_speed", 3.0);
    if (!(max_speed_ > 0.0)) {
      host().Reject("max_speed", "must be positive");
      return false;
    }
    return ReadJointArray("initial", 0.0, &initial_) && ReadJointArray("lower", -M_PI, &lower_) &&
           ReadJointArray("upper", M_PI, &upper_);
  }

  bool Activate(double period_s) override {
    period_s_ = period_s;
    q_ = initial_;
    q_dot_.fill(0.0);
    target_ = q_;
    has_state_ = false;
    return true;
  }

  // One period of the simulated joint loop. Allocates nothing.
  avt_status_t Update(const avt_update_context_t& context) override {
    const double alpha = 1.0 - std::exp(-period_s_ / time_constant_);
    const double max_step = max_speed_ * period_s_;
    for (uint32_t i = 0; i < joints_; ++i) {
      const double step = std::clamp(alpha * (target_[i] - q_[i]), -max_step, max_step);
      q_[i] = std::clamp(q_[i] + step, lower_[i], upper_[i]);
      q_dot_[i] = step / period_s_;
    }
    stamp_s_ = context.time_s;
    has_state_ = true;
    return AVT_OK;
  }

  uint32_t JointCount() const override { return joints_; }

  avt_status_t ReadState(avt_joint_state_t* state) override {
    if (!has_state_) return AVT_ERROR_NOT_READY;
    state->struct_size = sizeof(avt_joint_state_t);
    state->joint_count = joints_;
    state->stamp_s = stamp_s_;
    for (uint32_t i = 0; i < AVT_MAX_JOINTS; ++i) {
      state->q[i] = i < joints_ ? q_[i] : 0.0;
      state->q_dot[i] = i < joints_ ? q_dot_[i] : 0.0;
    }
    state->flags = AVT_ROBOT_STATE_VALID;
    return AVT_OK;
  }

  // A command is taken whole or not at all: the robot keeps its last target otherwise.
  avt_status_t WriteCommand(const avt_joint_command_t& command) override {
    if (command.joint_count != joints_) return AVT_ERROR_BAD_ARGUMENT;
    for (uint32_t i = 0; i < joints_; ++i) {
      if (!std::isfinite(command.q_c[i])) return AVT_ERROR_NOT_FINITE;
      if (command.q_c[i] < lower_[i] || command.q_c[i] > upper_[i]) return AVT_ERROR_LIMIT;
    }
    for (uint32_t i = 0; i < joints_; ++i) target_[i] = command.q_c[i];
    return AVT_OK;
  }

 private:
  bool ReadJointArray(const char* key, double fallback, std::array<double, AVT_MAX_JOINTS>* out) {
    out->fill(fallback);
    const auto values = host().Numbers(key, std::vector<double>(joints_, fallback));
    if (values.size() != joints_) {
      host().Reject(key, "needs one value per joint");
      return false;
    }
    std::copy(values.begin(), values.end(), out->begin());
    return true;
  }

  uint32_t joints_ = 6;
  double time_constant_ = 0.02, max_speed_ = 3.0, period_s_ = 0.01, stamp_s_ = 0.0;
  bool has_state_ = false;
  std::array<double, AVT_MAX_JOINTS> initial_{}, lower_{}, upper_{}, q_{}, q_dot_{}, target_{};
};

const avt_plugin_descriptor_t kTemplateRobot = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.template.robot",
    "Template robot (first-order joint lag)",
    "avteleop",
    "1.0.0",
    "A robot whose joints follow commanded positions with a first-order lag: the plugin template.",
    AVT_PLUGIN_KIND_ROBOT,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kTemplateRobot, &avt::sdk::Create<TemplateRobot>});
