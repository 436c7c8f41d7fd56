#include "avt/xr/view.h"

#include <cmath>

namespace avt::xr {

Eigen::Matrix4f ProjectionFromFov(const Fov& fov, float near_m, float far_m) {
  const float l = std::tan(fov.left), r = std::tan(fov.right), u = std::tan(fov.up), d = std::tan(fov.down);
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = 2.0f / (r - l);
  p(0, 2) = (r + l) / (r - l);
  p(1, 1) = 2.0f / (u - d);
  p(1, 2) = (u + d) / (u - d);
  p(2, 2) = -(far_m + near_m) / (far_m - near_m);
  p(2, 3) = -2.0f * far_m * near_m / (far_m - near_m);
  p(3, 2) = -1.0f;
  return p;
}

bool ProjectToPixel(const Eigen::Matrix4f& projection, const Eigen::Vector3d& p_E, int width, int height,
                    Eigen::Vector2d* pixel) {
  const Eigen::Vector4d clip = projection.cast<double>() * p_E.homogeneous();
  if (clip.w() <= 0.0) return false;
  const double x = clip.x() / clip.w(), y = clip.y() / clip.w();
  // pixel centres at half-integers: the left edge of the image is x = 0, its top row y = 0
  *pixel = Eigen::Vector2d(0.5 * (x + 1.0) * width, 0.5 * (1.0 - y) * height);
  return true;
}

Eigen::Matrix3d R_LB() {
  Eigen::Matrix3d r;
  // columns: B's x, y, z expressed in LOCAL
  r.col(0) = Eigen::Vector3d(0, 0, -1);
  r.col(1) = Eigen::Vector3d(-1, 0, 0);
  r.col(2) = Eigen::Vector3d(0, 1, 0);
  return r;
}

Eigen::Affine3d CellPlacement::X_LB() const {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_LB() *
                            Eigen::AngleAxisd(-view_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double s = zoom > 1e-3 ? zoom : 1e-3;
  // p_L = anchor_L + s R (p_B - anchor_B)
  Eigen::Affine3d X = Eigen::Affine3d::Identity();
  X.linear() = s * R;
  X.translation() = anchor_L - s * R * anchor_B;
  return X;
}

void CellPlacement::Recenter(const Eigen::Isometry3d& X_L_head) {
  // the head's "ahead" (-z) flattened onto the floor plane
  Eigen::Vector3d ahead = X_L_head.linear() * Eigen::Vector3d(0, 0, -1);
  ahead.y() = 0.0;
  if (ahead.norm() < 1e-6) ahead = Eigen::Vector3d(0, 0, -1);  // looking straight up or down: keep -z
  ahead.normalize();
  heading = std::atan2(-ahead.x(), -ahead.z());
  anchor_L = X_L_head.translation() + kAhead * ahead - Eigen::Vector3d(0, kBelow, 0);
}

}  // namespace avt::xr
