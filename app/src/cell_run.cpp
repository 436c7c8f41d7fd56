// The main job on a cell: the wiring of the period pipeline (core/cell) for one process — the
// robot's site and the operator's site joined by the in-process link, the scenario's faults
// injected into the streams, the journal taking the records and messages off the loop.
#include "avt/app/cell_run.h"

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "avt/base/error.h"
#include "avt/cell/fault_injector.h"
#include "avt/cell/journal.h"
#include "avt/record/session_recorder.h"
#include "avt/base/version.h"
#include "avt/cell/link.h"
#include "avt/cell/operator_site.h"
#include "avt/cell/pipeline.h"
#include "avt/cell/robot_site.h"
#include "avt/cell/vision_runtime.h"
#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/rpy.h"
#include "avt/kinematics/visuals.h"
#include "avt/plugin_host/cell_runtime.h"
#ifdef AVT_HAVE_PCD
#include "avt/geometry/abi_pose.h"
#include "avt/pcd/pcd_io.h"
#include "avt/vision/abi_camera.h"
#endif
#include "avt/app/treatment_run.h"
#include "placement.h"
#include "scenario_scene.h"

namespace avt::app {

void ApplyScenario(const config::ScenarioConfig& scenario, CellRunOptions* options) {
  options->duration_s = scenario.duration;
  if (scenario.has_operator) options->operator_script = &scenario.operator_script;
  if (!scenario.faults.empty()) options->faults = &scenario.faults;
  if (scenario.misplaced) options->misplacement = &scenario.misplacement;
  if (!scenario.workpiece_moves.empty()) options->workpiece_moves = &scenario.workpiece_moves;
  if (!scenario.objects.empty()) options->objects = &scenario.objects;
}

namespace {

// The depth frames as the cameras gave them, to PCD files (simulated time only: file I/O).
class FrameRecorder {
 public:
  FrameRecorder(const plugin_host::CellRuntime& runtime, const std::filesystem::path& dir) : dir_(dir) {
#ifdef AVT_HAVE_PCD
    for (const auto& camera : runtime.depth_cameras()) {  // the calibration, converted once
      k_.push_back(vision::FromAbiIntrinsics(camera.intrinsics));
      X_BC_.push_back(geometry::FromAbiPose(camera.X_BC));
    }
#else
    (void)runtime;
    if (!dir.empty()) {
      throw ConfigError(dir.string(), "", "this build has no PCL I/O (libpcl-dev): it cannot record clouds");
    }
#endif
  }
  int Record(const plugin_host::CellRuntime& runtime) {
    int written = 0;
#ifdef AVT_HAVE_PCD
    const auto& cameras = runtime.depth_cameras();
    for (size_t i = 0; i < cameras.size() && !dir_.empty(); ++i) {
      if (!cameras[i].fresh) continue;
      char name[32];
      std::snprintf(name, sizeof name, "%06llu.pcd", static_cast<unsigned long long>(cameras[i].frame.sequence));
      pcd::WriteDepthFrame(dir_ / cameras[i].instance->name() / name, cameras[i].frame.depth_m, k_[i], X_BC_[i]);
      ++written;
    }
#else
    (void)runtime;
#endif
    return written;
  }

