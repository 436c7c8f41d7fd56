// The cell config: what is in the remote workspace and where (paper Fig. 1, remote side).
//
// A cell is one robot (a URDF, the base link and the tool link of its serial chain), the
// workpiece and optionally a table, each placed in the robot base frame B. Every key is
// documented in docs/CONFIG.md. Paths are relative to the config file's folder.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "avt/config/document.h"

namespace avt::config {

// A rigid placement X_BO of an object frame O in the robot base frame B: position in m and
// roll/pitch/yaw in rad with R = Rz(yaw) Ry(pitch) Rx(roll), the convention of Eq. (1).
struct Placement {
  std::array<double, 3> xyz{};  // m
  std::array<double, 3> rpy{};  // rad
};

struct RobotConfig {
  std::filesystem::path urdf;
  std::string base_link;  // the chain starts here; the frame B of everything else
  std::string tip_link;   // the tool frame whose pose is p of Eq. (1)
  int joints = 0;         // expected number of moving joints; 0 accepts any chain
  std::vector<double> home;  // rad (m for prismatic joints); empty: mid-range of every joint
  // `[packages]`: NAME = "folder" for the URDF's package://NAME/... mesh URIs, searched before
  // ROS_PACKAGE_PATH (relative folders against the cell file's)
  std::vector<std::pair<std::string, std::filesystem::path>> packages;
};

struct MeshObjectConfig {
  std::filesystem::path mesh;
  Placement X_BO;
};

// The tool on the F/T sensor, for the compensation of its readings (paper Section 3.1: "a
// compensation of the values provided by the F/T sensor is required to obtain values near to zero
// when the tool is still and out of contact").
struct ToolConfig {
  std::string sensor_link;               // the URDF link of the sensor frame
  double mass = 0.0;                     // kg, of everything beyond the sensor
  std::array<double, 3> com{};           // m, its centre of mass in the sensor frame
  double tare_time = 0.5;                // s at the start (still, out of contact) to estimate the bias
};

// The operator's side (paper Sections 3.2, 6): how the stylus maps into the cell. `[teleop]`.
struct TeleopConfig {
  double scale = 2.0;                 // m in B per m at the stylus, at zoom 1
  bool has_anchor = false;            // else the device's origin maps to the tool's start
  std::array<double, 3> anchor{};     // m, B: where the device's origin maps
  std::array<double, 3> device_rpy{}; // rad: the device frame D in B (R_BD = Rz Ry Rx)
  double max_speed = 0.25;            // m/s: the reference's speed bound (the velocity reduction's 100 %)
  double speed_factor = 1.0;          // the velocity reduction at the start, in (0, 1]
  double zoom = 1.0;                  // the view's zoom at the start
  // Eq. (10) K_h (N/m), D_h (N s/m), A_h (N s^2/m) at the stylus: the paper's 4.5 and 0.1 read per
  // cm, its 0.02 per m (per cm, 2 N s^2/m, the closed loop is not stable: core/haptics/feedback.h)
  std::array<double, 3> gains{450.0, 10.0, 0.02};
  double max_force = 1.0;             // N per axis: Eq. (10)'s saturation (the paper's Touch)
  double wall_stiffness = 0.0;        // N/m: the virtual workpiece; 0 = the device's max stiffness
  bool wall = true;                   // the virtual workpiece is felt through the stylus
  bool passivity = true;              // the passivity observer/controller at the device port
  double link_delay = 0.0;            // s, one way: operator site <-> robot site (the two-site setup)
  int line = 0;
};

// The supervisor's thresholds (core/safety, docs/SAFETY.md). `[safety]`.
struct SafetyConfig {
  double engage_distance = 0.02;   // m
  double force_threshold = 20.0;   // N, the compensated F/T force that means a collision
  double retreat_epsilon = 0.001;  // m
  double release_ratio = 0.5;      // the collision ends below release_ratio x force_threshold
  double watchdog_periods = 1.5;   // a stream is late after this many of its periods
  double operator_link_period = 0.001;  // s: how often the operator site sends the stylus
  int line = 0;
};

// The vision system on the cell's depth cameras (core/vision, docs/VISION.md). `[vision]`.
struct VisionConfig {
  // the depth-camera instances whose fused cloud registers the workpiece (empty: all of them)
  std::vector<std::string> registration_cameras;
  bool register_at_start = true;   // register before the task (the robot holds until then)
  // the fit monitor: the RMS distance (m) of the cloud's points near the registered model beyond
  // which the fit has degraded (the workpiece moved): the robot holds and vision re-registers
  double refit_rms = 0.003;
  int refit_frames = 2;            // consecutive degraded frames before re-registering
  // the intrusion check (vision::IntrusionParams): unexplained points and the cluster size
  double explained_distance = 0.025;  // m
  int intrusion_points = 40;
  int cloud_stride = 2;            // pixels: every stride-th row and column goes into the check
  // pixels: every stride-th row and column of every camera is the cloud the operator sees, each
  // point coloured by the check's distance of its voxel; 0: the check's voxels themselves
  int display_stride = 1;
  bool intrusion_stop = false;     // a detected intrusion also stops the robot (held until clear)
  double intrusion_clear_s = 1.0;  // s without an intrusion before the stop may be re-armed
  int line = 0;
};

// One plugin instance of the cell: `[plugins.<name>]`.
struct PluginConfig {
  std::string name;       // the table's key: how logs and routes name the instance
  std::string plugin_id;  // descriptor id, e.g. "org.avteleop.sim.robot"
  double period_s = 0.01; // s, how often update() runs
  OpaqueTable params;     // handed to the plugin through avt.params/1
  int line = 0;
};

// The two sites' network link (`avteleop cell` / `avteleop station`, docs/DEPLOYMENT.md). Both
// sites read the same file.
struct LinkConfig {
  int domain = 0;                  // DDS domain, 0..232
  std::string interface = "lo";    // the network interface; "lo": this machine only
  std::vector<std::string> peers;  // unicast discovery addresses (default on "lo": 127.0.0.1)
  // s: the robot site stops when no command (or no stylus sample) came for this long — the
  // operator-link and stylus watchdogs over the network (the paper's budget: 50 ms stylus ->
  // robot); also the DDS deadline of the command and of the status
  double timeout = 0.05;
  // Mbit/s the cameras' cloud may take on the link (decimated to fit; the state goes first)
  double cloud_mbps = 16.0;
  // DDS Security: the folder `avteleop security init` made (relative: to this file); each site
  // takes its own credentials there (cell/, station/). "off" (`security_off`): a plain link, said
  // explicitly. Neither: plain on "lo" (a one-machine demo, warned at start), refused on any
  // other interface.
  std::filesystem::path security;
  bool security_off = false;
  int line = 0;
};

// The treatment map (core/treatment, docs/TREATMENT.md): what the pad has polished. `[treatment]`;
// on in every cell unless `enabled = false`. Ranges are checked where the map is made (the
// treatment module's ValidateParams), with this section's line.
struct TreatmentConfig {
  bool enabled = true;
  double pad_diameter = 0.029;  // m: the paper's disc
  double contact_force = 1.0;   // N pressing along the normal from which the pad is in contact
  double reach = 0.006;         // m along the tool axis from the TCP
  double element_size = 0.006;  // m
  double pass_gap = 0.2;        // s
  std::string quantity = "force_time";  // the target band's quantity: force_time, dwell, passes
  double target = 5.0;          // N s, s or passes
  double band = 0.2;            // within target x (1 +- band)
  // the area to treat: a closed polygon of x y z points in B at the workpiece's configured pose
  // (the workpiece's own frame from then on), or `area = "automatic"`: the controller's
  // automatic_path. Empty: the whole workpiece.
  std::vector<std::array<double, 3>> area_B;
  bool area_automatic = false;
  int line = 0;
};

struct CellConfig {
  std::filesystem::path source;  // the file this was read from
  std::string name;
  RobotConfig robot;
  MeshObjectConfig workpiece;
  std::optional<MeshObjectConfig> table;
  std::vector<PluginConfig> plugins;  // in file order
  std::optional<ToolConfig> tool;
  TeleopConfig teleop;
  SafetyConfig safety;
  VisionConfig vision;
  LinkConfig link;
  TreatmentConfig treatment;
};

// Reads and validates a cell config; throws avt::ConfigError naming the file, line and key.
CellConfig LoadCellConfig(const std::filesystem::path& file);

// The embedded default: the simulated KR6 R900 sixx polishing a car door, as in the paper.
// Found under $AVT_ASSETS_DIR when that is set, else in the source tree the binary was built from.
std::filesystem::path DefaultCellConfigPath();

}  // namespace avt::config
