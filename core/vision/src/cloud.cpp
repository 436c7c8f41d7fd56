#include "avt/vision/cloud.h"

#include <cmath>
#include <unordered_map>

namespace avt::vision {

void BackProject(const float* depth, const CameraIntrinsics& k, const Eigen::Isometry3d& X_BC, int stride,
                 std::vector<Eigen::Vector3d>* points_B) {
  for (int y = 0; y < k.height; y += stride) {
    for (int x = 0; x < k.width; x += stride) {
      const double z = depth[static_cast<size_t>(y) * k.width + x];
      if (!(z > 0.0) || !std::isfinite(z)) continue;
      points_B->push_back(X_BC * Eigen::Vector3d((x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z));
    }
  }
}

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double size) {
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
  };
  std::unordered_map<uint64_t, Cell> cells;
  cells.reserve(points.size() / 2 + 1);
  std::vector<uint64_t> order;
  for (const auto& p : points) {
    const auto ix = static_cast<int64_t>(std::floor(p.x() / size)), iy = static_cast<int64_t>(std::floor(p.y() / size)),
               iz = static_cast<int64_t>(std::floor(p.z() / size));
    const uint64_t key = (static_cast<uint64_t>(ix & 0x1FFFFF) << 42) | (static_cast<uint64_t>(iy & 0x1FFFFF) << 21) |
                         static_cast<uint64_t>(iz & 0x1FFFFF);
    Cell& c = cells[key];
    if (c.count == 0) order.push_back(key);  // first-seen order: deterministic output
    c.sum += p;
    ++c.count;
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(order.size());
  for (const uint64_t key : order) {
    const Cell& c = cells[key];
    out.push_back(c.sum / c.count);
  }
  return out;
}

}  // namespace avt::vision
