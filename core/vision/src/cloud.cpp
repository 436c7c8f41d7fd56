#include "avt/vision/cloud.h"

#include <cmath>
#include <cstdint>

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
  // an open-addressing hash of the voxel keys (63 bits: 21 per axis; all ones never occurs), the
  // cells in first-seen order: deterministic, and ~4x faster than std::unordered_map here
  constexpr uint64_t kEmpty = ~uint64_t{0};
  size_t capacity = 16;
  while (capacity < 2 * points.size()) capacity <<= 1;
  std::vector<uint64_t> keys(capacity, kEmpty);
  std::vector<uint32_t> cell_of(capacity);
  std::vector<Eigen::Vector3d> sums;
  std::vector<uint32_t> counts;
  sums.reserve(points.size() / 2 + 1);
  counts.reserve(points.size() / 2 + 1);
  const double inv = 1.0 / size;
  for (const auto& p : points) {
    const auto ix = static_cast<int64_t>(std::floor(p.x() * inv)), iy = static_cast<int64_t>(std::floor(p.y() * inv)),
               iz = static_cast<int64_t>(std::floor(p.z() * inv));
    const uint64_t key = (static_cast<uint64_t>(ix & 0x1FFFFF) << 42) | (static_cast<uint64_t>(iy & 0x1FFFFF) << 21) |
                         static_cast<uint64_t>(iz & 0x1FFFFF);
    size_t h = static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 17) & (capacity - 1);
    while (keys[h] != kEmpty && keys[h] != key) h = (h + 1) & (capacity - 1);
    if (keys[h] == kEmpty) {
      keys[h] = key;
      cell_of[h] = static_cast<uint32_t>(sums.size());
      sums.push_back(p);
      counts.push_back(1);
    } else {
      sums[cell_of[h]] += p;
      ++counts[cell_of[h]];
    }
  }
  for (size_t i = 0; i < sums.size(); ++i) sums[i] /= static_cast<double>(counts[i]);
  return sums;
}

}  // namespace avt::vision
