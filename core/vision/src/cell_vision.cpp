#include "avt/vision/cell_vision.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avt/vision/cloud.h"

namespace avt::vision {

CellVision::CellVision(const CellVisionParams& params, geometry::Mesh workpiece, const Eigen::Isometry3d& X_BW_nominal)
    : params_(params), workpiece_(std::move(workpiece)), X_BW_(X_BW_nominal), workpiece_distance_(workpiece_),
      registration_(workpiece_, params.registration) {
  workpiece_distance_.SetPose(X_BW_);
  workpiece_object_ = model_.Add(workpiece_, X_BW_);
}

int CellVision::AddModelled(const geometry::Mesh& mesh, const Eigen::Isometry3d& X_B) { return model_.Add(mesh, X_B); }

void CellVision::SetModelledPose(int object, const Eigen::Isometry3d& X_B) { model_.SetPose(object, X_B); }

void CellVision::SetWorkpiecePose(const Eigen::Isometry3d& X_BW) {
  X_BW_ = X_BW;
  workpiece_distance_.SetPose(X_BW);
  model_.SetPose(workpiece_object_, X_BW);
}

RegistrationResult CellVision::Register(const std::vector<DepthView>& views, bool* accepted) {
  RegistrationResult result = registration_.Register(views, X_BW_);
  const bool ok = result.confidence >= params_.min_confidence;
  if (ok) SetWorkpiecePose(result.X_BW);
  if (accepted) *accepted = ok;
  return result;
}

FitCheck CellVision::CheckFit(const std::vector<DepthView>& views) {
  // the model's bounds in B, grown by the band: what could be the workpiece
  Eigen::AlignedBox3d bounds;
  for (const auto& v : workpiece_.positions) bounds.extend(X_BW_ * v.cast<double>());
  bounds.min().array() -= params_.fit_band;
  bounds.max().array() += params_.fit_band;
  std::vector<Eigen::Vector3d> points;
  for (const DepthView& v : views) BackProject(v.depth, v.k, v.X_BC, params_.fit_stride, &points);
  std::vector<double> near;
  near.reserve(points.size());
  FitCheck out;
  int32_t hint = -1;
  for (const auto& p : points) {
    if (!bounds.contains(p)) continue;
    ++out.points;
    const geometry::ClosestPoint c = workpiece_distance_.Query(p, hint);
    hint = c.triangle;
    if (c.distance <= params_.fit_band) near.push_back(c.distance);
  }
  if (out.points == 0) {  // nothing of the workpiece in view at all
    out.degraded = true;
    return out;
  }
  out.fraction = static_cast<double>(near.size()) / static_cast<double>(out.points);
  if (!near.empty()) {
    auto mid = near.begin() + static_cast<std::ptrdiff_t>(near.size() / 2);
    std::nth_element(near.begin(), mid, near.end());
    out.median_m = *mid;
  }
  // a sheet slid along itself stays on its own surface: the distances above barely change, its
  // edges do
  const EdgeFit edges = registration_.CheckEdges(views, X_BW_);
  out.edge_shift_m = edges.shift_m;
  out.edge_pairs = edges.pairs;
  const bool slid = edges.pairs >= params_.min_edge_pairs && edges.shift_m > params_.refit_distance;
  out.degraded = near.empty() || out.median_m > params_.refit_distance || out.fraction < params_.min_fit_fraction || slid;
  return out;
}

const Intrusion& CellVision::CheckIntrusion(const std::vector<DepthView>& views) {
  scratch_.clear();
  for (const DepthView& v : views) BackProject(v.depth, v.k, v.X_BC, params_.cloud_stride, &scratch_);
  grid_.Build(scratch_, params_.cloud_voxel);
  cloud_ = grid_.means();
  intrusion_ = DetectIntrusion(cloud_, model_, params_.intrusion, &distances_);
  return intrusion_;
}

void CellVision::FullCloud(const std::vector<DepthView>& views, int stride, std::vector<std::array<float, 4>>* out) const {
  if (stride < 1) stride = 1;
  float distance = std::numeric_limits<float>::quiet_NaN();  // none found yet (the colormap's low end)
  uint64_t last_key = ~uint64_t{0};
  for (const DepthView& v : views) {
    const CameraIntrinsics& k = v.k;
    const Eigen::Matrix3d R = v.X_BC.linear();
    const Eigen::Vector3d t = v.X_BC.translation();
    const double ifx = 1.0 / k.fx, ify = 1.0 / k.fy;
    for (int y = 0; y < k.height; y += stride) {
      const float* row = v.depth + static_cast<size_t>(y) * static_cast<size_t>(k.width);
      const double ry = (y - k.cy) * ify;
      for (int x = 0; x < k.width; x += stride) {
        const double z = row[x];
        if (!(z > 0.0) || !std::isfinite(z)) continue;
        const Eigen::Vector3d p = R * Eigen::Vector3d((x - k.cx) * ifx * z, ry * z, z) + t;
        const uint64_t key = grid_.Key(p);
        if (key != last_key) {  // neighbouring pixels mostly share a voxel: one search a voxel run
          const int cell = grid_.Find(key);
          if (cell >= 0) distance = distances_[static_cast<size_t>(cell)];
          last_key = key;
        }
        out->push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), distance});
      }
    }
  }
}

}  // namespace avt::vision
