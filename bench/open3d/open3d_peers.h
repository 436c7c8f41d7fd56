// Open3D's ICP as the registration benchmark's second peer (Debian's libopen3d-dev 0.16): one
// translation unit includes Open3D (open3d_peers.cpp).
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "../pcl/pcl_peers.h"
#include "avt/geometry/mesh.h"

namespace avt::bench {

bool HaveOpen3d();

// Open3D's point-to-plane ICP (plain, and with a Tukey robust kernel) aligning `cloud_B` to the
// model's surface sampled every `spacing` m at its nominal pose (with the samples' normals).
std::vector<PeerResult> Open3dPeers(const std::vector<Eigen::Vector3d>& cloud_B, const geometry::Mesh& model,
                                    const Eigen::Isometry3d& X_BW_nominal, double spacing);

}  // namespace avt::bench
