#include "avt/render/camera.h"

#include <cmath>
#include <stdexcept>

namespace avt::render {

Eigen::Vector3d Camera::Eye() const {
  const double d = distance / std::max(zoom, 1e-3);
  return target + d * Eigen::Vector3d(std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), std::sin(pitch));
}

Eigen::Matrix4f Camera::View() const {
  const Eigen::Vector3d eye = Eye();
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(f.dot(up)) > 0.999) up = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m.cast<float>();
}

Eigen::Matrix4f Camera::Projection(double aspect) const {
  const double n = 0.02, far = 20.0, t = 1.0 / std::tan(fov_y / 2.0);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (far + n) / (n - far);
  p(2, 3) = 2.0 * far * n / (n - far);
  p(3, 2) = -1.0;
  return p.cast<float>();
}

std::vector<std::string> Camera::Names() { return {"operator", "front", "side", "top", "door"}; }

Camera Camera::Named(const std::string& name, const Eigen::Vector3d& workpiece) {
  Camera c;
  c.target = Eigen::Vector3d(0.3, 0.0, 0.35);
  if (name == "operator") {  // behind the robot (at -x) and to its left, above, looking along +x at the door
    c.target = workpiece;
    c.yaw = M_PI + 0.55;
    c.pitch = 0.75;
    c.distance = 1.9;
  } else if (name == "front") {
    c.yaw = 0.0;
    c.pitch = 0.35;
    c.distance = 2.4;
  } else if (name == "side") {
    c.yaw = -M_PI / 2;
    c.pitch = 0.25;
    c.distance = 2.4;
  } else if (name == "top") {
    c.target = workpiece;
    c.yaw = M_PI;
    c.pitch = 1.45;
    c.distance = 1.6;
  } else if (name == "door") {
    c.target = workpiece;
    c.yaw = M_PI * 0.85;
    c.pitch = 0.75;
    c.distance = 0.9;
  } else {
    throw std::invalid_argument("unknown view '" + name + "' (operator, front, side, top, door)");
  }
  return c;
}

}  // namespace avt::render
