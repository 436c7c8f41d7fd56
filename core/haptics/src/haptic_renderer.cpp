#include "avt/haptics/haptic_renderer.h"

#include <algorithm>

namespace avt::haptics {

HapticRenderer::HapticRenderer(const HapticRendererParams& params, const WorkspaceMapping& mapping,
                               const geometry::MeshDistance* workpiece)
    : params_(params),
      mapping_(mapping),
      workpiece_(workpiece),
      proxy_(workpiece, params.wall_offset),
      passivity_(params.passivity_params),
      stylus_acceleration_(params.stylus_filter_hz) {}

void HapticRenderer::Reset(const Eigen::Vector3d& p_D) {
  stylus_acceleration_.Reset();
  passivity_.Reset();
  if (workpiece_) proxy_.Reset(mapping_.ToRobot(p_D));
  out_ = HapticOutput{};
  started_ = true;
}

const HapticOutput& HapticRenderer::Tick(const Eigen::Vector3d& p_D, const Eigen::Vector3d& v_D,
                                         const ToolSample& tool, bool feedback, double now_s, double dt) {
  if (!started_) Reset(p_D);
  const Eigen::Vector3d& limit = params_.gains.max_force;
  out_.stylus_B = mapping_.ToRobot(p_D);
  out_.stylus_velocity_B = mapping_.VelocityToRobot(v_D);
  const Eigen::Vector3d a_stylus = stylus_acceleration_.Update(v_D, dt);

  // Eq. (10) at the stylus's scale (feedback.h), saturated per device axis
  Eigen::Vector3d coupling_D = Eigen::Vector3d::Zero();
  if (feedback && tool.valid) {
    const double age = std::clamp(now_s - tool.stamp_s, 0.0, params_.max_extrapolation);
    const Eigen::Vector3d p_tool = mapping_.ToDevice(tool.p + tool.v * age);
    const Eigen::Vector3d v_tool = mapping_.VelocityToDevice(tool.v);
    const Eigen::Vector3d a_tool = mapping_.VelocityToDevice(tool.a);
    out_.coupling = Eq10(params_.gains, p_tool - p_D, v_tool - v_D, a_tool - a_stylus);
    coupling_D = out_.coupling.applied;
  } else {
    out_.coupling = FeedbackForce{};
  }

  // the virtual workpiece: a spring from the stylus to the proxy, at the device's stiffness
  out_.wall.setZero();
  out_.contact = false;
  out_.penetration = 0.0;
  if (workpiece_) {
    out_.proxy_B = proxy_.Update(out_.stylus_B);
    out_.contact = proxy_.in_contact();
    if (out_.contact) {
      const Eigen::Vector3d proxy_D = mapping_.ToDevice(out_.proxy_B);
      const Eigen::Vector3d n_D = mapping_.R_BD().transpose() * proxy_.normal();
      out_.penetration = (proxy_D - p_D).dot(n_D);
      out_.wall = params_.wall_stiffness * (proxy_D - p_D);
      const double v_in = v_D.dot(n_D);
      if (v_in < 0.0) out_.wall -= params_.wall_damping * v_in * n_D;
    }
  } else {
    out_.proxy_B = out_.stylus_B;
  }

  Eigen::Vector3d f = coupling_D + out_.wall;
  // switching the coupling on creates a spring that may start stretched (the tool a little away
  // from the stylus): energy that is stored, not generated, so the observer starts over; and with
  // nothing rendered there is no port to damp
  if (feedback != last_feedback_) passivity_.Reset();
  last_feedback_ = feedback;
  const bool rendering = (feedback && tool.valid) || out_.contact;
  if (params_.passivity && rendering) f = passivity_.Filter(f, p_D, v_D, dt);
  out_.force = Saturate(f, limit);
  if (params_.passivity && rendering) passivity_.Commit(out_.force);
  if (params_.passivity && !rendering) passivity_.Reset();
  out_.damping = params_.passivity && rendering ? passivity_.damping() : 0.0;
  return out_;
}

}  // namespace avt::haptics
