// The virtual workpiece felt through the stylus: a god-object (proxy) on the workpiece mesh.
//
// The proxy follows the stylus (mapped into B) freely in the air; once the stylus goes behind the
// surface the proxy stays on it, sliding to the surface point nearest the stylus along the
// contact's tangent plane (Zilles & Salisbury 1995; Ruspini et al. 1997), so the rendered spring
// k (proxy - stylus) always pushes out through the side the stylus came from: it never pops through
// a thin part, and since the proxy does not move with penetration noise the wall does not buzz.
//
// The mesh is the one the controller's {d, n} query uses (geometry::MeshDistance, at the
// registered pose). Update() allocates nothing. [rt]
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "avt/geometry/mesh_distance.h"

namespace avt::haptics {

class GodObjectProxy {
 public:
  // offset: how far outside the surface the proxy stays (m; e.g. the tool's approach distance).
  explicit GodObjectProxy(const geometry::MeshDistance* surface, double offset = 0.0)
      : surface_(surface), offset_(offset) {}

  void Reset(const Eigen::Vector3d& goal);
  // Moves the proxy towards `goal` (m, B) without crossing the surface.
  const Eigen::Vector3d& Update(const Eigen::Vector3d& goal);

  const Eigen::Vector3d& proxy() const { return proxy_; }
  bool in_contact() const { return contact_; }
  const Eigen::Vector3d& normal() const { return normal_; }  // outward, at the contact
  // How far the goal is behind the surface (m, >= 0).
  double penetration() const { return penetration_; }

 private:
  const geometry::MeshDistance* surface_;
  double offset_;
  Eigen::Vector3d proxy_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d contact_point_ = Eigen::Vector3d::Zero();
  bool contact_ = false;
  bool started_ = false;
  double penetration_ = 0.0;
  int32_t hint_ = -1;
};

}  // namespace avt::haptics
