#include "avt/cell/operator_site.h"

#include <algorithm>
#include <cmath>

#include "avt/kinematics/rpy.h"

namespace avt::cell {

namespace {

haptics::HapticRendererParams RendererParams(const config::TeleopConfig& teleop, const plugin_host::CellRuntime& runtime) {
  haptics::HapticRendererParams hp;
  hp.gains.K = Eigen::Vector3d::Constant(teleop.gains[0]);
  hp.gains.D = Eigen::Vector3d::Constant(teleop.gains[1]);
  hp.gains.A = Eigen::Vector3d::Constant(teleop.gains[2]);
  hp.gains.max_force = Eigen::Vector3d::Constant(teleop.max_force);
  if (runtime.has_haptic()) {
    const auto& limits = runtime.haptic_limits();
    for (int i = 0; i < 3; ++i) hp.gains.max_force[i] = std::min(teleop.max_force, limits.max_force_n[i]);
    hp.wall_stiffness = teleop.wall_stiffness > 0.0 ? teleop.wall_stiffness : limits.max_stiffness_n_per_m;
  } else if (teleop.wall_stiffness > 0.0) {
    hp.wall_stiffness = teleop.wall_stiffness;
  }
  hp.passivity = teleop.passivity;
  return hp;
}

}  // namespace

OperatorSite::OperatorSite(const config::TeleopConfig& teleop, plugin_host::CellRuntime* runtime,
                           const config::OperatorScript* script, LiveOperator* live,
                           std::unique_ptr<geometry::MeshDistance> workpiece, Link* link, const FaultInjector* faults)
    : teleop_(teleop),
      runtime_(*runtime),
      script_config_(script),
      live_(live),
      workpiece_(std::move(workpiece)),
      link_(*link),
      faults_(*faults) {
  haptic_ = runtime_.has_haptic() && has_operator();
  const haptics::WorkspaceMapping mapping(
      kinematics::RotationFromRpy({teleop.device_rpy[0], teleop.device_rpy[1], teleop.device_rpy[2]}), teleop.scale);
  renderer_.emplace(RendererParams(teleop, runtime_), mapping, teleop.wall ? workpiece_.get() : nullptr);
  command_.speed_factor = teleop.speed_factor;
  if (haptic_) runtime_.SetSimOperator(&OperatorSite::SimHand, this);
}

OperatorSite::~OperatorSite() {
  if (haptic_) runtime_.SetSimOperator(nullptr, nullptr);
}

double OperatorSite::stylus_period_s() const { return haptic_ ? runtime_.haptic_period_s() : runtime_.base_period_s(); }

// The simulated hand behind avt.sim-operator/1: the script's target (or the person's), mapped into
// the device.
avt_status_t OperatorSite::SimHand(void* user, avt_sim_hand_t* hand) {
  auto* self = static_cast<OperatorSite*>(user);
  if (!self->anchored_ || (!self->script_ && !self->live_)) return AVT_ERROR_NOT_READY;
  const double t = self->runtime_.time_s();
  Eigen::Vector3d target;
  bool deadman = false;
  if (self->live_) {
    target = self->start_ + self->live_->Offset();
    deadman = self->live_->deadman.load();
  } else {
    self->script_->Sample(t, self->feedback_.tool.p, &target, &deadman);
  }
  self->faults_.Deadman(&deadman);
  const Eigen::Vector3d p_D = self->renderer_->mapping().ToDevice(target);
  Eigen::Vector3d v_D = Eigen::Vector3d::Zero();
  if (self->hand_have_last_ && t > self->hand_last_t_) v_D = (p_D - self->hand_last_D_) / (t - self->hand_last_t_);
  self->hand_have_last_ = true;
  self->hand_last_t_ = t;
  self->hand_last_D_ = p_D;
  hand->buttons = deadman ? AVT_HAPTIC_BUTTON_DEADMAN : 0u;
  for (int i = 0; i < 3; ++i) {
    hand->position[i] = p_D[i];
    hand->velocity[i] = v_D[i];
  }
  return AVT_OK;
}

void OperatorSite::Anchor(const Eigen::Vector3d& tool) {
  // the hand holds the stylus where the tool is (where a person would start); an ideal stylus
  // starts there too [the first period: allocates the script's segments once]
  if (script_config_) script_ = std::make_unique<ScriptedOperator>(*script_config_, tool);
  start_ = tool;
  const Eigen::Vector3d anchor =
      teleop_.has_anchor ? Eigen::Vector3d(teleop_.anchor[0], teleop_.anchor[1], teleop_.anchor[2]) : tool;
  renderer_->mapping().Anchor(Eigen::Vector3d::Zero(), anchor);
  renderer_->mapping().SetZoom(teleop_.zoom, Eigen::Vector3d::Zero());
  renderer_->Reset(Eigen::Vector3d::Zero());
  anchored_ = true;
}

void OperatorSite::Step(double t) {
  if (link_.ReceiveFeedback(t, &feedback_)) {
    have_feedback_ = true;
    if (workpiece_ && feedback_.workpiece_version != workpiece_version_) {
      workpiece_->SetPose(feedback_.X_BW);
      workpiece_version_ = feedback_.workpiece_version;
    }
  }
  if (!have_feedback_ || !has_operator()) return;
  if (!anchored_) Anchor(feedback_.tool.p);

  // the person at the desktop: zoom, the velocity reduction, the requests
  if (live_) {
    if (live_->reregister.exchange(false)) ++command_.reregisters;
    if (live_->abort.exchange(false)) ++command_.aborts;
    if (live_->reset.exchange(false)) ++command_.resets;
    command_.speed_factor = live_->speed_factor.load();
    const double zoom = live_->zoom.load();
    if (haptic_ && zoom != renderer_->mapping().zoom() && runtime_.haptic_valid()) {
      const auto& hs = runtime_.haptic_state();
      renderer_->mapping().SetZoom(zoom, Eigen::Vector3d(hs.stylus.position[0], hs.stylus.position[1], hs.stylus.position[2]));
    }
  } else if (script_) {
    command_.speed_factor = teleop_.speed_factor * script_->SpeedFactor(t);
  }

  // the stylus: Eq. (10) against the tool as it arrives, the wall
  command_.stylus_read = false;
  command_.stylus_finite = false;
  if (haptic_) {
    bool valid = runtime_.haptic_valid();
    faults_.Haptic(&valid);
    if (valid) {
      const auto& hs = runtime_.haptic_state();
      const Eigen::Vector3d p_D(hs.stylus.position[0], hs.stylus.position[1], hs.stylus.position[2]);
      const Eigen::Vector3d v_D(hs.velocity[0], hs.velocity[1], hs.velocity[2]);
      const bool finite = p_D.allFinite() && v_D.allFinite() && std::isfinite(hs.stamp_s);
      command_.stylus_read = true;
      command_.stylus_finite = finite;
      command_.stylus_stamp_s = hs.stamp_s;
      if (finite) {
        haptic_out_ = renderer_->Tick(p_D, v_D, feedback_.tool, feedback_.feedback, t, runtime_.haptic_period_s());
        runtime_.WriteHapticForce(haptic_out_.force.data());
        command_.stylus = haptic_out_.stylus_B;
        command_.deadman = (hs.buttons & AVT_HAPTIC_BUTTON_DEADMAN) != 0;
      }
    } else {
      const double zero[3] = {0.0, 0.0, 0.0};
      runtime_.WriteHapticForce(zero);
    }
  } else if (script_) {  // an ideal stylus: the script is the reference
    script_->Sample(t, feedback_.tool.p, &command_.stylus, &command_.deadman);
    faults_.Deadman(&command_.deadman);
    command_.stylus_read = command_.stylus_finite = true;
    command_.stylus_stamp_s = t;
  }
  ++command_.sequence;
  command_.stamp_s = t;
  link_.SendCommand(t, command_);
}

void OperatorSite::FillRecord(PeriodRecord* r) {
  r->has_device = haptic_;
  r->has_haptic_force = haptic_ && feedback_.feedback;
  for (int i = 0; i < 3; ++i) {
    r->haptic_force[static_cast<size_t>(i)] = haptic_out_.coupling.applied[i];
    r->device_force[static_cast<size_t>(i)] = haptic_out_.force[i];
  }
  r->wall_penetration = haptic_out_.penetration;
  if (r->has_haptic_force) stats_.max_haptic_n = std::max(stats_.max_haptic_n, haptic_out_.coupling.applied.cwiseAbs().maxCoeff());
  if (haptic_) stats_.max_wall_penetration_m = std::max(stats_.max_wall_penetration_m, haptic_out_.penetration);
}

}  // namespace avt::cell
