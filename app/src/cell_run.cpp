#include "avt/app/cell_run.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "avt/app/scripted_operator.h"
#include "avt/base/error.h"
#include "avt/control/task_priority_controller.h"
#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/haptics/haptic_renderer.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/rpy.h"
#include "avt/plugin_host/cell_runtime.h"
#include "avt/safety/supervisor.h"
#ifdef AVT_HAVE_PCD
#include "avt/geometry/abi_pose.h"
#include "avt/pcd/pcd_io.h"
#include "avt/vision/abi_camera.h"
#endif
#include "live_vision.h"
#include "placement.h"

namespace avt::app {

namespace {

bool Active(const std::vector<config::Fault>* faults, config::Fault::Kind kind, double t,
            const config::Fault** which = nullptr) {
  if (!faults) return false;
  for (const auto& f : *faults) {
    if (f.kind == kind && t >= f.start && t < f.start + f.duration) {
      if (which) *which = &f;
      return true;
    }
  }
  return false;
}

// What crosses the link between the two sites, with its send time: fixed capacity, no allocation
// once running.
template <typename T>
class DelayLine {
 public:
  DelayLine(double delay_s, double period_s)
      : delay_s_(delay_s), items_(static_cast<size_t>(std::ceil(delay_s / period_s)) + 4) {}
  void Push(double t, const T& value) {
    items_[head_ % items_.size()] = {t, value};
    ++head_;
    if (head_ - tail_ > items_.size()) tail_ = head_ - items_.size();  // the oldest is overwritten
  }
  // The newest item sent at least delay_s before now; false when none arrived since the last call.
  bool Receive(double now, T* out) {
    bool got = false;
    while (tail_ < head_ && items_[tail_ % items_.size()].t + delay_s_ <= now + 1e-9) {
      *out = items_[tail_ % items_.size()].value;
      ++tail_;
      got = true;
    }
    return got;
  }

 private:
  struct Item {
    double t = 0.0;
    T value{};
  };
  double delay_s_;
  std::vector<Item> items_;
  size_t head_ = 0, tail_ = 0;
};

struct OperatorSample {
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();  // m, B
  bool deadman = false;
  double stamp_s = 0.0;
};

// The simulated hand behind avt.sim-operator/1: the script's target, mapped into the device.
struct SimHand {
  ScriptedOperator* script = nullptr;
  const LiveOperator* live = nullptr;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  const haptics::WorkspaceMapping* mapping = nullptr;
  const plugin_host::CellRuntime* runtime = nullptr;
  const std::vector<config::Fault>* faults = nullptr;
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();
  bool anchored = false;
  bool have_last = false;
  double last_t = 0.0;
  Eigen::Vector3d last_D = Eigen::Vector3d::Zero();

