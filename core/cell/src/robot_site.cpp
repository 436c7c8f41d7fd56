#include "avt/cell/robot_site.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "avt/base/error.h"
#include "avt/control/task_priority_controller.h"
#include "avt/kinematics/rpy.h"

namespace avt::cell {

namespace {

constexpr const char* kRobotFault = "robot: its controller reports a fault or a stop (AVT_ROBOT_STATE_FAULT)";
constexpr const char* kCollisionHold = "collision: F/T force above the threshold";

safety::SupervisorParams SupervisorParamsOf(const config::SafetyConfig& s) {
  safety::SupervisorParams p;
  p.engage_distance = s.engage_distance;
  p.force_threshold = s.force_threshold;
  p.retreat_epsilon = s.retreat_epsilon;
  p.release_ratio = s.release_ratio;
  return p;
}

}  // namespace

RobotSite::RobotSite(const config::CellConfig& cell, plugin_host::CellRuntime* runtime, const kinematics::Chain& chain,
                     const kinematics::Chain* sensor_chain, geometry::MeshDistance* workpiece, VisionRuntime* vision,
                     Link* link, const FaultInjector* faults, Journal* journal, bool has_operator, bool watch_stylus,
                     double stylus_period_s, double link_timeout_s)
    : cell_(cell),
      runtime_(*runtime),
      workpiece_(*workpiece),
      vision_(vision),
      link_(*link),
      faults_(*faults),
      journal_(*journal),
      has_operator_(has_operator),
      watch_stylus_(watch_stylus),
      stylus_period_s_(stylus_period_s),
      kin_(chain, sensor_chain),
      supervisor_(SupervisorParamsOf(cell.safety)),
      limiter_(cell.teleop.max_speed),
      dt_(runtime->base_period_s()) {
  if (!runtime_.has_controller() || !runtime_.has_robot()) {
    throw ConfigError(cell.source.string(), "plugins", "a closed-loop run needs a robot and a controller plugin");
  }
  // the joint count, once: the robot plugin's against the cell's chain
  const int n = chain.num_joints();
  const uint32_t robot_joints = runtime_.robot_joint_count();
  if (static_cast<int>(robot_joints) != n) {
    throw ConfigError(cell.source.string(), "plugins",
                      "the robot plugin reports " + std::to_string(robot_joints) + " joints, the cell's URDF chain (" +
                          cell.robot.base_link + " -> " + cell.robot.tip_link + ") has " + std::to_string(n));
  }
  // the home pose (docs/CONFIG.md: within the joint limits of the URDF)
  if (!cell.robot.home.empty()) {
    if (static_cast<int>(cell.robot.home.size()) != n) {
      throw ConfigError(cell.source.string(), "robot.home",
                        "has " + std::to_string(cell.robot.home.size()) + " values for a chain of " + std::to_string(n) + " joints");
    }
    kinematics::JointVector home(n);
    for (int i = 0; i < n; ++i) home[i] = cell.robot.home[static_cast<size_t>(i)];
    if (!chain.WithinPositionLimits(home, 1e-9)) {
      throw ConfigError(cell.source.string(), "robot.home", "is outside the joint limits of " + cell.robot.urdf.string());
    }
  }
  if (cell.tool) {
    WrenchCompensationParams p;
    p.mass = cell.tool->mass;
    p.com = Eigen::Vector3d(cell.tool->com[0], cell.tool->com[1], cell.tool->com[2]);
    p.tare_time = cell.tool->tare_time;
    compensation_.emplace(p);
  }
  limiter_.SetFactor(cell.teleop.speed_factor);
  const double wp = cell.safety.watchdog_periods;
  auto watch = [&](safety::Stream stream, double period) { supervisor_.Watch(stream, period, wp * period); };
  watch(safety::Stream::kRobotState, runtime_.robot_period_s());
  watch(safety::Stream::kVision, runtime_.controller_period_s());
  if (runtime_.has_wrench()) watch(safety::Stream::kWrench, runtime_.wrench_period_s());
  // what travels on the link: over a network, at least the link's timeout, and watched from the
  // first command on (the station sends once it has the cell's state: until then nothing engages)
  auto watch_link = [&](safety::Stream stream, double period) {
    supervisor_.Watch(stream, period, std::max(wp * period, link_timeout_s), 0.0, link_timeout_s > 0.0);
  };
  if (watch_stylus_) watch_link(safety::Stream::kHaptic, stylus_period_s_);
  if (has_operator_) watch_link(safety::Stream::kOperatorLink, watch_stylus_ ? stylus_period_s_ : dt_);
}

void RobotSite::Start() { supervisor_.Start(0.0); }

bool RobotSite::Sense(double t) {
  // the robot's state: one kinematic snapshot per new state
  const bool fault = runtime_.robot_fault();
  if (runtime_.robot_state_valid() && !fault) {
    const auto& rs = runtime_.robot_state();
    supervisor_.Feed(safety::Stream::kRobotState, t, rs.stamp_s, true);
    kin_.Update(rs);
  } else if (runtime_.robot_state_read()) {
    // read but not usable: the controller's own fault report, or a NaN / a state without VALID
    supervisor_.Feed(safety::Stream::kRobotState, t, runtime_.robot_state().stamp_s, fault, fault);
  }
  const KinematicSnapshot& k = kin_.snapshot();
  if (!k.valid) return false;

  // the cameras' new frames: registration, the fit, the non-modelled data; a newly registered pose
  // moves the model {d, n} is measured on
  if (vision_ && vision_->Update(t, k.q)) {
    workpiece_.SetPose(vision_->X_BW());
    ++workpiece_version_;
  }

  // {d, n} of the tool from the workpiece model at its (registered) pose
  workpiece_.Measure(k.tool, &d_, &normal_, &hint_);
  stats_.min_distance_m = std::min(stats_.min_distance_m, d_);
  bool present = true;
  double d = d_;
  Eigen::Vector3d n = normal_;
  faults_.Vision(&present, &d, &n);
  if (present) {
    runtime_.SetVision(d, n.data());
    supervisor_.Feed(safety::Stream::kVision, t, t, std::isfinite(d) && n.allFinite());
  }

  // the F/T sensor, compensated
  bool wrench_valid = runtime_.wrench_valid();
  faults_.Wrench(&wrench_valid);
  if (runtime_.wrench_read()) supervisor_.Feed(safety::Stream::kWrench, t, runtime_.wrench().stamp_s, wrench_valid);
  raw_valid_ = wrench_valid;
  if (wrench_valid) {
    const auto& w = runtime_.wrench();
    for (int i = 0; i < 3; ++i) {
      raw_force_[static_cast<size_t>(i)] = w.force[i];
      raw_torque_[static_cast<size_t>(i)] = w.torque[i];
    }
  }
  if (compensation_ && wrench_valid) {
    const auto& w = runtime_.wrench();
    if (compensation_->Update(t, Eigen::Vector3d(w.force[0], w.force[1], w.force[2]),
                              Eigen::Vector3d(w.torque[0], w.torque[1], w.torque[2]), k.X_BS.linear())) {
      contact_ = compensation_->output().force_B;
      faults_.Contact(&contact_);
      contact_valid_ = true;
    }
  }

  // what the operator's site sees of the cell
  ++feedback_.sequence;
  feedback_.stamp_s = t;
  feedback_.tool = {k.tool, k.tool_v, k.tool_a, k.stamp_s, true};
  feedback_.state = supervisor_.output().state;
  feedback_.feedback = supervisor_.output().feedback;
  feedback_.d = d_;
  feedback_.force = contact_valid_ ? contact_ : Eigen::Vector3d::Zero();
  feedback_.X_BW = workpiece_.pose();
  feedback_.workpiece_version = workpiece_version_;
  feedback_.joints = static_cast<int>(std::min<Eigen::Index>(k.q.size(), static_cast<Eigen::Index>(feedback_.q.size())));
  for (int i = 0; i < feedback_.joints; ++i) feedback_.q[static_cast<size_t>(i)] = k.q[i];
  {  // the supervisor's reason of the last period (static text), bounded
    const char* why = supervisor_.output().reason ? supervisor_.output().reason : "";
    size_t length = 0;
    for (; why[length] && length + 1 < sizeof feedback_.reason; ++length) feedback_.reason[length] = why[length];
    feedback_.reason[length] = '\0';
  }
  link_.SendFeedback(t, feedback_);
  return true;
}

void RobotSite::Act(double t) {
  // the operator's commands that arrived
  if (link_.ReceiveCommand(t, &command_)) {
    supervisor_.Feed(safety::Stream::kOperatorLink, t, command_.stamp_s, std::isfinite(command_.stamp_s));
    if (command_.stylus_read && watch_stylus_) {
      supervisor_.Feed(safety::Stream::kHaptic, t, command_.stylus_stamp_s, command_.stylus_finite);
    }
    if (command_.stylus_read && command_.stylus_finite) {
      stylus_ = command_.stylus;
      deadman_ = command_.deadman;
      have_command_ = true;
    }
    if (command_.aborts != aborts_seen_) supervisor_.Abort();
    if (command_.resets != resets_seen_) supervisor_.Reset();
    if (command_.reregisters != reregisters_seen_ && vision_) vision_->RequestRegistration();
    aborts_seen_ = command_.aborts;
    resets_seen_ = command_.resets;
    reregisters_seen_ = command_.reregisters;
    limiter_.SetFactor(command_.speed_factor);
  }

  // the supervisor decides what the controller gets
  const KinematicSnapshot& k = kin_.snapshot();
  safety::SupervisorInput in;
  in.time_s = t;
  in.tool = k.tool;
  in.stylus = have_command_ ? stylus_ : k.tool;
  in.deadman = have_command_ && deadman_;
  // before the first command the deadman's state is unknown, and unknown is no release: a robot site
  // that starts (or restarts) while the operator holds the deadman must not engage on it
  in.deadman_known = have_command_;
  in.force = contact_;
  in.force_valid = contact_valid_;
  in.vision_stop = vision_ ? vision_->stop_reason() : nullptr;
  in.external_stop = external_stop_;
  const safety::SupervisorOutput& sup = supervisor_.Step(in);
  if (sup.state != previous_state_) {
    journal_.Transition(t, previous_state_, sup.state, sup.reason);
    if (sup.reason[0] != '\0' || sup.state == safety::State::kCollision) ++stats_.stops;
    if (sup.state == safety::State::kCollision) ++stats_.collisions;
    if (sup.fault != safety::StreamFault::kNone) {  // a stream's watchdog (a device or the link)
      if (stats_.faults++ == 0) {
        stats_.first_fault = sup.reason;
        stats_.first_fault_s = t;
      }
    }
    previous_state_ = sup.state;
  }
  if (has_operator_) {
    if (sup.engaged) {
      runtime_.SetReference(limiter_.Update(sup.p_ref, dt_).data(), true);
    } else {
      limiter_.Reset(k.tool);
      runtime_.SetReference(k.tool.data(), false);
    }
  }
  // the automatic mode has no operator to disengage: a collision or a fault holds it by the host;
  // a robot that reports a fault is not followed
  const bool robot_fault = runtime_.robot_fault();
  const bool automatic_stop =
      !has_operator_ && (sup.state == safety::State::kCollision || sup.state == safety::State::kStopped);
  runtime_.ForceHold(sup.stop == safety::StopKind::kHold || automatic_stop || robot_fault,
                     robot_fault ? kRobotFault : (sup.reason[0] ? sup.reason : kCollisionHold));
}

bool RobotSite::FillRecord(double t, PeriodRecord* r) {
  const KinematicSnapshot& k = kin_.snapshot();
  const auto& out = runtime_.controller_output();
  const safety::SupervisorOutput& sup = supervisor_.output();
  holding_ = runtime_.holding() || (out.flags & AVT_CONTROLLER_OUTPUT_HOLDING);
  const auto p = kinematics::PoseVector(k.X_BT);
  const Eigen::Vector2d o_ref = control::TaskPriorityController::OrientationOfVector(normal_, p[5]);
  r->t = t;
  r->joints = k.joints;
  for (int i = 0; i < k.joints; ++i) r->q[static_cast<size_t>(i)] = k.q[i];
  for (int i = 0; i < 6; ++i) r->pose[static_cast<size_t>(i)] = p[i];
  for (int i = 0; i < 3; ++i) {
    r->p_ref[static_cast<size_t>(i)] = out.p_ref_used[i];
    r->normal[static_cast<size_t>(i)] = normal_[i];
    r->force[static_cast<size_t>(i)] = contact_[i];
    r->torque[static_cast<size_t>(i)] = compensation_ ? compensation_->output().torque_B[i] : 0.0;
    r->stylus[static_cast<size_t>(i)] = stylus_[i];
  }
  r->o_ref = {o_ref.x(), o_ref.y()};
  r->d = d_;
  r->phi_d = out.phi_d;
  r->approach_active = (out.flags & AVT_CONTROLLER_OUTPUT_APPROACH_ACTIVE) != 0;
  r->has_force = contact_valid_;
  r->force_normal = contact_valid_ ? -contact_.dot(normal_) : 0.0;  // the tool pushes the surface along n
  // the commanded joint acceleration after each level of Eqs. (5)-(6), as a norm (rad/s^2)
  for (int level = 0; level < 3; ++level) {
    double s = 0.0;
    for (int i = 0; i < k.joints; ++i) s += out.q_ddot_level[level][i] * out.q_ddot_level[level][i];
    r->level_norm[static_cast<size_t>(level)] = std::sqrt(s);
  }
  if (holding_) {
    SetRecordState(r, "holding:", runtime_.holding() ? runtime_.hold_reason() : out.reason);
  } else {
    SetRecordState(r, out.automatic ? "automatic" : "engaged", nullptr);
  }
  r->indicator = sup.state;
  r->tool_speed = k.tool_v.norm();
  r->has_stylus = has_operator_ && have_command_;
  r->has_vision = vision_ && vision_->enabled();
  r->intrusion = r->has_vision && vision_->intrusion();
  r->fit_median = r->has_vision ? vision_->fit_median() : 0.0;
  r->has_haptic_force = false;
  r->has_device = false;
  r->deadman = have_command_ && deadman_;
  r->has_raw_wrench = raw_valid_;
  r->raw_force = raw_force_;
  r->raw_torque = raw_torque_;
  const Eigen::Isometry3d& X_BW = workpiece_.pose();
  const Eigen::Quaterniond q_BW(X_BW.linear());
  r->workpiece = {X_BW.translation().x(), X_BW.translation().y(), X_BW.translation().z(), q_BW.w(), q_BW.x(), q_BW.y(), q_BW.z()};
  r->workpiece_version = workpiece_version_;
  ++stats_.rows;
  if (contact_valid_) stats_.max_force_n = std::max(stats_.max_force_n, r->force_normal);
  const double period = runtime_.controller_period_s();
  if (holding_) stats_.holding_s += period;
  if (!holding_ && out.automatic) stats_.automatic_s += period;
  return true;
}

}  // namespace avt::cell
