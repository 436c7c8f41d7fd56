#include "avt/geometry/mesh.h"

namespace avt::geometry {

Eigen::AlignedBox3f Mesh::Bounds() const {
  Eigen::AlignedBox3f box;
  for (const auto& p : positions) box.extend(p);
  return box;
}

void Mesh::Append(const Mesh& other, const Eigen::Isometry3d& X) {
  const auto offset = static_cast<uint32_t>(positions.size());
  const Eigen::Isometry3f Xf = X.cast<float>();
  const bool keep_normals = normals.size() == positions.size() &&
                            other.normals.size() == other.positions.size();
  for (const auto& p : other.positions) positions.push_back(Xf * p);
  if (keep_normals) {
    for (const auto& n : other.normals) normals.push_back(Xf.linear() * n);
  } else {
    normals.clear();
  }
  for (const auto& t : other.triangles) triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

}  // namespace avt::geometry