  static avt_status_t Callback(void* user, avt_sim_hand_t* hand) {
    auto* self = static_cast<SimHand*>(user);
    if (!self->anchored || (!self->script && !self->live)) return AVT_ERROR_NOT_READY;
    const double t = self->runtime->time_s();
    Eigen::Vector3d target;
    bool deadman = false;
    if (self->live) {
      target = self->start + self->live->Offset();
      deadman = self->live->deadman.load();
    } else {
      self->script->Sample(t, self->tool, &target, &deadman);
    }
    if (Active(self->faults, config::Fault::Kind::kDeadmanReleased, t)) deadman = false;
    const Eigen::Vector3d p_D = self->mapping->ToDevice(target);
    Eigen::Vector3d v_D = Eigen::Vector3d::Zero();
    if (self->have_last && t > self->last_t) v_D = (p_D - self->last_D) / (t - self->last_t);
    self->have_last = true;
    self->last_t = t;
    self->last_D = p_D;
    hand->buttons = deadman ? AVT_HAPTIC_BUTTON_DEADMAN : 0u;
    for (int i = 0; i < 3; ++i) {
      hand->position[i] = p_D[i];
      hand->velocity[i] = v_D[i];
    }
    return AVT_OK;
  }
};

}  // namespace

void ApplyScenario(const config::ScenarioConfig& scenario, CellRunOptions* options) {
  options->duration_s = scenario.duration;
  if (scenario.has_operator) options->operator_script = &scenario.operator_script;
  if (!scenario.faults.empty()) options->faults = &scenario.faults;
  if (scenario.misplaced) options->misplacement = &scenario.misplacement;
  if (!scenario.workpiece_moves.empty()) options->workpiece_moves = &scenario.workpiece_moves;
  if (!scenario.objects.empty()) options->objects = &scenario.objects;
}

CellRunSummary RunCell(const config::CellConfig& nominal_cell, const CellRunOptions& options,
                       const std::filesystem::path& log_file) {
  // where the workpiece really is (the simulated sensors see it there): the cell's plugins get the
  // real pose through avt.cell-state/1 and, as it changes, avt.sim-scene/1; vision starts from the
  // nominal pose and finds the real one through the cameras, if the cell has any
  config::CellConfig cell = nominal_cell;
  const Eigen::Isometry3d X_BW_nominal = ToIsometry(nominal_cell.workpiece.X_BO);
  Eigen::Isometry3d X_BW_actual = X_BW_nominal;
  bool register_at_start = cell.vision.register_at_start;
  if (options.misplacement) {
    const auto& m = *options.misplacement;
    X_BW_actual.translation() += Eigen::Vector3d(m.offset_xyz[0], m.offset_xyz[1], m.offset_xyz[2]);
    X_BW_actual.linear() = X_BW_actual.linear() * kinematics::RotationFromRpy({m.offset_rpy[0], m.offset_rpy[1], m.offset_rpy[2]});
    const auto p = kinematics::PoseVector(X_BW_actual);
    cell.workpiece.X_BO.xyz = {p[0], p[1], p[2]};
    cell.workpiece.X_BO.rpy = {p[3], p[4], p[5]};
    register_at_start = m.registered;
  }
  ScenarioScene scene(X_BW_actual, X_BW_nominal, options.workpiece_moves, options.objects);
  const auto wall_start = std::chrono::steady_clock::now();
  const auto chain = kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link,
                                                      cell.robot.joints);
  geometry::MeshDistance vision(geometry::LoadMesh(cell.workpiece.mesh));
  vision.SetPose(X_BW_nominal);

  const plugin_host::PluginRegistry registry;
  plugin_host::CellRuntime runtime(cell, registry, plugin_host::StderrLogSink, &scene);
  scene.SetClock(&runtime);
  if (!runtime.has_controller() || !runtime.has_robot()) {
    throw ConfigError(cell.source.string(), "plugins", "a closed-loop run needs a robot and a controller plugin");
  }
  LiveVision live_vision(cell, runtime, chain, X_BW_nominal, register_at_start, options.realtime, options.cloud_out);
#ifdef AVT_HAVE_PCD
  // the cameras' calibration, as the recorder writes it with every frame
  std::vector<vision::CameraIntrinsics> record_k;
  std::vector<Eigen::Isometry3d> record_X_BC;
  for (const auto& camera : runtime.depth_cameras()) {
    record_k.push_back(vision::FromAbiIntrinsics(camera.intrinsics));
    record_X_BC.push_back(geometry::FromAbiPose(camera.X_BC));
  }
#else
  if (!options.record_dir.empty()) {
    throw ConfigError(options.record_dir.string(), "", "this build has no PCL I/O (libpcl-dev): it cannot record clouds");
  }
#endif
  if (options.misplacement && options.misplacement->registered && !live_vision.enabled()) {
    throw ConfigError(cell.source.string(), "plugins",
                      "the scenario's workpiece.registered = true needs depth cameras in the cell (avt.depth/1 plugins, "
                      "e.g. assets/cells/vision.toml) to register the workpiece from");
  }
  const double dt = runtime.base_period_s();
  const std::vector<config::Fault>* faults = options.faults;

