#include "avt/record/session_recorder.h"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "avt/mcap/cdr.h"

static_assert(sizeof(avt::render::CloudPoint) == 16, "a cloud point is 4 float32: x y z distance");

namespace avt::record {

using mcap::CdrReader;
using mcap::CdrWriter;

namespace {

const char* const kSep = "================================================================================\n";

std::string WithDeps(const std::string& main, const std::vector<std::string>& deps);

const std::map<std::string, std::string>& Definitions() {
  static const std::map<std::string, std::string> defs = [] {
    std::map<std::string, std::string> d;
    d["builtin_interfaces/Time"] = "int32 sec\nuint32 nanosec\n";
    d["std_msgs/Header"] = "builtin_interfaces/Time stamp\nstring frame_id\n";
    d["geometry_msgs/Vector3"] = "float64 x\nfloat64 y\nfloat64 z\n";
    d["geometry_msgs/Point"] = "float64 x\nfloat64 y\nfloat64 z\n";
    d["geometry_msgs/Quaternion"] = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
    d["geometry_msgs/Pose"] = "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n";
    d["geometry_msgs/Transform"] = "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n";
    d["geometry_msgs/TransformStamped"] = "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n";
    d["geometry_msgs/Wrench"] = "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n";
    d["sensor_msgs/msg/JointState"] =
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n";
    d["sensor_msgs/PointField"] =
        "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\n"
        "uint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n";
    d["sensor_msgs/msg/PointCloud2"] =
        "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\nbool is_bigendian\n"
        "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n";
    d["tf2_msgs/msg/TFMessage"] = "geometry_msgs/TransformStamped[] transforms\n";
    d["std_msgs/ColorRGBA"] = "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n";
    d["builtin_interfaces/Duration"] = "int32 sec\nuint32 nanosec\n";
    // Humble's Marker (Iron added textures and mesh files after mesh_resource; a reader takes the
    // definition written here)
    d["visualization_msgs/Marker"] =
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\n"
        "int32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\n"
        "int32 TRIANGLE_LIST=11\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n"
        "geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\n"
        "bool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring text\n"
        "string mesh_resource\nbool mesh_use_embedded_materials\n";
    d["visualization_msgs/msg/MarkerArray"] = "visualization_msgs/Marker[] markers\n";
    d["geometry_msgs/msg/PoseStamped"] = "std_msgs/Header header\ngeometry_msgs/Pose pose\n";
    d["geometry_msgs/msg/PointStamped"] = "std_msgs/Header header\ngeometry_msgs/Point point\n";
    d["geometry_msgs/msg/WrenchStamped"] = "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n";
    d["rcl_interfaces/msg/Log"] =
        "uint8 DEBUG=10\nuint8 INFO=20\nuint8 WARN=30\nuint8 ERROR=40\nuint8 FATAL=50\n"
        "builtin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\nstring function\nuint32 line\n";
    d["avteleop_msgs/msg/PeriodState"] =
        "# One control period of the robot site: a row of the run's CSV log (docs/CONFIG.md)\n"
        "float64 t              # s, the run's time\n"
        "float64[] q            # rad\n"
        "float64[6] pose        # the tool: x y z (m) roll pitch yaw (rad) in the base frame\n"
        "float64[3] p_ref       # the reference the controller used\n"
        "float64[2] o_ref       # roll, pitch the controller aligns the tool to\n"
        "float64 d              # m, the distance to the workpiece along the tool axis\n"
        "float64[3] normal      # the surface normal there\n"
        "float64 phi_d\n"
        "bool approach_active\n"
        "bool has_force\n"
        "float64[3] force       # N, the compensated F/T in the base frame\n"
        "float64[3] torque      # N m\n"
        "float64 force_normal   # N, the pressing force along -n\n"
        "bool has_haptic_force\n"
        "float64[3] haptic_force\n"
        "float64[3] level_norm  # rad/s^2, |q_ddot| after each priority level\n"
        "string state           # engaged, automatic or holding:<reason>\n"
        "uint8 indicator        # 0 far 1 near 2 engaged 3 collision 4 retreat 5 stopped\n"
        "string indicator_name\n"
        "float64 tool_speed     # m/s\n"
        "bool has_stylus\n"
        "float64[3] stylus\n"
        "bool has_device\n"
        "float64[3] device_force\n"
        "float64 wall_penetration\n"
        "bool has_vision\n"
        "bool intrusion\n"
        "float64 fit_median\n"
        "# beyond the CSV's columns (recordings before these fields end at fit_median)\n"
        "bool deadman           # the operator's deadman as the robot's site received it\n"
        "bool has_raw_wrench\n"
        "float64[3] raw_force   # N, the F/T sensor's reading in its own frame, before compensation\n"
        "float64[3] raw_torque  # N m\n"
        "# (recordings before these fields end at raw_torque)\n"
        "float64[7] workpiece   # X_BW where vision has it: x y z (m), quaternion w x y z\n"
        "uint64 workpiece_version  # changes with each registration\n";
    return d;
  }();
  return defs;
}

// The dependencies each top-level type needs, in the order ROS 2's bags list them
const std::map<std::string, std::vector<std::string>>& Dependencies() {
  static const std::map<std::string, std::vector<std::string>> deps = {
      {"sensor_msgs/msg/JointState", {"std_msgs/Header", "builtin_interfaces/Time"}},
      {"tf2_msgs/msg/TFMessage",
       {"geometry_msgs/TransformStamped", "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Transform",
        "geometry_msgs/Vector3", "geometry_msgs/Quaternion"}},
      {"geometry_msgs/msg/PoseStamped",
       {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Pose", "geometry_msgs/Point",
        "geometry_msgs/Quaternion"}},
      {"geometry_msgs/msg/PointStamped", {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Point"}},
      {"geometry_msgs/msg/WrenchStamped",
       {"std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Wrench", "geometry_msgs/Vector3"}},
      {"rcl_interfaces/msg/Log", {"builtin_interfaces/Time"}},
      {"sensor_msgs/msg/PointCloud2", {"std_msgs/Header", "builtin_interfaces/Time", "sensor_msgs/PointField"}},
      {"avteleop_msgs/msg/PeriodState", {}},
      {"visualization_msgs/msg/MarkerArray",
       {"visualization_msgs/Marker", "std_msgs/Header", "builtin_interfaces/Time", "geometry_msgs/Pose",
        "geometry_msgs/Point", "geometry_msgs/Quaternion", "geometry_msgs/Vector3", "std_msgs/ColorRGBA",
        "builtin_interfaces/Duration"}},
  };
  return deps;
}

std::string WithDeps(const std::string& main, const std::vector<std::string>& deps) {
  std::string text = Definitions().at(main);
  for (const auto& dep : deps) text += kSep + ("MSG: " + dep + "\n") + Definitions().at(dep);
  return text;
}

void Header(CdrWriter* w, double t, const std::string& frame) {
  w->Time(t);
  w->String(frame);
}

Eigen::Quaterniond Rpy(double roll, double pitch, double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
}

// geometry_msgs Point/Vector3 then Quaternion: a rigid transform as a Transform or a Pose
void PutIsometry(CdrWriter* w, const Eigen::Isometry3d& X) {
  const Eigen::Vector3d p = X.translation();
  const Eigen::Quaterniond q(X.linear());
  w->F64(p.x());
  w->F64(p.y());
  w->F64(p.z());
  w->F64(q.x());
  w->F64(q.y());
  w->F64(q.z());
  w->F64(q.w());
}

// the same for the tool's pose (x y z, and its orientation as a quaternion)
void PutPose(CdrWriter* w, const std::array<double, 6>& pose, const Eigen::Quaterniond& q) {
  w->F64Array(pose.data(), 3);
  w->F64(q.x());
  w->F64(q.y());
  w->F64(q.z());
  w->F64(q.w());
}

std::string ReadFile(const std::filesystem::path& p, bool* ok) {
  std::ifstream in(p, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string Ros2Definition(const std::string& type) { return WithDeps(type, Dependencies().at(type)); }

std::vector<uint8_t> EncodePeriodState(const cell::PeriodRecord& r) {
  CdrWriter w;
  w.F64(r.t);
  w.F64Sequence(r.q.data(), static_cast<size_t>(std::max(0, std::min(r.joints, static_cast<int>(r.q.size())))));
  w.F64Array(r.pose.data(), 6);
  w.F64Array(r.p_ref.data(), 3);
  w.F64Array(r.o_ref.data(), 2);
  w.F64(r.d);
  w.F64Array(r.normal.data(), 3);
  w.F64(r.phi_d);
  w.Bool(r.approach_active);
  w.Bool(r.has_force);
  w.F64Array(r.force.data(), 3);
  w.F64Array(r.torque.data(), 3);
  w.F64(r.force_normal);
  w.Bool(r.has_haptic_force);
  w.F64Array(r.haptic_force.data(), 3);
  w.F64Array(r.level_norm.data(), 3);
  w.String(r.state);
  w.U8(static_cast<uint8_t>(r.indicator));
  w.String(safety::StateName(r.indicator));
  w.F64(r.tool_speed);
  w.Bool(r.has_stylus);
  w.F64Array(r.stylus.data(), 3);
  w.Bool(r.has_device);
  w.F64Array(r.device_force.data(), 3);
  w.F64(r.wall_penetration);
  w.Bool(r.has_vision);
  w.Bool(r.intrusion);
  w.F64(r.fit_median);
  w.Bool(r.deadman);
  w.Bool(r.has_raw_wrench);
  w.F64Array(r.raw_force.data(), 3);
  w.F64Array(r.raw_torque.data(), 3);
  w.F64Array(r.workpiece.data(), 7);
  w.U64(r.workpiece_version);
  return w.bytes();
}

bool DecodePeriodState(const uint8_t* data, size_t size, cell::PeriodRecord* out) {
  CdrReader c(data, size);
  cell::PeriodRecord r;
  r.t = c.F64();
  const auto q = c.F64Sequence(AVT_MAX_JOINTS);
  r.joints = static_cast<int>(q.size());
  for (size_t i = 0; i < q.size(); ++i) r.q[i] = q[i];
  c.F64Array(r.pose.data(), 6);
  c.F64Array(r.p_ref.data(), 3);
  c.F64Array(r.o_ref.data(), 2);
  r.d = c.F64();
  c.F64Array(r.normal.data(), 3);
  r.phi_d = c.F64();
  r.approach_active = c.Bool();
  r.has_force = c.Bool();
  c.F64Array(r.force.data(), 3);
  c.F64Array(r.torque.data(), 3);
  r.force_normal = c.F64();
  r.has_haptic_force = c.Bool();
  c.F64Array(r.haptic_force.data(), 3);
  c.F64Array(r.level_norm.data(), 3);
  const std::string state = c.String();
  cell::SetRecordState(&r, state.c_str(), nullptr);
  const uint8_t indicator = c.U8();
  if (indicator > static_cast<uint8_t>(safety::State::kStopped)) return false;
  r.indicator = static_cast<safety::State>(indicator);
  c.String();
  r.tool_speed = c.F64();
  r.has_stylus = c.Bool();
  c.F64Array(r.stylus.data(), 3);
  r.has_device = c.Bool();
  c.F64Array(r.device_force.data(), 3);
  r.wall_penetration = c.F64();
  r.has_vision = c.Bool();
  r.intrusion = c.Bool();
  r.fit_median = c.F64();
  if (c.ok() && !c.AtEnd()) {  // a recording with the fields beyond the CSV's
    r.deadman = c.Bool();
    r.has_raw_wrench = c.Bool();
    c.F64Array(r.raw_force.data(), 3);
    c.F64Array(r.raw_torque.data(), 3);
  }
  if (c.ok() && !c.AtEnd()) {  // with the workpiece's pose (the treatment map's)
    c.F64Array(r.workpiece.data(), 7);
    r.workpiece_version = c.U64();
  }
  if (!c.ok()) return false;
  *out = r;
  return true;
}

bool SessionRecorder::Open(const std::filesystem::path& file, const SessionInfo& info, std::string* error) {
  info_ = info;
  if (!writer_.Open(file, info.options)) {
    *error = writer_.error();
    return false;
  }
  auto channel = [&](const std::string& type, const std::string& topic) {
    const uint16_t schema = writer_.AddSchema(type, "ros2msg", Ros2Definition(type));
    return writer_.AddChannel(schema, topic, "cdr");
  };
  joints_ = channel("sensor_msgs/msg/JointState", "/avteleop/joint_states");
  tf_ = channel("tf2_msgs/msg/TFMessage", "/tf");
  pose_ = channel("geometry_msgs/msg/PoseStamped", "/avteleop/tool_pose");
  reference_ = channel("geometry_msgs/msg/PointStamped", "/avteleop/reference");
  if (info.has_wrench) wrench_ = channel("geometry_msgs/msg/WrenchStamped", "/avteleop/wrench");
  if (info.has_wrench) wrench_raw_ = channel("geometry_msgs/msg/WrenchStamped", "/avteleop/wrench_raw");
  period_ = channel("avteleop_msgs/msg/PeriodState", "/avteleop/period");
  events_ = channel("rcl_interfaces/msg/Log", "/avteleop/events");
  if (info.cloud) cloud_ = channel("sensor_msgs/msg/PointCloud2", "/avteleop/cloud");
  if (!info.scene.empty()) scene_ = channel("visualization_msgs/msg/MarkerArray", "/avteleop/scene");
  const auto now_ns = static_cast<uint64_t>(info.start_epoch_s * 1e9);
  for (const auto& path : info.attachments) {
    bool ok = false;
    const std::string text = ReadFile(path, &ok);
    if (!ok) continue;
    writer_.Attach(path.filename().string(), "application/toml", text, now_ns, now_ns);
  }
  if (!info.metadata.empty()) writer_.AddMetadata("avteleop", info.metadata);
  if (writer_.failed()) {
    *error = writer_.error();
    return false;
  }
  PutScene();  // a disk that fills with it stops the recording as any later write would, not the run
  return true;
}

// The scene once, at t = 0: a TRIANGLE_LIST marker per mesh, frame-locked to its frame (Foxglove
// and RViz draw the robot's with its links as /tf moves them; they keep a marker of lifetime 0)
void SessionRecorder::PutScene() {
  if (!scene_) return;
  CdrWriter w;
  w.U32(static_cast<uint32_t>(info_.scene.size()));
  int32_t id = 0;
  for (const SceneMesh& m : info_.scene) {
    Header(&w, info_.start_epoch_s, m.frame);
    w.String(m.name);
    w.I32(id++);
    w.I32(11);  // TRIANGLE_LIST
    w.I32(0);   // ADD
    PutIsometry(&w, m.X_FM);
    w.F64(1.0);
    w.F64(1.0);
    w.F64(1.0);
    for (float c : m.rgba) w.F32(c);
    w.I32(0);  // lifetime: forever
    w.U32(0);
    w.Bool(m.frame != info_.base_frame);
    w.U32(static_cast<uint32_t>(m.vertices.size()));
    for (const Eigen::Vector3f& v : m.vertices) {
      w.F64(v.x());
      w.F64(v.y());
      w.F64(v.z());
    }
    w.U32(0);  // colors: the marker's
    w.String("");
    w.String("");
    w.Bool(false);
  }
  Put(scene_, 0.0, w.bytes());
}

void SessionRecorder::Put(uint16_t channel, double t, const std::vector<uint8_t>& bytes) {
  if (closed_ || channel == 0) return;
  if (writer_.failed()) {
    ++dropped_;
    return;
  }
  const auto ns = static_cast<uint64_t>(std::llround((info_.start_epoch_s + std::max(0.0, t)) * 1e9));
  if (!writer_.Write(channel, ns, ns, bytes.data(), bytes.size()) && writer_.failed()) {
    ++dropped_;
    if (!announced_) {
      announced_ = true;
      std::fprintf(stderr,
                   "[avteleop] error: the recording stopped: %s; the run goes on (what was written before is in "
                   "the file: `avteleop recover` makes it whole)\n",
                   writer_.error().c_str());
    }
  }
}

void SessionRecorder::OnRecord(const cell::PeriodRecord& r) {
  const double stamp = info_.start_epoch_s + r.t;
  const size_t n = static_cast<size_t>(std::max(0, std::min(r.joints, static_cast<int>(r.q.size()))));
  {
    CdrWriter w;
    Header(&w, stamp, info_.base_frame);
    w.U32(static_cast<uint32_t>(n));
    for (size_t i = 0; i < n; ++i) {
      w.String(i < info_.joint_names.size() ? info_.joint_names[i] : "q" + std::to_string(i + 1));
    }
    w.F64Sequence(r.q.data(), n);
    w.U32(0);  // velocity: not in the period's record
    w.U32(0);  // effort
    Put(joints_, r.t, w.bytes());
  }
  const Eigen::Quaterniond q = Rpy(r.pose[3], r.pose[4], r.pose[5]);
  {  // the tool every period; the robot's link frames (the scene's) every scene_tf_every
    const bool links = scene_ && info_.moving_poses && !info_.moving_frames.empty() &&
                       records_ % static_cast<uint64_t>(std::max(1, info_.scene_tf_every)) == 0;
    if (links) info_.moving_poses(r, &moving_);
    const size_t n_links = links ? std::min(moving_.size(), info_.moving_frames.size()) : 0;
    CdrWriter w;
    w.U32(static_cast<uint32_t>(1 + n_links));
    Header(&w, stamp, info_.base_frame);
    w.String(info_.tool_frame);
    PutPose(&w, r.pose, q);
    for (size_t i = 0; i < n_links; ++i) {
      Header(&w, stamp, info_.base_frame);
      w.String(info_.moving_frames[i]);
      PutIsometry(&w, moving_[i]);
    }
    Put(tf_, r.t, w.bytes());
  }
  ++records_;
  {
    CdrWriter w;
    Header(&w, stamp, info_.base_frame);
    PutPose(&w, r.pose, q);
    Put(pose_, r.t, w.bytes());
  }
  {
    CdrWriter w;
    Header(&w, stamp, info_.base_frame);
    w.F64Array(r.p_ref.data(), 3);
    Put(reference_, r.t, w.bytes());
  }
  auto wrench = [&](uint16_t channel, const std::string& frame, const std::array<double, 3>& force,
                    const std::array<double, 3>& torque) {
    CdrWriter w;
    Header(&w, stamp, frame);
    w.F64Array(force.data(), 3);
    w.F64Array(torque.data(), 3);
    Put(channel, r.t, w.bytes());
  };
  if (r.has_force && wrench_) wrench(wrench_, info_.base_frame, r.force, r.torque);
  if (r.has_raw_wrench && wrench_raw_) wrench(wrench_raw_, info_.sensor_frame, r.raw_force, r.raw_torque);  // as the sensor gave it
  Put(period_, r.t, EncodePeriodState(r));
}

void SessionRecorder::OnEvent(const cell::JournalEvent& e) {
  CdrWriter w;
  w.Time(info_.start_epoch_s + e.t);
  std::string text;
  uint8_t level = 20;
  std::string name;
  if (e.kind == cell::JournalEvent::Kind::kTransition) {
    name = "supervisor";
    text = std::string(safety::StateName(e.from)) + " -> " + safety::StateName(e.to);
    if (e.text[0]) text += std::string(" (") + e.text + ")";
    level = e.to == safety::State::kCollision || e.to == safety::State::kStopped ? 30 : 20;
  } else {
    name = e.source;
    text = e.text;
    static const uint8_t kLevels[] = {10, 20, 30, 40};
    level = kLevels[std::min<int>(static_cast<int>(e.severity), 3)];
  }
  w.U8(level);
  w.String(name);
  w.String(text);
  w.String("");
  w.String("");
  w.U32(0);
  Put(events_, e.t, w.bytes());
}

void SessionRecorder::PutCloud() {
  if (!info_.cloud || !info_.cloud->Take()) return;
  const cell::StampedCloud& c = info_.cloud->Read();
  if (c.t - last_cloud_t_ < 1.0 / std::max(1e-3, info_.cloud_hz) - 1e-9 || c.points.empty()) return;
  last_cloud_t_ = c.t;
  const size_t stride = (c.points.size() + info_.cloud_points - 1) / std::max<size_t>(1, info_.cloud_points);
  const uint32_t n = static_cast<uint32_t>((c.points.size() + stride - 1) / stride);
  CdrWriter w;
  Header(&w, info_.start_epoch_s + c.t, info_.base_frame);
  w.U32(1);  // height: unordered
  w.U32(n);  // width
  w.U32(4);  // fields
  const char* names[] = {"x", "y", "z", "distance"};
  for (uint32_t k = 0; k < 4; ++k) {
    w.String(names[k]);
    w.U32(4 * k);
    w.U8(7);  // FLOAT32
    w.U32(1);
  }
  w.Bool(false);
  w.U32(16);
  w.U32(16 * n);
  w.U32(16 * n);
  std::vector<uint8_t> data(16 * static_cast<size_t>(n));
  size_t at = 0;
  for (size_t i = 0; i < c.points.size(); i += stride, at += 16) std::memcpy(data.data() + at, &c.points[i], 16);
  w.Raw(data.data(), data.size());
  w.Bool(true);
  Put(cloud_, c.t, w.bytes());
  ++clouds_;
}

void SessionRecorder::OnDrained() {
  if (closed_) return;
  PutCloud();
  if (!writer_.failed()) writer_.Tick();
}

bool SessionRecorder::Close() {
  if (closed_) return !writer_.failed();
  closed_ = true;
  const bool ok = writer_.Close();
  if (!ok && !announced_) {
    announced_ = true;
    std::fprintf(stderr, "[avteleop] error: the recording stopped: %s\n", writer_.error().c_str());
  }
  return ok;
}

std::string SessionRecorder::Summary() const {
  char line[512];
  if (writer_.failed()) {
    std::snprintf(line, sizeof line, "recording %s stopped: %s; %llu messages after it dropped",
                  writer_.path().c_str(), writer_.error().c_str(), static_cast<unsigned long long>(dropped_));
  } else {
    const double mb = static_cast<double>(writer_.bytes_written()) / 1e6;
    const double raw = static_cast<double>(writer_.uncompressed_bytes()) / 1e6;
    std::snprintf(line, sizeof line,
                  "recording %s: %llu messages (%llu clouds) in %u chunks, %.2f MB (%.2f MB of messages before compression)",
                  writer_.path().c_str(), static_cast<unsigned long long>(writer_.message_count()),
                  static_cast<unsigned long long>(clouds_), writer_.chunk_count(), mb, raw);
  }
  return line;
}


}  // namespace avt::record