 private:
  std::filesystem::path dir_;
#ifdef AVT_HAVE_PCD
  std::vector<vision::CameraIntrinsics> k_;
  std::vector<Eigen::Isometry3d> X_BC_;
#endif
};

const char* SignalName(int signal) {
  switch (signal) {
    case SIGINT: return "SIGINT (Ctrl-C)";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

const char* SignalReason(int signal) {
  switch (signal) {
    case SIGINT: return "the run was interrupted (SIGINT): stopping the robot";
    case SIGTERM: return "the run was terminated (SIGTERM): stopping the robot";
    case SIGHUP: return "the terminal went away (SIGHUP): stopping the robot";
    default: return "the run was stopped by a signal: stopping the robot";
  }
}

}  // namespace

CellFrameState FrameFromRecord(const cell::PeriodRecord& r) {
  CellFrameState s;
  s.t = r.t;
  s.joints = std::min<int>(r.joints, static_cast<int>(s.q.size()));
  for (int i = 0; i < s.joints; ++i) s.q[static_cast<size_t>(i)] = r.q[static_cast<size_t>(i)];
  s.tool = Eigen::Vector3d(r.pose[0], r.pose[1], r.pose[2]);
  s.indicator = static_cast<int>(r.indicator);
  s.has_stylus = r.has_stylus;
  s.stylus = Eigen::Vector3d(r.stylus[0], r.stylus[1], r.stylus[2]);
  s.d = r.d;
  s.phi_d = r.phi_d;
  s.force = r.has_force ? r.force_normal : 0.0;
  s.device_force = Eigen::Vector3d(r.device_force[0], r.device_force[1], r.device_force[2]);
  // the supervisor's reason is in the record's state ("holding:<why>") while it holds the robot
  // after a stop; in the other states the GUI shows none
  const bool stopped = r.indicator == safety::State::kStopped || r.indicator == safety::State::kCollision;
  s.reason = stopped && std::strncmp(r.state, "holding:", 8) == 0 ? r.state + 8 : "";
  s.holding = std::strncmp(r.state, "holding", 7) == 0;
  s.intrusion = r.intrusion;
  s.workpiece = r.workpiece;
  s.workpiece_version = r.workpiece_version;
  return s;
}

// (a registration that moves the workpiece is in the events, not in the scene yet)
void AddRecordingScene(const config::CellConfig& cell, const kinematics::Chain& chain, record::SessionInfo* info) {
  auto soup = [](const geometry::Mesh& mesh, const Eigen::Vector3f& scale) {
    std::vector<Eigen::Vector3f> v;
    v.reserve(3 * mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
      for (int k = 0; k < 3; ++k) v.push_back(mesh.positions[t[static_cast<size_t>(k)]].cwiseProduct(scale));
    }
    return v;
  };
  auto visuals = std::make_shared<std::vector<kinematics::LinkVisual>>(
      kinematics::LoadVisuals(cell.robot.urdf, chain, kinematics::PackagePaths::WithEnvironment(cell.robot.packages)));
  for (size_t i = 0; i < visuals->size(); ++i) {
    const auto& v = (*visuals)[i];
    std::string frame = v.link;
    for (const auto& f : info->moving_frames) {
      if (f == frame) frame = v.link + "#" + std::to_string(i);  // a second visual on one link
    }
    info->moving_frames.push_back(frame);
    record::SceneMesh m;
    m.name = "robot/" + v.link;
    m.frame = frame;
    m.vertices = soup(geometry::LoadMesh(v.mesh), v.scale.cast<float>());
    m.rgba = v.rgba;
    info->scene.push_back(std::move(m));
  }
  auto fixed = [&](const std::string& name, const std::filesystem::path& file, const config::Placement& placement,
                   std::array<float, 4> rgba) {
    record::SceneMesh m;
    m.name = name;
    m.frame = info->base_frame;
    m.X_FM = ToIsometry(placement);
    m.vertices = soup(geometry::LoadMesh(file), Eigen::Vector3f::Ones());
    m.rgba = rgba;
    info->scene.push_back(std::move(m));
  };
  fixed("workpiece", cell.workpiece.mesh, cell.workpiece.X_BO, {175 / 255.0f, 185 / 255.0f, 200 / 255.0f, 1.0f});
  if (cell.table) fixed("table", cell.table->mesh, cell.table->X_BO, {120 / 255.0f, 105 / 255.0f, 90 / 255.0f, 1.0f});
  const int n = chain.num_joints();
  info->moving_poses = [visuals, chain, n](const cell::PeriodRecord& r, std::vector<Eigen::Isometry3d>* poses) {
    kinematics::JointVector q(n);
    for (int i = 0; i < n; ++i) q[i] = i < r.joints ? r.q[static_cast<size_t>(i)] : 0.0;
    kinematics::VisualPoses(chain, *visuals, q, poses);
  };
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
  std::optional<kinematics::Chain> sensor_chain;
  if (cell.tool) sensor_chain.emplace(kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.tool->sensor_link));
  const geometry::Mesh mesh = geometry::LoadMesh(cell.workpiece.mesh);
  geometry::MeshDistance workpiece(mesh);  // the model {d, n} is measured on, at the pose vision has
  workpiece.SetPose(X_BW_nominal);

  // the outputs, checked before any plugin starts (an empty path: no log — snapshots, the GUI)
  cell::StampedCloudExchange record_cloud;  // vision's clouds to the recording
  record::SessionRecorder session;          // outlives the journal's writer that feeds it
  cell::Journal journal;
  if (!log_file.empty() && !journal.OpenLog(log_file, chain.num_joints())) {
    throw ConfigError(log_file.string(), "", journal.log().error());
  }
  double now = 0.0;
  journal.SetClock(&now);

  const plugin_host::PluginRegistry registry;
  const bool robot_only = options.remote != nullptr;  // `avteleop cell`: the station is elsewhere
  if (robot_only && !options.realtime) {
    throw ConfigError(cell.source.string(), "link", "the robot's site alone runs on the wall clock (realtime)");
  }
  plugin_host::CellRuntime runtime(cell, registry, plugin_host::StderrLogSink, &scene,
                                   robot_only ? plugin_host::Site::kRobot : plugin_host::Site::kBoth, options.realtime);
  scene.SetClock(&runtime);
  // a tip link whose z axis is not the tool's approach axis: Eq. (1) would turn the wrong axis to
  // n. Judged at the home the plugins get ([robot] home, else mid-range: the robot model's).
  if (const plugin_host::RobotModel* robot = runtime.robot_model()) {
    kinematics::JointVector q(chain.num_joints());
    for (int i = 0; i < chain.num_joints(); ++i) q[i] = robot->model().home[i];
    const double angle = chain.ToolAxisAngle(q);
    if (std::isfinite(angle) && angle > 30.0 * M_PI / 180.0) {
      std::fprintf(stderr,
                   "[avteleop] warning: %s: robot.tip_link '%s': its z axis is %.0f deg from the axis of the last "
                   "joint '%s'. The controller keeps the tool's z axis along the surface normal (Eq. (1)): name the "
                   "link whose z axis points out of the tool (ROS-Industrial's tool0, not its flange; docs/CONFIG.md)\n",
                   cell.source.string().c_str(), cell.robot.tip_link.c_str(), angle * 180.0 / M_PI,
                   chain.joint(chain.num_joints() - 1).name.c_str());
    }
  }
  runtime.SetRtLog(&cell::Journal::RtLog, &journal);
  cell::VisionRuntime vision(cell, runtime, chain, X_BW_nominal, register_at_start, options.realtime, options.cloud_out);
  if (!options.record_file.empty()) {
    record::SessionInfo info;
    for (int i = 0; i < chain.num_joints(); ++i) info.joint_names.push_back(chain.joint(i).name);
    info.base_frame = cell.robot.base_link;
    info.tool_frame = cell.robot.tip_link;
    info.sensor_frame = cell.tool && !cell.tool->sensor_link.empty() ? cell.tool->sensor_link : cell.robot.tip_link;
    info.attachments = options.record_attachments;
    if (info.attachments.empty() && !cell.source.empty()) info.attachments.push_back(cell.source);
    info.start_epoch_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    info.has_wrench = runtime.has_wrench();
    if (vision.enabled()) {
      vision.SetCloudRecord(&record_cloud);
      info.cloud = &record_cloud;
    }
    info.metadata = {{"avteleop", AVT_VERSION_STRING}, {"cell", cell.name}, {"cell_file", cell.source.string()}};
    AddRecordingScene(cell, chain, &info);
    info.options.compression = options.record_compression == "none" ? "" : options.record_compression;
    std::string error;
    if (!session.Open(options.record_file, info, &error)) throw ConfigError(options.record_file.string(), "", error);
    journal.AddSink(&session);
  }
  std::optional<treatment::TreatmentMap> own_map;
  treatment::TreatmentMap* map = options.treatment;
  if (!map && nominal_cell.treatment.enabled) map = &own_map.emplace(mesh, TreatmentParamsOf(nominal_cell));
  if (map && !options.treatment_from.empty()) map->Load(options.treatment_from);
  TreatmentRecorder treatment_sink(map, options.treatment_out, options.treatment_file, options.realtime ? 30.0 : 0.0);
  if (map) journal.AddSink(&treatment_sink);
  FrameRecorder recorder(runtime, options.record_dir);
  if (options.misplacement && options.misplacement->registered && !vision.enabled()) {
    throw ConfigError(cell.source.string(), "plugins",
                      "the scenario's workpiece.registered = true needs depth cameras in the cell (avt.depth/1 plugins, "
                      "e.g. assets/cells/vision.toml) to register the workpiece from");
  }
  if (options.live && !robot_only && !runtime.has_haptic()) {
    throw ConfigError(cell.source.string(), "plugins", "the desktop stand-in drives a haptic device: the cell has none "
                                                       "(assets/cells/teleoperation.toml has the simulated stylus)");
  }

  // the two sites and the link between them
  const double dt = runtime.base_period_s();
  cell::FaultInjector faults(options.faults);
  cell::InProcessLink wire(cell.teleop.link_delay, dt);
  cell::FaultyLink link(robot_only ? options.remote : &wire, &faults);
  std::unique_ptr<cell::OperatorSite> operator_site;
  bool has_operator = true, watch_stylus = false;
  double stylus_period = dt;
  if (robot_only) {  // the station's stylus: the cell's haptic device, if it names one, at its period
    for (const auto& pc : cell.plugins) {
      if (plugin_host::PluginKind(registry, pc.plugin_id) == AVT_PLUGIN_KIND_HAPTIC) {
        watch_stylus = true;
        stylus_period = pc.period_s;
      }
    }
  } else {
    std::unique_ptr<geometry::MeshDistance> wall;
    if (cell.teleop.wall) {
      wall = std::make_unique<geometry::MeshDistance>(mesh);
      wall->SetPose(X_BW_nominal);
    }
    operator_site = std::make_unique<cell::OperatorSite>(cell.teleop, &runtime, options.operator_script, options.live,
                                                         std::move(wall), &link, &faults);
    has_operator = operator_site->has_operator();
    watch_stylus = operator_site->haptic();
    stylus_period = operator_site->stylus_period_s();
  }
  cell::RobotSite robot_site(cell, &runtime, chain, sensor_chain ? &*sensor_chain : nullptr, &workpiece, &vision, &link,
                             &faults, &journal, has_operator, watch_stylus, stylus_period,
                             robot_only ? options.link_timeout_s : 0.0);
  cell::CellPipeline pipeline(&runtime, &robot_site, operator_site.get(), &faults);
  if (robot_only && options.wait_for_operator) options.wait_for_operator();
  robot_site.Start();
  runtime.Activate();
  // the wall clock's pace from here: activation (cameras compile their shaders) is not time the
  // loop must catch up on
  const auto pace_start = std::chrono::steady_clock::now();
  if (options.realtime) journal.Start();  // the writer thread; in simulated time the loop drains

  CellRunSummary summary;
  summary.wall_clock = options.realtime;
  summary.loop_period_s = dt;
  double stop_requested_at = 0.0, rest_for = 0.0;
  const auto ticks = static_cast<uint64_t>(std::llround(options.duration_s / dt));
  for (uint64_t k = 0; k < ticks; ++k) {
    ++summary.loop_periods;
    if (options.realtime) {  // a period that starts more than one period late: the loop fell behind
      const auto due = pace_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(runtime.time_s()));
      const double late = std::chrono::duration<double>(std::chrono::steady_clock::now() - due).count();
      if (late > dt) {
        ++summary.late_periods;
        summary.max_lateness_s = std::max(summary.max_lateness_s, late);
      }
      std::this_thread::sleep_until(due);
    }
    if (options.live && options.live->stop.load()) break;
    if (options.stop_signal && *options.stop_signal && !summary.stopped_by_signal) {
      summary.stopped_by_signal = static_cast<int>(*options.stop_signal);
      stop_requested_at = runtime.time_s();
      robot_site.RequestStop(SignalReason(summary.stopped_by_signal));
    }
    if (summary.stopped_by_signal) {  // the controlled stop: until the tool rests, within the grace
      const double since = runtime.time_s() - stop_requested_at;
      const bool resting = robot_site.kinematics().valid && robot_site.kinematics().tool_v.norm() < 1e-3;
      rest_for = resting ? rest_for + dt : 0.0;
      if (rest_for >= 0.1 && summary.stop_rest_s < 0.0) summary.stop_rest_s = std::max(0.0, since + dt - rest_for);
      if (rest_for >= 0.1 || since >= kStopGraceS) break;
    }
    const bool sensed = pipeline.Begin();
    const double t = now = pipeline.time_s();
    if (sensed && !options.record_dir.empty()) summary.recorded_frames += recorder.Record(runtime);
    if (!pipeline.Finish()) continue;
    if (!options.realtime) journal.Drain();
    if (options.on_period) {
      CellFrameState frame = FrameFromRecord(robot_site.last_record());
      frame.t = t;
      // the live parts the robot site's record does not carry
      frame.device_force = operator_site ? operator_site->haptic_output().force : Eigen::Vector3d::Zero();
      frame.reason = robot_site.supervisor().output().reason;
      frame.holding = robot_site.holding();
      options.on_period(frame);
    }
  }
  vision.Finish();
  for (const auto& instance : runtime.instances()) {  // before Deactivate: a stopped one says why
    if (instance->state() == plugin_host::InstanceState::kStopped) {
      summary.stopped_instances.push_back(instance->name() + ": " + instance->stop_reason());
    }
    if (instance->ended()) summary.ended_instances.push_back(instance->name() + ": " + instance->stop_reason());
    for (size_t e = 0; e < plugin_host::kEntryCount; ++e) {
      const auto entry = static_cast<plugin_host::Entry>(e);
      const auto& timing = instance->timing(entry);
      if (timing.overruns == 0) continue;
      char text[200];
      std::snprintf(text, sizeof text, "%s: %llu %s over %.3f ms of %llu (max %.3f ms)", instance->name().c_str(),
                    static_cast<unsigned long long>(timing.overruns), plugin_host::EntryName(entry),
                    instance->period_s() * 1e3, static_cast<unsigned long long>(timing.calls), timing.max_s * 1e3);
      summary.overruns.push_back(text);
    }
  }
  runtime.Deactivate();
  if (summary.stopped_by_signal) {
    char why[160];
    std::snprintf(why, sizeof why, "# stopped at t = %.3f s by %s: the robot %s, every plugin deactivated",
                  stop_requested_at, SignalName(summary.stopped_by_signal),
                  summary.stop_rest_s >= 0.0 ? "brought to rest" : "still moving at the end of the grace period");
    journal.SetLastLine(why);
  }
  journal.Finish();
  if (!options.record_file.empty()) {
    session.Close();
    summary.record_summary = session.Summary();
    if (session.failed()) summary.record_error = session.error();
    summary.record_messages = session.messages();
    summary.record_bytes = session.bytes();
    summary.record_message_bytes = session.message_bytes();
    summary.record_dropped = session.dropped();
  }