  // --- the operator's site: the stylus mapped into B, Eq. (10), the virtual workpiece
  const auto& teleop = cell.teleop;
  const bool has_operator = options.operator_script != nullptr || options.live != nullptr;
  const bool haptic = runtime.has_haptic() && has_operator;
  haptics::WorkspaceMapping mapping(
      kinematics::RotationFromRpy({teleop.device_rpy[0], teleop.device_rpy[1], teleop.device_rpy[2]}), teleop.scale);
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
  haptics::HapticRenderer renderer(hp, mapping, teleop.wall ? &vision : nullptr);
  haptics::SpeedLimiter limiter(teleop.max_speed);
  limiter.SetFactor(teleop.speed_factor);
  std::unique_ptr<ScriptedOperator> operator_script;
  SimHand sim_hand;
  sim_hand.mapping = &renderer.mapping();
  sim_hand.runtime = &runtime;
  sim_hand.faults = faults;
  sim_hand.live = options.live;
  if (options.live && !runtime.has_haptic()) {
    throw ConfigError(cell.source.string(), "plugins", "the desktop stand-in drives a haptic device: the cell has none "
                                                       "(assets/cells/teleoperation.toml has the simulated stylus)");
  }
  if (haptic) runtime.SetSimOperator(&SimHand::Callback, &sim_hand);

  // --- the link between the sites: the stylus goes out, the tool comes back
  DelayLine<OperatorSample> to_robot(teleop.link_delay, dt);
  DelayLine<haptics::ToolSample> to_operator(teleop.link_delay, dt);
  OperatorSample received;
  bool have_received = false;
  haptics::ToolSample tool_at_operator;

  // --- the robot's site: the supervisor and its watchdogs
  safety::SupervisorParams sp;
  sp.engage_distance = cell.safety.engage_distance;
  sp.force_threshold = cell.safety.force_threshold;
  sp.retreat_epsilon = cell.safety.retreat_epsilon;
  sp.release_ratio = cell.safety.release_ratio;
  safety::Supervisor supervisor(sp);
  const double wp = cell.safety.watchdog_periods;
  auto watch = [&](safety::Stream stream, double period) { supervisor.Watch(stream, period, wp * period); };
  watch(safety::Stream::kRobotState, runtime.robot_period_s());
  watch(safety::Stream::kVision, runtime.controller_period_s());
  if (runtime.has_wrench()) watch(safety::Stream::kWrench, runtime.wrench_period_s());
  if (haptic) watch(safety::Stream::kHaptic, runtime.haptic_period_s());
  if (has_operator) watch(safety::Stream::kOperatorLink, haptic ? runtime.haptic_period_s() : dt);
  supervisor.Start(0.0);
  runtime.SetPacedToWallClock(options.realtime);
  runtime.Activate();
  // the wall clock's pace from here: activation (cameras compile their shaders) is not time the
  // loop must catch up on
  const auto pace_start = std::chrono::steady_clock::now();

  // an empty path: no log (snapshots, the GUI)
  if (!log_file.empty() && !log_file.parent_path().empty()) std::filesystem::create_directories(log_file.parent_path());
  std::ofstream log;
  if (!log_file.empty()) {
    log.open(log_file);
    if (!log) throw ConfigError(log_file.string(), "", "cannot write the log");
  }
  const int n = chain.num_joints();
  log << "t";
  for (int i = 0; i < n; ++i) log << ",q" << (i + 1);
  log << ",x,y,z,roll,pitch,yaw,x_ref,y_ref,z_ref,roll_ref,pitch_ref,d,nx,ny,nz,phi_d,approach_active,fx,fy,fz,"
         "force_normal,haptic_fx,haptic_fy,haptic_fz,qdd_level1,qdd_level2,qdd_level3,state,indicator,tool_speed,"
         "stylus_x,stylus_y,stylus_z,device_fx,device_fy,device_fz,wall_penetration,intrusion,fit_median\n";

