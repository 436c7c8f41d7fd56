// The robot's site of the cell (the paper's remote workspace): what keeps the robot safe every base
// period, as named stages with plain inputs and outputs —
//
//   Sense(t):  robot state -> KinematicStage (one snapshot per new state)
//              -> vision runtime (frames, registration, fit, intrusion) -> {d, n} at the tool
//              -> WrenchCompensation (weight, bias, torque) -> CellFeedback out on the Link
//   Act(t):    OperatorCommand in from the Link -> Supervisor (watchdogs, states, stops)
//              -> the controller's inputs (speed limiter, reference, vision, holds)
//   Record():  after the controller ran: the period's PeriodRecord, into the Journal
//
// Scenario faults come in through the FaultInjector each stream passes. Once running (after the
// first robot state), no stage allocates, formats, writes a file or throws, on any path — steady
// state, holds, faults, state changes: reasons are static text, messages go to the Journal's rings.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avt/cell/fault_injector.h"
#include "avt/cell/journal.h"
#include "avt/cell/kinematic_stage.h"
#include "avt/cell/link.h"
#include "avt/cell/vision_runtime.h"
#include "avt/cell/wrench_compensation.h"
#include "avt/config/cell_config.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/haptics/mapping.h"
#include "avt/kinematics/chain.h"
#include "avt/plugin_host/cell_runtime.h"
#include "avt/safety/supervisor.h"

namespace avt::cell {

struct RobotSiteStats {
  double min_distance_m = 1e300;  // over every base period
  double max_force_n = 0.0;       // the largest pressing force of a logged period
  int stops = 0, collisions = 0;
  // stops for a fault of a device or a link (a stream's watchdog: SupervisorOutput::fault; not a
  // collision, the deadman or vision's own stops): the first one's reason (static text)
  int faults = 0;
  const char* first_fault = "";
  double first_fault_s = -1.0;
  int rows = 0;
  double holding_s = 0.0, automatic_s = 0.0;
};

class RobotSite {
 public:
  // `has_operator`: an operator site sends commands (else the automatic mode, if any, drives).
  // `watch_stylus`: the operator's stylus health travels in the commands and is watched here.
  // `link_timeout_s` > 0: the link is a network (docs/DEPLOYMENT.md): the operator-link and
  // stylus watchdogs fire after at least this long without a command, not after
  // safety.watchdog_periods stylus periods (1.5 ms at 1 kHz: a network's jitter, not a lost link).
  // Checks the robot plugin's joint count against the cell's chain (throws avt::ConfigError).
  RobotSite(const config::CellConfig& cell, plugin_host::CellRuntime* runtime, const kinematics::Chain& chain,
            const kinematics::Chain* sensor_chain, geometry::MeshDistance* workpiece, VisionRuntime* vision,
            Link* link, const FaultInjector* faults, Journal* journal, bool has_operator, bool watch_stylus,
            double stylus_period_s, double link_timeout_s = 0.0);

  // Arms the supervisor at t = 0. [before the loop]
  void Start();
  // The sensing half of a base period, after CellRuntime::BeginStep. False until the first robot
  // state has arrived (then nothing else runs this period).
  bool Sense(double t);
  // The deciding half, after the operator site ran; before CellRuntime::EndStep.
  void Act(double t);
  // After CellRuntime::EndStep: the record of a period in which the controller ran (false: none).
  // `operator_part` fills the operator site's columns (may be null).
  template <typename Fill>
  bool Record(double t, Fill&& operator_part);

  // Ends the run: from the next Act on, a controlled stop with `reason` (static text) that no
  // command lifts. [the loop's thread]
  void RequestStop(const char* reason) { external_stop_ = reason; }
  const KinematicSnapshot& kinematics() const { return kin_.snapshot(); }
  const safety::Supervisor& supervisor() const { return supervisor_; }
  const RobotSiteStats& stats() const { return stats_; }
  const PeriodRecord& last_record() const { return last_; }
  bool holding() const { return holding_; }
  double d() const { return d_; }
  bool has_force() const { return contact_valid_; }
  const Eigen::Vector3d& contact_force() const { return contact_; }
  bool has_stylus() const { return have_command_; }
  const Eigen::Vector3d& stylus() const { return stylus_; }

 private:
  bool FillRecord(double t, PeriodRecord* r);

  const config::CellConfig& cell_;
  plugin_host::CellRuntime& runtime_;
  geometry::MeshDistance& workpiece_;
  VisionRuntime* vision_;
  Link& link_;
  const FaultInjector& faults_;
  Journal& journal_;
  bool has_operator_, watch_stylus_;
  double stylus_period_s_;
  KinematicStage kin_;
  std::optional<WrenchCompensation> compensation_;
  safety::Supervisor supervisor_;
  haptics::SpeedLimiter limiter_;
  double dt_;
  // {d, n}
  int32_t hint_ = -1;
  double d_ = 0.0;
  Eigen::Vector3d normal_ = Eigen::Vector3d::UnitZ();
  // the compensated F/T reading
  Eigen::Vector3d contact_ = Eigen::Vector3d::Zero();
  bool contact_valid_ = false;
  bool raw_valid_ = false;                    // the F/T reading of this period, as the sensor gave it
  std::array<double, 3> raw_force_{}, raw_torque_{};
  // the operator's latest command
  OperatorCommand command_;
  bool have_command_ = false;
  Eigen::Vector3d stylus_ = Eigen::Vector3d::Zero();
  bool deadman_ = false;
  uint32_t aborts_seen_ = 0, resets_seen_ = 0, reregisters_seen_ = 0;
  // what goes back
  CellFeedback feedback_;
  uint64_t workpiece_version_ = 0;
  safety::State previous_state_ = safety::State::kFar;
  bool holding_ = false;
  const char* external_stop_ = nullptr;
  RobotSiteStats stats_;
  PeriodRecord last_;
};

template <typename Fill>
bool RobotSite::Record(double t, Fill&& operator_part) {
  if (!runtime_.controller_stepped()) return false;
  PeriodRecord* r = journal_.ClaimRecord();
  PeriodRecord& record = r ? *r : last_;
  FillRecord(t, &record);
  operator_part(&record);
  if (&record != &last_) last_ = record;
  if (r) journal_.CommitRecord();
  return true;
}

}  // namespace avt::cell
