// The simulated haptic stylus: a Touch-class device (its workspace, force limit and stiffness)
// with a simulated hand on it. Every period (1 ms) it asks the host where the hand is
// (avt.sim-operator/1: the scenario's scripted operator) and moves the stylus under the hand's
// pull and the force the host last wrote (core/haptics SimulatedStylus, docs in README.md).
// Without a simulated operator the stylus rests where it is, no button pressed.
#include <cmath>

#include "avt/haptics/simulated_stylus.h"
#include "avt/sdk/sdk.h"

namespace {

class SimHaptic final : public avt::sdk::HapticPlugin {
 public:
  using HapticPlugin::HapticPlugin;

  bool Init() override {
    avt::haptics::StylusModel m;
    m.mass = host().Number("mass", m.mass);
    m.device_damping = host().Number("device_damping", m.device_damping);
    m.hand_stiffness = host().Number("hand_stiffness", m.hand_stiffness);
    m.hand_damping = host().Number("hand_damping", m.hand_damping);
    const double max_force = host().Number("max_force", 1.0);
    max_stiffness_ = host().Number("max_stiffness", 1020.0);
    const auto lo = host().Numbers("workspace_min", {-0.080, -0.060, -0.035});
    const auto hi = host().Numbers("workspace_max", {0.080, 0.060, 0.035});
    if (!(m.mass > 0)) return host().Reject("mass", "must be > 0 kg"), false;
    if (!(m.device_damping >= 0 && m.hand_stiffness >= 0 && m.hand_damping >= 0)) {
      return host().Reject("hand_stiffness", "device_damping, hand_stiffness, hand_damping must be >= 0"), false;
    }
    if (!(max_force > 0)) return host().Reject("max_force", "must be > 0 N"), false;
    if (!(max_stiffness_ > 0)) return host().Reject("max_stiffness", "must be > 0 N/m"), false;
    if (lo.size() != 3 || hi.size() != 3) {
      return host().Reject(lo.size() != 3 ? "workspace_min" : "workspace_max", "needs 3 numbers"), false;
    }
    for (int i = 0; i < 3; ++i) {
      m.workspace_min[i] = lo[static_cast<size_t>(i)];
      m.workspace_max[i] = hi[static_cast<size_t>(i)];
      if (!(m.workspace_min[i] < 0.0 && m.workspace_max[i] > 0.0)) {
        return host().Reject("workspace_min", "the workspace must contain the device origin"), false;
      }
    }
    m.max_force = Eigen::Vector3d::Constant(max_force);
    stylus_ = avt::haptics::SimulatedStylus(m);
    operator_ = static_cast<const avt_host_sim_operator_t*>(
        host().raw()->get_extension(host().raw(), AVT_EXT_SIM_OPERATOR));
    return true;
  }

  bool Activate(double period_s) override {
    period_s_ = period_s;
    stylus_.Reset(Eigen::Vector3d::Zero());
    stylus_.SetForce(Eigen::Vector3d::Zero());
    buttons_ = 0;
    stamp_s_ = -1.0;
    held_ = false;
    return true;
  }

  avt_status_t Update(const avt_update_context_t& context) override {
    avt_sim_hand_t hand{};
    hand.struct_size = sizeof hand;
    Eigen::Vector3d x_hand = stylus_.position(), v_hand = Eigen::Vector3d::Zero();
    buttons_ = 0;
    if (operator_ && operator_->hand(host().raw(), &hand) == AVT_OK) {
      x_hand = Eigen::Vector3d(hand.position[0], hand.position[1], hand.position[2]);
      v_hand = Eigen::Vector3d(hand.velocity[0], hand.velocity[1], hand.velocity[2]);
      buttons_ = hand.buttons;
      if (!x_hand.allFinite() || !v_hand.allFinite()) return AVT_ERROR_NOT_FINITE;
      if (!held_) stylus_.Reset(x_hand);  // the hand takes the stylus where it is
      held_ = true;
    }
    stylus_.Step(x_hand, v_hand, period_s_);
    stamp_s_ = context.time_s + period_s_;  // the state at the end of this period
    return AVT_OK;
  }

  void Limits(avt_haptic_limits_t* limits) override {
    limits->struct_size = sizeof *limits;
    for (int i = 0; i < 3; ++i) {
      limits->max_force_n[i] = stylus_.model().max_force[i];
      limits->workspace_min[i] = stylus_.model().workspace_min[i];
      limits->workspace_max[i] = stylus_.model().workspace_max[i];
    }
    limits->max_stiffness_n_per_m = max_stiffness_;
  }

  avt_status_t ReadState(avt_haptic_state_t* state) override {
    if (stamp_s_ < 0.0) return AVT_ERROR_NOT_READY;
    state->struct_size = sizeof *state;
    state->buttons = buttons_;
    state->stamp_s = stamp_s_;
    for (int i = 0; i < 3; ++i) {
      state->stylus.position[i] = stylus_.position()[i];
      state->velocity[i] = stylus_.velocity()[i];
    }
    state->stylus.orientation[0] = 1.0;  // the gimbal is not simulated
    state->stylus.orientation[1] = state->stylus.orientation[2] = state->stylus.orientation[3] = 0.0;
    return AVT_OK;
  }

  avt_status_t WriteForce(const double force[3]) override {
    const Eigen::Vector3d f(force[0], force[1], force[2]);
    if (!f.allFinite()) {
      stylus_.SetForce(Eigen::Vector3d::Zero());  // a NaN never reaches the motors
      return AVT_ERROR_NOT_FINITE;
    }
    stylus_.SetForce(f);  // saturated at the device's limit
    return AVT_OK;
  }

 private:
  avt::haptics::SimulatedStylus stylus_;
  const avt_host_sim_operator_t* operator_ = nullptr;
  double period_s_ = 0.001, max_stiffness_ = 1020.0, stamp_s_ = -1.0;
  uint32_t buttons_ = 0;
  bool held_ = false;
};

const avt_plugin_descriptor_t kSimHaptic = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.sim.haptic",
    "Simulated haptic stylus (Touch-class limits, a simulated hand)",
    "avteleop",
    "1.0.0",
    "The embedded default's stylus: the scripted operator's hand moves it; it renders the host's force.",
    AVT_PLUGIN_KIND_HAPTIC,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kSimHaptic, &avt::sdk::Create<SimHaptic>});