  // F/T compensation: the tool's weight from the cell's [tool], the bias estimated while the robot
  // is still at the start (out of contact), both subtracted from every reading
  std::optional<kinematics::Chain> sensor_chain;
  if (cell.tool) sensor_chain.emplace(kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link,
                                                                       cell.tool->sensor_link));
  Eigen::Vector3d bias = Eigen::Vector3d::Zero(), bias_sum = Eigen::Vector3d::Zero();
  int bias_samples = 0;
  bool tared = false;
  Eigen::Vector3d contact_B = Eigen::Vector3d::Zero();
  bool have_force = false;

  CellRunSummary summary;
  summary.log = log_file;
  summary.min_distance_m = std::numeric_limits<double>::infinity();
  kinematics::JointVector q(n);
  int32_t hint = -1;
  double d = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  char line[768];
  const auto ticks = static_cast<uint64_t>(std::llround(options.duration_s / dt));
  Eigen::Vector3d tool = Eigen::Vector3d::Zero(), tool_v = Eigen::Vector3d::Zero(), tool_a = Eigen::Vector3d::Zero();
  double tool_stamp = -1.0;
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();  // the tool at the latest robot state
  bool have_tool = false;
  haptics::HapticOutput haptic_out;
  safety::State previous_state = safety::State::kFar;
  for (uint64_t k = 0; k < ticks; ++k) {
    if (options.realtime) {
      std::this_thread::sleep_until(pace_start + std::chrono::duration<double>(runtime.time_s()));
    }
    if (options.live && options.live->stop.load()) break;
    runtime.BeginStep();
    const double t = runtime.time_s();
    if (options.live) {
      if (options.live->reregister.exchange(false)) live_vision.RequestRegistration();
      if (options.live->abort.exchange(false)) supervisor.Abort();
      if (options.live->reset.exchange(false)) supervisor.Reset();
      limiter.SetFactor(options.live->speed_factor.load());
      const double zoom = options.live->zoom.load();
      if (sim_hand.anchored && zoom != renderer.mapping().zoom() && runtime.haptic_valid()) {
        const auto& hs = runtime.haptic_state();
        renderer.mapping().SetZoom(zoom, Eigen::Vector3d(hs.stylus.position[0], hs.stylus.position[1], hs.stylus.position[2]));
      }
    }

    // the robot's state: the tool, its velocity and acceleration (for Eq. (10) on the other site)
    if (runtime.robot_state_valid()) {
      const auto& rs = runtime.robot_state();
      if (static_cast<int>(rs.joint_count) != n) {
        throw ConfigError(cell.source.string(), "plugins",
                          "the robot plugin reports " + std::to_string(rs.joint_count) +
                              " joints, the cell's URDF chain has " + std::to_string(n));
      }
      supervisor.Feed(safety::Stream::kRobotState, t, rs.stamp_s, true);
      for (int i = 0; i < n; ++i) q[i] = rs.q[i];
      if (rs.stamp_s > tool_stamp) {  // a new state: the tool moves (the same stamp, the same q)
        X_BT = chain.ForwardKinematics(q);
        const Eigen::Vector3d p = X_BT.translation();
        if (have_tool) {
          const double h = rs.stamp_s - tool_stamp;
          const Eigen::Vector3d v = (p - tool) / h;
          tool_a += (1.0 - std::exp(-2.0 * M_PI * 10.0 * h)) * ((v - tool_v) / h - tool_a);  // 10 Hz
          tool_v = v;
        }
        tool = p;
        tool_stamp = rs.stamp_s;
        have_tool = true;
      }
    } else if (runtime.robot_state_read()) {
      supervisor.Feed(safety::Stream::kRobotState, t, runtime.robot_state().stamp_s, false);
    }
    if (!have_tool) {
      runtime.EndStep();
      continue;
    }
    // the cameras' new frames: registration, the fit, the non-modelled data; a new registered
    // pose moves the model {d, n} (and the virtual workpiece at the stylus) is measured on
    if (live_vision.Update(t, q)) vision.SetPose(live_vision.X_BW());
#ifdef AVT_HAVE_PCD
    if (!options.record_dir.empty()) {  // what the cameras saw, as they saw it (not a real-time path: simulated time)
      const auto& cameras = runtime.depth_cameras();
      for (size_t i = 0; i < cameras.size(); ++i) {
        if (!cameras[i].fresh) continue;
        char name[32];
        std::snprintf(name, sizeof name, "%06llu.pcd", static_cast<unsigned long long>(cameras[i].frame.sequence));
        pcd::WriteDepthFrame(options.record_dir / cameras[i].instance->name() / name, cameras[i].frame.depth_m,
                             record_k[i], record_X_BC[i]);
        ++summary.recorded_frames;
      }
    }
#endif
    sim_hand.tool = tool;
    if (has_operator && !sim_hand.anchored) {  // the stylus starts where the tool is
      // the hand holds the stylus where the tool is (where a person would start); an ideal stylus
      // (no haptic device) starts there too
      if (options.operator_script) {
        operator_script = std::make_unique<ScriptedOperator>(*options.operator_script, tool);
        sim_hand.script = operator_script.get();
      }
      sim_hand.start = tool;
      const Eigen::Vector3d anchor = teleop.has_anchor
                                         ? Eigen::Vector3d(teleop.anchor[0], teleop.anchor[1], teleop.anchor[2])
                                         : tool;
      renderer.mapping().Anchor(Eigen::Vector3d::Zero(), anchor);
      renderer.mapping().SetZoom(teleop.zoom, Eigen::Vector3d::Zero());
      renderer.Reset(Eigen::Vector3d::Zero());
      limiter.Reset(tool);
      sim_hand.anchored = true;
    }

    // vision: {d, n} of the tool from the workpiece model at its (registered) pose
    vision.Measure(X_BT.translation(), &d, &normal, &hint);
    const bool vision_nan = Active(faults, config::Fault::Kind::kVisionNaN, t);
    if (vision_nan) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const double nan_n[3] = {nan, nan, nan};
      runtime.SetVision(nan, nan_n);
      supervisor.Feed(safety::Stream::kVision, t, t, false);
    } else if (!Active(faults, config::Fault::Kind::kVisionDropout, t)) {
      runtime.SetVision(d, normal.data());
      supervisor.Feed(safety::Stream::kVision, t, t, std::isfinite(d) && normal.allFinite());
    }
    summary.min_distance_m = std::min(summary.min_distance_m, d);

    // the F/T sensor, compensated
    const bool wrench_nan = Active(faults, config::Fault::Kind::kWrenchNaN, t);
    if (runtime.wrench_read()) {
      supervisor.Feed(safety::Stream::kWrench, t, runtime.wrench().stamp_s, runtime.wrench_valid() && !wrench_nan);
    }
    if (sensor_chain && runtime.wrench_valid() && !wrench_nan) {
      const Eigen::Matrix3d R_BS = sensor_chain->ForwardKinematics(q).linear();
      const Eigen::Vector3d raw(runtime.wrench().force[0], runtime.wrench().force[1], runtime.wrench().force[2]);
      const Eigen::Vector3d weight_S = R_BS.transpose() * (cell.tool->mass * Eigen::Vector3d(0, 0, -9.81));
      if (!tared) {
        bias_sum += raw - weight_S;
        ++bias_samples;
        if (t >= cell.tool->tare_time) {
          bias = bias_sum / bias_samples;
          tared = true;
        }
      } else {
        contact_B = R_BS * (raw - bias - weight_S);  // the surroundings' force on the tool, in B
        const config::Fault* spike = nullptr;
        if (Active(faults, config::Fault::Kind::kForceSpike, t, &spike)) {
          contact_B += Eigen::Vector3d(spike->force[0], spike->force[1], spike->force[2]);
        }
        have_force = true;
      }
    }

    // the operator's site: the stylus, Eq. (10) against the tool as it arrives, the wall
    OperatorSample sent;
    bool send = false;
    haptics::ToolSample tool_sample{tool, tool_v, tool_a, tool_stamp, true};
    to_operator.Push(t, tool_sample);
    to_operator.Receive(t, &tool_at_operator);
    if (haptic) {
      if (runtime.haptic_valid() && !Active(faults, config::Fault::Kind::kHapticDropout, t)) {
        const auto& hs = runtime.haptic_state();
        const Eigen::Vector3d p_D(hs.stylus.position[0], hs.stylus.position[1], hs.stylus.position[2]);
        const Eigen::Vector3d v_D(hs.velocity[0], hs.velocity[1], hs.velocity[2]);
        const bool finite = p_D.allFinite() && v_D.allFinite() && std::isfinite(hs.stamp_s);
        supervisor.Feed(safety::Stream::kHaptic, t, hs.stamp_s, finite);
        if (finite) {
          haptic_out = renderer.Tick(p_D, v_D, tool_at_operator, supervisor.output().feedback, t,
                                     runtime.haptic_period_s());
          runtime.WriteHapticForce(haptic_out.force.data());
          sent = {haptic_out.stylus_B, (hs.buttons & AVT_HAPTIC_BUTTON_DEADMAN) != 0, t};
          send = true;
        }
      } else {
        const double zero[3] = {0.0, 0.0, 0.0};
        runtime.WriteHapticForce(zero);
      }
    } else if (operator_script) {  // an ideal stylus: the script is the reference
      operator_script->Sample(t, tool, &sent.stylus, &sent.deadman);
      if (Active(faults, config::Fault::Kind::kDeadmanReleased, t)) sent.deadman = false;
      sent.stamp_s = t;
      send = true;
    }
    if (send && !Active(faults, config::Fault::Kind::kOperatorLinkLost, t)) to_robot.Push(t, sent);
    if (to_robot.Receive(t, &received)) {
      have_received = true;
      supervisor.Feed(safety::Stream::kOperatorLink, t, received.stamp_s,
                      received.stylus.allFinite() && std::isfinite(received.stamp_s));
    }

    // the supervisor decides what the controller gets
    safety::SupervisorInput in;
    in.time_s = t;
    in.tool = tool;
    in.stylus = have_received ? received.stylus : tool;
    in.deadman = have_received && received.deadman;
    in.force = contact_B;
    in.force_valid = have_force;
    in.vision_stop = live_vision.stop_reason();
    const safety::SupervisorOutput& sup = supervisor.Step(in);
    if (sup.state != previous_state) {
      std::fprintf(stderr, "[%8.3f s] supervisor: %s -> %s%s%s%s\n", t, safety::StateName(previous_state),
                   safety::StateName(sup.state), sup.reason[0] ? " (" : "", sup.reason, sup.reason[0] ? ")" : "");
      if (sup.reason[0] != '\0' || sup.state == safety::State::kCollision) ++summary.stops;
      if (sup.state == safety::State::kCollision) ++summary.collisions;
      previous_state = sup.state;
    }
    if (operator_script) limiter.SetFactor(teleop.speed_factor * operator_script->SpeedFactor(t));
    if (has_operator) {
      if (sup.engaged) {
        runtime.SetReference(limiter.Update(sup.p_ref, dt).data(), true);
      } else {
        limiter.Reset(tool);
        runtime.SetReference(tool.data(), false);
      }
    }
    // the automatic mode has no operator to disengage: a collision or a fault holds it by the host
    const bool automatic_stop = !has_operator && (sup.state == safety::State::kCollision ||
                                                  sup.state == safety::State::kStopped);
    runtime.ForceHold(sup.stop == safety::StopKind::kHold || automatic_stop,
                      sup.reason[0] ? sup.reason : "collision: F/T force above the threshold");
    runtime.EndStep();
    if (!runtime.controller_stepped()) continue;

    // one log row per control period
    const auto& out = runtime.controller_output();
    const bool holding = runtime.holding() || (out.flags & AVT_CONTROLLER_OUTPUT_HOLDING);
    const auto p = kinematics::PoseVector(X_BT);
    const Eigen::Vector2d o_ref = control::TaskPriorityController::OrientationOfVector(normal, p[5]);
    std::string state = holding ? std::string("holding:") + (runtime.holding() ? runtime.hold_reason() : out.reason)
                                : (out.automatic ? "automatic" : "engaged");
    for (char& c : state) {
      if (c == ',' || c == '\n') c = ';';
    }
    log << std::to_string(t);
    for (int i = 0; i < n; ++i) {
      std::snprintf(line, sizeof line, ",%.6f", q[i]);
      log << line;
    }
    std::snprintf(line, sizeof line,
                  ",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,", p[0], p[1],
                  p[2], p[3], p[4], p[5], out.p_ref_used[0], out.p_ref_used[1], out.p_ref_used[2], o_ref.x(), o_ref.y(), d,
                  normal.x(), normal.y(), normal.z(), out.phi_d, (out.flags & AVT_CONTROLLER_OUTPUT_APPROACH_ACTIVE) ? 1 : 0);
    log << line;
    if (have_force) {
      // the pressing force: the tool pushes the surface along n
      const double force_normal = -contact_B.dot(normal);
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,%.4f,", contact_B.x(), contact_B.y(), contact_B.z(),
                    force_normal);
      summary.max_force_n = std::max(summary.max_force_n, force_normal);
    } else {
      std::snprintf(line, sizeof line, ",,,,");
    }
    log << line;
    if (haptic && sup.feedback) {
      const Eigen::Vector3d& f = haptic_out.coupling.applied;
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,", f.x(), f.y(), f.z());
      summary.max_haptic_n = std::max(summary.max_haptic_n, f.cwiseAbs().maxCoeff());
    } else {
      std::snprintf(line, sizeof line, ",,,");
    }
    log << line;
    // the commanded joint acceleration after each level of Eqs. (5)-(6), as a norm (rad/s^2)
    double level_norm[3] = {0.0, 0.0, 0.0};
    for (int level = 0; level < 3; ++level) {
      for (int i = 0; i < n; ++i) level_norm[level] += out.q_ddot_level[level][i] * out.q_ddot_level[level][i];
    }
    std::snprintf(line, sizeof line, "%.5f,%.5f,%.5f,%s,%s,%.5f,", std::sqrt(level_norm[0]), std::sqrt(level_norm[1]),
                  std::sqrt(level_norm[2]), state.c_str(), safety::StateName(sup.state), tool_v.norm());
    log << line;
    if (has_operator && have_received) {
      std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,", received.stylus.x(), received.stylus.y(), received.stylus.z());
    } else {
      std::snprintf(line, sizeof line, ",,,");
    }
    log << line;
    if (haptic) {
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,%.6f,", haptic_out.force.x(), haptic_out.force.y(),
                    haptic_out.force.z(), haptic_out.penetration);
      summary.max_wall_penetration_m = std::max(summary.max_wall_penetration_m, haptic_out.penetration);
    } else {
      std::snprintf(line, sizeof line, ",,,,");
    }
    log << line;
    if (live_vision.enabled()) {
      std::snprintf(line, sizeof line, "%d,%.5f\n", live_vision.intrusion() ? 1 : 0, live_vision.fit_median());
    } else {
      std::snprintf(line, sizeof line, ",\n");
    }
    log << line;
    ++summary.rows;
    if (options.on_period) {
      CellFrameState frame;
      frame.t = t;
      frame.joints = n;
      for (int i = 0; i < n; ++i) frame.q[static_cast<size_t>(i)] = q[i];
      frame.tool = tool;
      frame.indicator = static_cast<int>(sup.state);
      frame.has_stylus = has_operator && have_received;
      frame.stylus = received.stylus;
      frame.d = d;
      frame.phi_d = out.phi_d;
      frame.force = have_force ? -contact_B.dot(normal) : 0.0;
      frame.device_force = haptic_out.force;
      frame.reason = sup.reason;
      frame.holding = holding;
      frame.intrusion = live_vision.intrusion();
      options.on_period(frame);
    }
    if (holding) summary.holding_s += runtime.controller_period_s();
    if (!holding && out.automatic) summary.automatic_s += runtime.controller_period_s();
  }
  live_vision.Finish();
  runtime.Deactivate();
  summary.simulated_s = runtime.time_s();
  summary.dropped_frame_sets = live_vision.dropped_frame_sets();
  summary.X_BW_vision = live_vision.enabled() ? live_vision.X_BW() : X_BW_nominal;
  if (live_vision.enabled()) {
    const LiveVisionStats& vs = live_vision.stats();
    summary.registrations = vs.registrations;
    summary.first_registration_s = vs.first_registration_s;
    summary.registration_wall_s = vs.last_registration_wall_s;
    summary.degraded_fit_checks = vs.degraded_checks;
    summary.first_degraded_s = vs.first_degraded_s;
    summary.intrusion_frames = vs.intrusion_frames;
    summary.checked_frames = vs.checked_frames;
    summary.first_intrusion_s = vs.first_intrusion_s;
    summary.largest_unexplained_cluster = vs.largest_cluster;
    summary.max_check_wall_s = vs.max_check_wall_s;
    if (vs.registrations > 0) {  // against the truth (the simulation knows it)
      const Eigen::Isometry3d truth = scene.WorkpieceAt(summary.simulated_s);
      double worst = 0.0;
      for (const auto& v : live_vision.cell_vision().workpiece().positions) {
        worst = std::max(worst, (summary.X_BW_vision * v.cast<double>() - truth * v.cast<double>()).norm());
      }
      summary.registration_error_m = worst;
      summary.registration_error_rad = Eigen::AngleAxisd(summary.X_BW_vision.linear().transpose() * truth.linear()).angle();
    }
  }
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace avt::app
