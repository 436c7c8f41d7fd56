#include "avt/vision/cell_vision.h"

#include <algorithm>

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
  cloud_ = VoxelDownsample(scratch_, params_.cloud_voxel);
  intrusion_ = DetectIntrusion(cloud_, model_, params_.intrusion, &distances_);
  return intrusion_;
}

}  // namespace avt::vision
