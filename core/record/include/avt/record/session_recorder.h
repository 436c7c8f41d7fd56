// A run recorded as MCAP (docs/RECORDING.md): what the journal takes off the loop — every period's
// record and every event — written by the journal's writer thread as ROS 2 messages (ros2msg
// schemas, CDR), so that Foxglove shows the 3-D tool frame, plots and the event log without plugins,
// and `avteleop report F.mcap` rebuilds the run's log from it.
//
// Channels (one message per control period unless said):
//   /avteleop/joint_states  sensor_msgs/msg/JointState      q of the robot
//   /tf                     tf2_msgs/msg/TFMessage           base frame -> tool (the tool's pose)
//   /avteleop/tool_pose     geometry_msgs/msg/PoseStamped
//   /avteleop/reference     geometry_msgs/msg/PointStamped   the operator's reference p_ref
//   /avteleop/wrench        geometry_msgs/msg/WrenchStamped  the compensated F/T (when the cell has one)
//   /avteleop/wrench_raw    geometry_msgs/msg/WrenchStamped  the sensor's reading before compensation, in
//                                                            its own frame (sensor_frame)
//   /avteleop/period        avteleop_msgs/msg/PeriodState    the whole period: {d, n}, the state and
//                                                            indicator, haptic force, stylus, ... (a CSV row,
//                                                            and the deadman and raw wrench beyond it)
//   /avteleop/events        rcl_interfaces/msg/Log           state transitions with their reasons, the
//                                                            host's and the plugins' messages (each event)
//   /avteleop/cloud         sensor_msgs/msg/PointCloud2      vision's checked cloud (x y z, and each point's
//                                                            distance to the model), decimated (cells with cameras)
//   /avteleop/scene         visualization_msgs/msg/MarkerArray  the robot's link meshes, the workpiece and the
//                                                            table as triangle lists, once at the start; the
//                                                            robot's in their link frames, which /tf moves
//                                                            (every scene_tf_every periods)
// Attachments: the cell and scenario files as run. Metadata "avteleop": version, plugins, cell.
//
// A write error (a full disk) stops the recording, loudly, once; the run and its CSV log go on,
// and every later message is counted as dropped. Nothing of this runs on the loop.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "avt/cell/journal.h"
#include "avt/cell/vision_runtime.h"
#include "avt/mcap/mcap.h"

#include <Eigen/Geometry>

namespace avt::record {

// One mesh of the scene: a triangle soup (three vertices a triangle, m) placed by X_FM in frame F.
struct SceneMesh {
  std::string name;   // the marker's namespace: "robot/<link>", "workpiece", "table"
  std::string frame;  // the base frame (fixed) or one of SessionInfo::moving_frames
  Eigen::Isometry3d X_FM = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> vertices;
  std::array<float, 4> rgba{0.7f, 0.7f, 0.7f, 1.0f};
};

struct SessionInfo {
  std::vector<std::string> joint_names;
  std::string base_frame = "base_link";
  std::string tool_frame = "tool";
  std::string sensor_frame = "ft_sensor";  // the F/T sensor's link (the raw wrench's frame)
  std::vector<std::filesystem::path> attachments;  // the cell and scenario files
  mcap::StringMap metadata;                              // version, plugins, ...
  double start_epoch_s = 0.0;                      // the wall clock at the run's t = 0 (the messages' time base)
  bool has_wrench = true;
  // vision's checked clouds (null: the cell has no cameras), at most cloud_hz a second and
  // cloud_points points each (every k-th point)
  cell::StampedCloudExchange* cloud = nullptr;
  double cloud_hz = 2.0;
  size_t cloud_points = 5000;
  // the scene (empty: no /avteleop/scene), and the frames that move with the robot: their poses in
  // the base frame at a period's joints, published on /tf every scene_tf_every periods
  std::vector<SceneMesh> scene;
  std::vector<std::string> moving_frames;
  std::function<void(const cell::PeriodRecord&, std::vector<Eigen::Isometry3d>*)> moving_poses;
  int scene_tf_every = 4;
  mcap::McapOptions options;
};

class SessionRecorder : public cell::JournalSink {
 public:
  // Creates the file, its schemas and channels, attachments and metadata; false with `error`.
  bool Open(const std::filesystem::path& file, const SessionInfo& info, std::string* error);
  // [the journal's writer]
  void OnRecord(const cell::PeriodRecord& record) override;
  void OnEvent(const cell::JournalEvent& event) override;
  void OnDrained() override;
  // Closes the file with its summary. [after the journal's Finish]
  bool Close();

  bool failed() const { return writer_.failed(); }
  const std::string& error() const { return writer_.error(); }
  uint64_t messages() const { return writer_.message_count(); }
  uint64_t dropped() const { return dropped_; }
  uint64_t clouds() const { return clouds_; }
  uint64_t bytes() const { return writer_.bytes_written(); }
  uint64_t message_bytes() const { return writer_.uncompressed_bytes(); }  // the chunks' records before compression
  // One line for the run's summary: the file, messages, chunks, sizes, or why it stopped.
  std::string Summary() const;

 private:
  void Put(uint16_t channel, double t, const std::vector<uint8_t>& bytes);
  mcap::McapWriter writer_;
  SessionInfo info_;
  void PutCloud();
  void PutScene();
  uint16_t joints_ = 0, tf_ = 0, pose_ = 0, reference_ = 0, wrench_ = 0, wrench_raw_ = 0, period_ = 0, events_ = 0, cloud_ = 0, scene_ = 0;
  uint64_t records_ = 0;
  std::vector<Eigen::Isometry3d> moving_;
  double last_cloud_t_ = -1e9;
  uint64_t clouds_ = 0;
  uint64_t dropped_ = 0;
  bool announced_ = false;
  bool closed_ = false;
};

// The /avteleop/period message of a record, and back (false when the bytes are not one).
std::vector<uint8_t> EncodePeriodState(const cell::PeriodRecord& record);
bool DecodePeriodState(const uint8_t* data, size_t size, cell::PeriodRecord* record);

// The run's CSV log rebuilt from a recording's /avteleop/period messages (for `avteleop report
// F.mcap`); false with `error`. A recording cut short gives what it holds (`note` says so).
bool RecordingToCsv(const std::filesystem::path& mcap, const std::filesystem::path& csv, std::string* error,
                    std::string* note);

// The ros2msg definitions of the recorder's types (the schemas' data), by type name.
std::string Ros2Definition(const std::string& type);

}  // namespace avt::record
