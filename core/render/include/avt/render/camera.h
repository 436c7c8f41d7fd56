// The viewpoint: an orbit camera around a target point (yaw about B's z, pitch above the
// horizon, a distance), perspective. Zooming divides the distance; the motion scaling that follows
// the zoom (paper Section 6) reads the same factor (haptics::WorkspaceMapping::SetZoom).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace avt::render {

struct Camera {
  Eigen::Vector3d target = Eigen::Vector3d(0.5, 0.0, 0.3);  // m, B
  double yaw = 3.14159265358979;    // rad: the eye sits at target + distance * (cos yaw cos pitch, sin yaw cos pitch, sin pitch)
  double pitch = 0.6;               // rad
  double distance = 2.0;            // m at zoom 1
  double zoom = 1.0;                // > 1 moves the eye closer
  double fov_y = 0.8;               // rad

  Eigen::Vector3d Eye() const;
  Eigen::Matrix4f View() const;
  Eigen::Matrix4f Projection(double aspect) const;
  Eigen::Matrix4f ViewProjection(double aspect) const { return Projection(aspect) * View(); }

  // The named views of the cell: "operator" (behind the robot, looking along +x at the door),
  // "front", "side", "top", "door" (close over the door). Throws std::invalid_argument for others.
  static Camera Named(const std::string& name, const Eigen::Vector3d& workpiece);
  static std::vector<std::string> Names();
};

}  // namespace avt::render
