// The main job on a cell with plugins: the robot, the controller and the vision query run in closed
// loop in simulated time, headless, and every control period goes into a CSV log.
//
// Vision: {d, n} comes from the workpiece mesh at the pose vision uses (geometry::MeshDistance),
// computed from the robot's measured joints every base period. In a cell with depth cameras
// (avt.depth/1 plugins, e.g. assets/cells/vision.toml) that pose is the registered one: the
// cameras' frames are registered before the task and whenever the fit degrades, and every frame
// is checked for intrusions (core/cell vision_runtime.h); without cameras it is the configured pose.
// The operator is a script (scenario files) or absent: then the controller's automatic mode (its
// `automatic_path`) drives the tool, and without one the controller holds the robot.
#pragma once

#include <algorithm>
#include <csignal>
#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avt/cell/link.h"
#include "avt/cell/live_operator.h"
#include "avt/cell/vision_runtime.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "avt/kinematics/chain.h"
#include "avt/record/session_recorder.h"
#include "avt/render/renderer.h"
#include "avt/treatment/exchange.h"
#include "avt/treatment/treatment_map.h"

namespace avt::app {

// What the cell looks like at one control period (for the renderer and snapshots). Fixed size,
// trivially copyable apart from Eigen's vectors: filling it allocates nothing.
struct CellFrameState {
  double t = 0.0;
  std::array<double, 7> q{};             // rad, the first `joints`
  int joints = 0;
  void SetJoints(const std::vector<double>& values) {
    joints = static_cast<int>(std::min<size_t>(values.size(), q.size()));
    for (int i = 0; i < joints; ++i) q[static_cast<size_t>(i)] = values[static_cast<size_t>(i)];
  }
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();    // m, B
  int indicator = 0;                     // safety::State
  bool has_stylus = false;
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();  // m, B: the operator's reference at the robot's site
  double d = 0.0, phi_d = 0.0;            // m: {d, n}'s distance and the approach constraint
  double force = 0.0;                     // N: the compensated pressing force (0 without F/T)
  Eigen::Vector3d device_force = Eigen::Vector3d::Zero();  // N, D: what the stylus rendered
  const char* reason = "";                // why the supervisor stopped the robot (static text)
  bool holding = false;
  bool intrusion = false;                 // vision sees something unmodelled in the workspace
  // the workpiece where vision has it (X_BW: x y z, quaternion w x y z) and its version (0: the
  // configured pose, never registered)
  std::array<double, 7> workpiece{0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0};
  uint64_t workpiece_version = 0;
};

// The scene of one period's record (a run's, or a recording's: `avteleop replay`). `reason` is the
// record's own hold reason while the supervisor has stopped the robot, and stays valid while
// `record` does; `device_force` is the record's (the operator's site fills it).
CellFrameState FrameFromRecord(const cell::PeriodRecord& record);

using cell::CloudExchange;
using cell::LiveOperator;

struct CellRunOptions {
  double duration_s = 60.0;  // simulated seconds
  // the scripted operator at the stylus; none: no operator (the automatic mode, if any, drives)
  const config::OperatorScript* operator_script = nullptr;
  bool realtime = false;     // pace the run to the wall clock
  // the workpiece away from its nominal pose (the simulated devices see it there; vision only
  // through the cell's depth cameras, when it registers it)
  const config::WorkpieceMisplacement* misplacement = nullptr;
  const std::vector<config::WorkpieceMove>* workpiece_moves = nullptr;  // the workpiece bumped during the run
  const std::vector<config::SceneObject>* objects = nullptr;  // non-modelled things the cameras see
  const std::vector<config::Fault>* faults = nullptr;  // injected into the streams the run feeds
  // called once per control period, after the row is logged (on the cell's thread: keep it short
  // and allocation-free on the wall clock)
  std::function<void(const CellFrameState&)> on_period;
  // a person at the desktop instead of a script (the GUI): the cell's haptic device is moved by it
  LiveOperator* live = nullptr;
  // non-empty: every depth camera's frames are recorded to <record_dir>/<instance>/<sequence>.pcd
  // (organized PCD with the camera's pose, avt::pcd; org.avteleop.pcd replays them). Throws
  // avt::ConfigError when the build has no PCL I/O.
  std::filesystem::path record_dir;
  // where vision's checked clouds go (the GUI's cloud; null: nowhere). With `realtime`, vision runs
  // on its own thread (the cell's loop only copies the frames over).
  CloudExchange* cloud_out = nullptr;
  // Set (to the signal's number) by a signal handler: the run brings the robot to a controlled stop
  // (at most kStopGraceS more of cell time), deactivates every plugin, ends the log with a line
  // saying why, and returns with `stopped_by_signal` set. Null: not watched.
  const volatile std::sig_atomic_t* stop_signal = nullptr;
  // The robot's site alone (`avteleop cell`): the operator's commands come over `remote` (a network
  // link: core/link), the cell's haptic device runs at the station, and the run is on the wall
  // clock (`realtime` must be set). Null: the one-process run (both sites, the in-process link).
  cell::Link* remote = nullptr;
  double link_timeout_s = 0.0;  // the operator-link and stylus watchdogs over `remote` (RobotSite)
  // With `remote`: called before the plugins are activated; returns when the operator's site is
  // there (or throws, saying why it gave up).
  std::function<void()> wait_for_operator;
  // non-empty: the run recorded as MCAP (avt::record::SessionRecorder, docs/RECORDING.md), with
  // `record_attachments` (the cell and scenario files) in it
  std::filesystem::path record_file;
  std::vector<std::filesystem::path> record_attachments;
  std::string record_compression = "zstd";  // the chunks': "zstd", "lz4" or "none"
  // The treatment map (docs/TREATMENT.md), fed with every period off the loop. Null: the run makes
  // its own from the cell's [treatment] (none with `enabled = false`). Not owned; it must be of
  // this cell's workpiece.
  treatment::TreatmentMap* treatment = nullptr;
  treatment::MapExchange* treatment_out = nullptr;  // the map's values published for the GUI
  std::filesystem::path treatment_file;  // non-empty: the map saved there at the end (wall clock: every 30 s too)
  std::filesystem::path treatment_from;  // non-empty: the run continues this saved map
};

// The recording's scene (/avteleop/scene): the robot's visual meshes in frames named after their
// links (moved by /tf), the workpiece and the table at their configured poses.
void AddRecordingScene(const config::CellConfig& cell, const kinematics::Chain& chain, record::SessionInfo* info);

// How long a stopping run goes on for the robot to come to rest (s of cell time).
inline constexpr double kStopGraceS = 2.0;

struct CellRunSummary {
  double simulated_s = 0.0;
  double wall_s = 0.0;
  int rows = 0;
  double min_distance_m = 0.0;
  double automatic_s = 0.0;   // time the automatic mode drove the tool
  double holding_s = 0.0;     // time the controller held the robot
  double max_force_n = 0.0;   // N, the largest compensated pressing force (0 without an F/T sensor)
  double max_haptic_n = 0.0;  // N, the largest haptic force component of Eq. (10) (0 without an operator)
  double max_wall_penetration_m = 0.0;  // m at the stylus, into the virtual workpiece
  int stops = 0;              // times the supervisor stopped the robot (collisions, watchdogs, abort)
  double registration_error_m = -1.0;  // m from the truth at the end, when the run registered the workpiece (else < 0)
  double registration_error_rad = -1.0;
  Eigen::Isometry3d X_BW_vision = Eigen::Isometry3d::Identity();  // the workpiece pose {d, n} used at the end
  // the vision system on the cell's depth cameras (zeros/negatives without cameras)
  int registrations = 0;               // accepted
  double first_registration_s = -1.0;  // simulated s
  double registration_wall_s = 0.0;    // the last registration's wall time
  int degraded_fit_checks = 0;
  double first_degraded_s = -1.0;
  int intrusion_frames = 0, checked_frames = 0;
  double first_intrusion_s = -1.0;
  size_t largest_unexplained_cluster = 0;
  double max_check_wall_s = 0.0;       // the slowest intrusion check
  int recorded_frames = 0;             // depth frames written to options.record_dir
  uint64_t dropped_frame_sets = 0;     // frames that arrived while the vision thread was busy (realtime)
  int collisions = 0;
  // Faults: the supervisor's stops for a device or a link ("watchdog: ..."), and plugin instances
  // that stopped (an error, an overrun) — "name: why". A headless run with any exits non-zero
  // (avteleop run; --allow-faults, or a scenario's [[faults]], expects them).
  int faults = 0;
  std::string first_fault;
  double first_fault_s = -1.0;
  std::vector<std::string> stopped_instances;
  // instances whose stream ended normally (AVT_ENDED: a replay at its end) — "name: when"; not faults
  std::vector<std::string> ended_instances;
  // the real-time calls over their instance's period: "name: 3 update over 2.000 ms (max 4.1 ms)";
  // counted (in simulated time never acted on; on the wall clock a late plugin is stopped)
  std::vector<std::string> overruns;
  // --realtime: periods that started more than one period behind the wall clock, and the worst
  bool wall_clock = false;  // the run was paced (--realtime): calls timed in wall time
  uint64_t late_periods = 0;
  uint64_t loop_periods = 0;   // the loop's periods in all (base periods of the cell)
  double loop_period_s = 0.0;  // s, one of them
  double max_lateness_s = 0.0;
  std::filesystem::path log;
  int stopped_by_signal = 0;  // the signal that ended the run (0: it ran its duration)
  double stop_rest_s = -1.0;  // s from the request until the tool was at rest (< 1 mm/s), -1: not at rest
  int log_rows = 0;       // rows written to the log
  std::string log_error;  // non-empty: writing the log failed (the file and why); the run's exit code says so
  std::string record_summary;  // the recording's line (empty: not recorded)
  std::string record_error;    // non-empty: the recording stopped (the file and why); the robot was not affected
  uint64_t record_messages = 0, record_bytes = 0, record_message_bytes = 0, record_dropped = 0;
  // the treatment map at the end (has_treatment false: the cell has it off)
  bool has_treatment = false;
  bool treatment_has_area = false;       // [treatment] area (else the coverage is of the whole workpiece)
  treatment::Coverage treatment;
  treatment::Quantity treatment_quantity = treatment::Quantity::kForceTime;
  double treatment_target = 0.0, treatment_band = 0.0;
  double treatment_max_force_time = 0.0;  // N s, the most any element got
  std::filesystem::path treatment_file;  // where it was saved (empty: not saved)
  std::string treatment_error;           // non-empty: saving it failed (the file and why)
};

// Points `options` at what `scenario` says (the operator, the faults, the workpiece's placement
// and moves, the non-modelled objects); `scenario` must outlive the run.
void ApplyScenario(const config::ScenarioConfig& scenario, CellRunOptions* options);

CellRunSummary RunCell(const config::CellConfig& cell, const CellRunOptions& options,
                       const std::filesystem::path& log_file);

}  // namespace avt::app
