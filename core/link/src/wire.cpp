#include "wire.h"

#include <cmath>
#include <cstring>

namespace avt::link::wire {

namespace {

bool Finite3(const double* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
void Put(const Eigen::Vector3d& v, double* x, double* y, double* z) {
  *x = v.x();
  *y = v.y();
  *z = v.z();
}

}  // namespace

builtin_interfaces_msg_dds__Time_ Stamp(double wall_s) {
  builtin_interfaces_msg_dds__Time_ t{};
  if (!(wall_s >= 0.0) || wall_s > 2147483647.0) return t;
  const double sec = std::floor(wall_s);
  t.sec = static_cast<int32_t>(sec);
  t.nanosec = static_cast<uint32_t>(std::min(999999999.0, std::round((wall_s - sec) * 1e9)));
  return t;
}

void ToWire(const cell::OperatorCommand& in, uint64_t session, double wall_s, avteleop_msgs_msg_dds__OperatorCommand_* out) {
  out->header.stamp = Stamp(wall_s);
  // header.frame_id: set once by the owner of `out` (a constant string, never freed per message)
  out->session = session;
  out->counter = in.sequence;
  out->stamp_s = in.stamp_s;
  out->stylus_read = in.stylus_read;
  out->stylus_finite = in.stylus_finite;
  out->stylus_stamp_s = in.stylus_stamp_s;
  Put(in.stylus, &out->stylus.x, &out->stylus.y, &out->stylus.z);
  out->deadman = in.deadman;
  out->speed_factor = in.speed_factor;
  out->aborts = in.aborts;
  out->resets = in.resets;
  out->reregisters = in.reregisters;
}

void ToWire(const cell::CellFeedback& in, uint64_t session, double wall_s, avteleop_msgs_msg_dds__CellStatus_* out) {
  out->header.stamp = Stamp(wall_s);
  out->session = session;
  out->counter = in.sequence;
  out->stamp_s = in.stamp_s;
  out->state = static_cast<uint8_t>(in.state);
  out->feedback = in.feedback;
  out->d = in.d;
  out->tool_valid = in.tool.valid;
  out->tool_stamp_s = in.tool.stamp_s;
  Put(in.tool.p, &out->tool_position.x, &out->tool_position.y, &out->tool_position.z);
  Put(in.tool.v, &out->tool_velocity.x, &out->tool_velocity.y, &out->tool_velocity.z);
  Put(in.tool.a, &out->tool_acceleration.x, &out->tool_acceleration.y, &out->tool_acceleration.z);
  Put(in.force, &out->force.x, &out->force.y, &out->force.z);
  Put(in.X_BW.translation(), &out->workpiece.position.x, &out->workpiece.position.y, &out->workpiece.position.z);
  const Eigen::Quaterniond r(in.X_BW.linear());
  out->workpiece.orientation = {r.x(), r.y(), r.z(), r.w()};
  out->workpiece_version = in.workpiece_version;
  const int n = in.joints < 0 ? 0 : (in.joints > kMaxJoints ? kMaxJoints : in.joints);
  out->joints = static_cast<uint8_t>(n);
  for (int i = 0; i < kMaxJoints; ++i) out->q[i] = i < n ? in.q[static_cast<size_t>(i)] : 0.0;
  static_assert(sizeof out->reason >= sizeof in.reason, "the reason fits");
  std::memcpy(out->reason, in.reason, sizeof in.reason);
  out->reason[sizeof in.reason - 1] = '\0';
}

bool FromWire(const avteleop_msgs_msg_dds__OperatorCommand_& in, cell::OperatorCommand* out, const char** why) {
  const double stylus[3] = {in.stylus.x, in.stylus.y, in.stylus.z};
  if (!std::isfinite(in.stamp_s)) return *why = "stamp_s is not finite", false;
  if (in.stylus_read && in.stylus_finite && !(std::isfinite(in.stylus_stamp_s) && Finite3(stylus))) {
    return *why = "the stylus is said finite and is not", false;
  }
  if (!(in.speed_factor > 0.0 && in.speed_factor <= 1.0)) return *why = "speed_factor is outside (0, 1]", false;
  out->sequence = in.counter;
  out->stamp_s = in.stamp_s;
  out->stylus_read = in.stylus_read;
  out->stylus_finite = in.stylus_read && in.stylus_finite;
  out->stylus_stamp_s = std::isfinite(in.stylus_stamp_s) ? in.stylus_stamp_s : in.stamp_s;
  out->stylus = out->stylus_finite ? Eigen::Vector3d(stylus[0], stylus[1], stylus[2]) : Eigen::Vector3d::Zero();
  out->deadman = in.deadman;
  out->speed_factor = in.speed_factor;
  out->aborts = in.aborts;
  out->resets = in.resets;
  out->reregisters = in.reregisters;
  return true;
}

bool FromWire(const avteleop_msgs_msg_dds__CellStatus_& in, cell::CellFeedback* out, const char** why) {
  const double p[3] = {in.tool_position.x, in.tool_position.y, in.tool_position.z};
  const double v[3] = {in.tool_velocity.x, in.tool_velocity.y, in.tool_velocity.z};
  const double a[3] = {in.tool_acceleration.x, in.tool_acceleration.y, in.tool_acceleration.z};
  const double f[3] = {in.force.x, in.force.y, in.force.z};
  const double w[3] = {in.workpiece.position.x, in.workpiece.position.y, in.workpiece.position.z};
  const auto& o = in.workpiece.orientation;
  if (!std::isfinite(in.stamp_s) || !std::isfinite(in.tool_stamp_s)) return *why = "a stamp is not finite", false;
  if (in.state > static_cast<uint8_t>(safety::State::kStopped)) return *why = "state is out of range", false;
  if (in.joints > kMaxJoints) return *why = "joints is more than 7", false;
  if (!(Finite3(p) && Finite3(v) && Finite3(a))) return *why = "the tool is not finite", false;
  if (!Finite3(f)) return *why = "force is not finite", false;
  if (!std::isfinite(in.d)) return *why = "d is not finite", false;
  const double norm = std::sqrt(o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w);
  if (!Finite3(w) || !(std::abs(norm - 1.0) < 1e-6)) return *why = "the workpiece pose is not a finite rigid pose", false;
  for (int i = 0; i < in.joints; ++i) {
    if (!std::isfinite(in.q[i])) return *why = "q is not finite", false;
  }
  out->sequence = in.counter;
  out->stamp_s = in.stamp_s;
  out->tool.p = Eigen::Vector3d(p[0], p[1], p[2]);
  out->tool.v = Eigen::Vector3d(v[0], v[1], v[2]);
  out->tool.a = Eigen::Vector3d(a[0], a[1], a[2]);
  out->tool.stamp_s = in.tool_stamp_s;
  out->tool.valid = in.tool_valid;
  out->state = static_cast<safety::State>(in.state);
  out->feedback = in.feedback;
  out->d = in.d;
  out->force = Eigen::Vector3d(f[0], f[1], f[2]);
  out->X_BW = Eigen::Isometry3d::Identity();
  out->X_BW.linear() = Eigen::Quaterniond(o.w, o.x, o.y, o.z).normalized().toRotationMatrix();
  out->X_BW.translation() = Eigen::Vector3d(w[0], w[1], w[2]);
  out->workpiece_version = in.workpiece_version;
  out->joints = in.joints;
  for (int i = 0; i < kMaxJoints; ++i) out->q[static_cast<size_t>(i)] = i < in.joints ? in.q[i] : 0.0;
  // text from the network, shown to the operator: printable ASCII only, always terminated
  size_t n = 0;
  for (; n + 1 < sizeof out->reason && in.reason[n]; ++n) {
    const char c = in.reason[n];
    out->reason[n] = (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  out->reason[n] = '\0';
  return true;
}

}  // namespace avt::link::wire
