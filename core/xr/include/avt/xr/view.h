// The geometry of a headset's views, apart from any runtime (tested without one): the asymmetric
// projection of an OpenXR field of view, and where the cell sits in the operator's space.
//
// OpenXR's LOCAL space (the operator's): metres, y up, -z ahead of the head at the session's start.
// The cell's base frame B: metres, z up, the robot looking along +x at the workpiece (the paper's
// cell). The placement turns the cell so that the operator looks at the workpiece across the robot's
// left shoulder, as the desktop's "operator" view does (B's direction `view_yaw` from +x is
// "ahead"), keeps B's +z "up", and puts an anchor of
// the cell (the workpiece's centre) at a fixed point in front of the operator's chest, scaled about
// it by the zoom: zoom 1 is life size, zoom 4 shows the door four times as large (the paper's zoom,
// which also scales the motion down by the same factor: haptics::WorkspaceMapping::SetZoom).
// Recentering puts the anchor in front of where the head is now, turned with the head's heading
// (yaw only: the cell stays level).
#pragma once

#include <Eigen/Geometry>

namespace avt::xr {

struct Fov {  // rad, as XrFovf: left and down are negative for a view centred on its axis
  float left = -0.8f, right = 0.8f, up = 0.8f, down = -0.8f;
};

// OpenGL clip space (z in [-1, 1], the default glDepthRange) for a view with this field of view.
Eigen::Matrix4f ProjectionFromFov(const Fov& fov, float near_m, float far_m);

// Where a point of the eye's camera frame (x right, y up, looking along -z) lands in an image of
// width x height pixels, rows top to bottom; false behind the eye.
bool ProjectToPixel(const Eigen::Matrix4f& projection, const Eigen::Vector3d& p_E, int width, int height,
                    Eigen::Vector2d* pixel);

struct CellPlacement {
  Eigen::Vector3d anchor_B = Eigen::Vector3d(0.7, 0.0, 0.3);  // m, B: the point put before the operator
  double zoom = 1.0;                                            // 1: life size
  // the anchor in LOCAL: ahead of and below the head at the session's start (or the last recentering)
  Eigen::Vector3d anchor_L = Eigen::Vector3d(0.0, -0.35, -0.8);
  double heading = 0.0;  // rad about LOCAL's y: the direction "ahead" the cell faces
  // rad about B's z: the cell's direction that faces "ahead" (0: +x, over the robot's head; the
  // default: the desktop "operator" view's azimuth, past the robot's left so it hides less)
  double view_yaw = 0.55;

  static constexpr double kAhead = 0.9, kBelow = 0.45;  // m from the head, at recentering

  // B in LOCAL: rotation, then the uniform scale `zoom` about the anchor (an affine map).
  Eigen::Affine3d X_LB() const;
  // The anchor before the head as it is now (its heading; its pitch and roll ignored).
  void Recenter(const Eigen::Isometry3d& X_L_head);
};

// The rotation taking B's axes to LOCAL's: B x -> -z (ahead), B z -> +y (up), B y -> -x (left).
Eigen::Matrix3d R_LB();

}  // namespace avt::xr