  if (map) {
    summary.has_treatment = true;
    summary.treatment_has_area = map->has_area();
    summary.treatment = map->ComputeCoverage();
    summary.treatment_quantity = map->params().band_quantity;
    summary.treatment_target = map->params().target;
    summary.treatment_band = map->params().band;
    summary.treatment_max_force_time = map->MaxValue(treatment::Quantity::kForceTime);
    if (options.treatment_out) options.treatment_out->Publish(*map, true);
    if (!options.treatment_file.empty()) {
      if (treatment_sink.Save()) summary.treatment_file = options.treatment_file;
      else summary.treatment_error = treatment_sink.error();
    }
  }

  const cell::RobotSiteStats& rs = robot_site.stats();
  summary.log = log_file;
  if (journal.log().failed()) summary.log_error = journal.log().error();
  summary.log_rows = static_cast<int>(journal.log().rows());
  summary.rows = rs.rows;
  summary.min_distance_m = rs.min_distance_m < 1e299 ? rs.min_distance_m : std::numeric_limits<double>::infinity();
  summary.automatic_s = rs.automatic_s;
  summary.holding_s = rs.holding_s;
  summary.max_force_n = rs.max_force_n;
  summary.stops = rs.stops;
  summary.collisions = rs.collisions;
  summary.faults = rs.faults;
  summary.first_fault = rs.first_fault;
  summary.first_fault_s = rs.first_fault_s;
  if (operator_site) {
    summary.max_haptic_n = operator_site->stats().max_haptic_n;
    summary.max_wall_penetration_m = operator_site->stats().max_wall_penetration_m;
  }
  summary.simulated_s = runtime.time_s();
  summary.dropped_frame_sets = vision.dropped_frame_sets();
  summary.X_BW_vision = vision.enabled() ? vision.X_BW() : X_BW_nominal;
  if (vision.enabled()) {
    const cell::VisionRuntimeStats& vs = vision.stats();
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
      for (const auto& v : vision.cell_vision().workpiece().positions) {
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
