// The polishing pad against the workpiece, as a force/torque sensor at the flange feels it: the
// model of the simulated F/T sensor plugin (org.avteleop.sim.wrench) and of the Net F/T simulator
// (`avteleop-sim netft`), in one place. plugins/wrench/sim/README.md documents and calibrates it.
//
// The compliant pad extends `pad` beyond the TCP along the tool axis; its compression is
// c = pad - d (d: the TCP's signed distance to the workpiece mesh near its surface); the normal
// force is a Kelvin-Voigt spring-damper, F_n = max(0, k c + b dc/dt); friction opposes the TCP's
// sliding, |F_t| = mu F_n (smoothed below 1 mm/s). The tool's weight acts at its centre of mass.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>

#include <Eigen/Geometry>

#include "avt/geometry/mesh_distance.h"
#include "avt/kinematics/chain.h"

namespace avt::plugins {

struct PadParams {
  double pad = 0.003;        // m
  double stiffness = 4700.0; // N/m
  double damping = 30.0;     // N s/m
  double friction = 0.3;
  double mass = 1.2;         // kg beyond the sensor
  Eigen::Vector3d com = Eigen::Vector3d(0, 0, 0.08);  // m, in the sensor frame
};

class PadContact {
 public:
  // How far behind the sheet a TCP may be and still be pressing into it (m): ten pads. The
  // controller keeps the tool 2 mm off; a collision stops the robot at 20 N (4 mm into the pad).
  // The door is an open sheet, not a closed solid: "behind" it by more than a pad could ever be
  // pressed is the other side of the sheet (the tool below or beyond the door), not a
  // penetration — there the distance is unsigned (before: 0.215 m behind read 2364 N).
  static constexpr double kMaxPenetration = 0.03;

  PadContact(kinematics::Chain tcp, kinematics::Chain sensor, geometry::MeshDistance distance, const PadParams& params)
      : tcp_(std::move(tcp)), sensor_(std::move(sensor)), distance_(std::move(distance)), p_(params) {}

  void SetWorkpiecePose(const Eigen::Isometry3d& X_BW) { distance_.SetPose(X_BW); }
  void Reset() { have_previous_ = false; }
  int num_joints() const { return tcp_.num_joints(); }

  // The load on the sensor, in its frame, with the joints at q; period_s since the last call.
  void Compute(const kinematics::JointVector& q, double period_s, Eigen::Vector3d* force, Eigen::Vector3d* torque) {
    const Eigen::Isometry3d X_BT = tcp_.ForwardKinematics(q);
    const Eigen::Isometry3d X_BS = sensor_.ForwardKinematics(q);
    const geometry::ClosestPoint nearest = distance_.Query(X_BT.translation(), hint_);
    hint_ = nearest.triangle;
    const double d = (nearest.side >= 0 || nearest.distance > kMaxPenetration) ? nearest.distance : -nearest.distance;
    const Eigen::Vector3d outward = nearest.normal;

    // the pad: Kelvin-Voigt normal force and Coulomb friction against the TCP's sliding
    const double compression = p_.pad - d;
    const Eigen::Vector3d v = have_previous_ ? Eigen::Vector3d((X_BT.translation() - previous_tcp_) / period_s)
                                             : Eigen::Vector3d::Zero();
    const double compression_rate = have_previous_ ? (compression - previous_compression_) / period_s : 0.0;
    Eigen::Vector3d contact = Eigen::Vector3d::Zero();  // force of the surface on the tool, in B
    if (compression > 0.0) {
      const double normal = std::max(0.0, p_.stiffness * compression + p_.damping * compression_rate);
      const Eigen::Vector3d v_t = v - v.dot(outward) * outward;
      contact = outward * normal - p_.friction * normal * v_t / std::max(v_t.norm(), 1e-3);
    }
    previous_tcp_ = X_BT.translation();
    previous_compression_ = compression;
    have_previous_ = true;

    // what the sensor feels from the tool: the contact load and the tool's weight, in its frame
    const Eigen::Vector3d gravity = p_.mass * Eigen::Vector3d(0, 0, -9.81);
    const Eigen::Matrix3d R_SB = X_BS.linear().transpose();
    const Eigen::Vector3d r_tcp = X_BT.translation() - X_BS.translation();
    const Eigen::Vector3d r_com = X_BS.linear() * p_.com;
    *force = R_SB * (contact + gravity);
    *torque = R_SB * (r_tcp.cross(contact) + r_com.cross(gravity));
  }

 private:
  kinematics::Chain tcp_, sensor_;
  geometry::MeshDistance distance_;
  PadParams p_;
  int32_t hint_ = -1;
  bool have_previous_ = false;
  double previous_compression_ = 0.0;
  Eigen::Vector3d previous_tcp_ = Eigen::Vector3d::Zero();
};

}  // namespace avt::plugins
