// The operator's site of the cell (the paper's local workspace): the stylus and what the operator
// feels, every base period —
//
//   CellFeedback in from the Link -> the stylus (a haptic device, or an ideal stylus: the script)
//   -> the mapping into B with zoom (Eq. (10)'s workspace mapping) -> the haptic renderer: Eq. (10)
//   against the tool as it arrives, the virtual workpiece's wall, passivity -> the force to render
//   -> OperatorCommand out on the Link (the reference, the deadman, the speed factor, the requests)
//
// The stylus is moved by a hand: the scripted operator (headless runs) or a person at the desktop
// (LiveOperator, written by the GUI), both through avt.sim-operator/1 when the cell has a simulated
// haptic device. It knows the robot only through what the Link brought. Once anchored (the first
// feedback), a Step allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>

#include "avt/cell/fault_injector.h"
#include "avt/cell/link.h"
#include "avt/cell/live_operator.h"
#include "avt/cell/period_record.h"
#include "avt/cell/scripted_operator.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/haptics/haptic_renderer.h"
#include "avt/plugin_host/cell_runtime.h"

namespace avt::cell {

struct OperatorSiteStats {
  double max_haptic_n = 0.0;            // the largest component of Eq. (10)'s applied force
  double max_wall_penetration_m = 0.0;  // at the stylus, into the virtual workpiece
};

class OperatorSite {
 public:
  // `runtime`: where the cell's haptic device is (its stylus is read and its force written; the
  // cell may have none: an ideal stylus). `script` or `live`: the hand (at most one; neither: no
  // operator). `workpiece`: the workpiece model for the virtual wall (its own copy of the model,
  // posed from the feedback).
  OperatorSite(const config::TeleopConfig& teleop, plugin_host::CellRuntime* runtime,
               const config::OperatorScript* script, LiveOperator* live, std::unique_ptr<geometry::MeshDistance> workpiece,
               Link* link, const FaultInjector* faults);
  ~OperatorSite();

  bool has_operator() const { return script_config_ != nullptr || live_ != nullptr; }
  bool haptic() const { return haptic_; }  // a haptic device under the operator's hand
  // the stylus's period (the haptic device's, else the base period): what the robot site watches
  double stylus_period_s() const;

  // One base period, after the device updates (CellRuntime::BeginStep) and the robot site's Sense.
  void Step(double t);
  // The operator's columns of the period's record.
  void FillRecord(PeriodRecord* record);

  // The robot's site restarted (a network link saw a new session): forget its state, anchor again
  // on the next feedback (the script or the person starts from where the tool is now).
  void Resync() {
    anchored_ = false;
    have_feedback_ = false;
  }
  bool anchored() const { return anchored_; }
  const haptics::HapticOutput& haptic_output() const { return haptic_out_; }
  const CellFeedback& feedback() const { return feedback_; }
  const OperatorCommand& command() const { return command_; }  // the last one sent
  const OperatorSiteStats& stats() const { return stats_; }

 private:
  static avt_status_t SimHand(void* user, avt_sim_hand_t* hand);
  void Anchor(const Eigen::Vector3d& tool);

  const config::TeleopConfig& teleop_;
  plugin_host::CellRuntime& runtime_;
  const config::OperatorScript* script_config_;
  LiveOperator* live_;
  std::unique_ptr<geometry::MeshDistance> workpiece_;
  Link& link_;
  const FaultInjector& faults_;
  bool haptic_ = false;
  std::optional<haptics::HapticRenderer> renderer_;
  std::unique_ptr<ScriptedOperator> script_;
  // what came from the robot site
  CellFeedback feedback_;
  bool have_feedback_ = false;
  uint64_t workpiece_version_ = 0;
  // the hand
  bool anchored_ = false;
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  bool hand_have_last_ = false;
  double hand_last_t_ = 0.0;
  Eigen::Vector3d hand_last_D_ = Eigen::Vector3d::Zero();
  // what goes out
  OperatorCommand command_;
  haptics::HapticOutput haptic_out_;
  OperatorSiteStats stats_;
};

}  // namespace avt::cell
