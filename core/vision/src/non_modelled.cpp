#include "avt/vision/non_modelled.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace avt::vision {

namespace {

Eigen::AlignedBox3d BoundsIn(const geometry::Mesh& mesh, const Eigen::Isometry3d& X) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.positions) box.extend(X * v.cast<double>());
  return box;
}

}  // namespace

int ModelDistance::Add(const geometry::Mesh& mesh, const Eigen::Isometry3d& X_B) {
  meshes_.push_back(mesh);
  objects_.push_back(std::make_unique<geometry::MeshDistance>(mesh));
  objects_.back()->SetPose(X_B);
  boxes_.push_back(BoundsIn(mesh, X_B));
  return static_cast<int>(objects_.size()) - 1;
}

void ModelDistance::SetPose(int object, const Eigen::Isometry3d& X_B) {
  objects_[static_cast<size_t>(object)]->SetPose(X_B);
  boxes_[static_cast<size_t>(object)] = BoundsIn(meshes_[static_cast<size_t>(object)], X_B);
}

double ModelDistance::Distance(const Eigen::Vector3d& p, int32_t* hints) const {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < objects_.size(); ++i) {
    if (boxes_[i].exteriorDistance(p) >= best) continue;  // cannot be nearer
    // only a surface nearer than the nearest so far is sought: the others prune this search
    best = objects_[i]->DistanceBelow(p, best, &hints[i]);
  }
  return best;
}

Intrusion DetectIntrusion(const std::vector<Eigen::Vector3d>& cloud_B, const ModelDistance& model,
                          const IntrusionParams& p, std::vector<float>* distances) {
  Intrusion out;
  if (distances) distances->resize(cloud_B.size());
  // unexplained points inside the workspace, binned on the grid
  std::unordered_map<uint64_t, int> cells;  // voxel -> points
  auto key = [&](int64_t x, int64_t y, int64_t z) {
    return (static_cast<uint64_t>(x & 0x1FFFFF) << 42) | (static_cast<uint64_t>(y & 0x1FFFFF) << 21) |
           static_cast<uint64_t>(z & 0x1FFFFF);
  };
  std::vector<int32_t> hints(static_cast<size_t>(model.num_objects()), -1);
  for (size_t i = 0; i < cloud_B.size(); ++i) {
    const Eigen::Vector3d& x = cloud_B[i];
    const double d = model.Distance(x, hints.data());
    if (distances) (*distances)[i] = static_cast<float>(d);
    if (d <= p.explained) continue;
    ++out.unexplained;
    if (!p.workspace.contains(x)) continue;
    ++cells[key(static_cast<int64_t>(std::floor(x.x() / p.voxel)), static_cast<int64_t>(std::floor(x.y() / p.voxel)),
                static_cast<int64_t>(std::floor(x.z() / p.voxel)))];
  }
  // connected components over the 26-neighbourhood
  std::unordered_map<uint64_t, bool> seen;
  std::vector<std::array<int64_t, 3>> stack;
  for (const auto& [k0, n0] : cells) {
    if (seen[k0]) continue;
    const int64_t x0 = static_cast<int64_t>((k0 >> 42) & 0x1FFFFF), y0 = static_cast<int64_t>((k0 >> 21) & 0x1FFFFF),
                  z0 = static_cast<int64_t>(k0 & 0x1FFFFF);
    auto sign = [](int64_t v) { return v >= (1 << 20) ? v - (1 << 21) : v; };
    stack.assign(1, {sign(x0), sign(y0), sign(z0)});
    seen[k0] = true;
    size_t count = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    while (!stack.empty()) {
      const auto c = stack.back();
      stack.pop_back();
      const int n = cells[key(c[0], c[1], c[2])];
      count += static_cast<size_t>(n);
      sum += n * p.voxel * Eigen::Vector3d(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const uint64_t k = key(c[0] + dx, c[1] + dy, c[2] + dz);
            if (cells.count(k) && !seen[k]) {
              seen[k] = true;
              stack.push_back({c[0] + dx, c[1] + dy, c[2] + dz});
            }
          }
        }
      }
    }
    if (count > out.largest_cluster) {
      out.largest_cluster = count;
      out.centre = sum / static_cast<double>(count);
    }
  }
  out.detected = out.largest_cluster >= static_cast<size_t>(p.min_cluster_points);
  return out;
}

}  // namespace avt::vision
