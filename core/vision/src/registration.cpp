#include "avt/vision/registration.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include <Eigen/Eigenvalues>

#include "avt/geometry/mesh_distance.h"
#include "avt/vision/cloud.h"

namespace avt::vision {

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

Eigen::Isometry3d Exp(const Vector6& xi) {  // [omega; v], small motions: rotation by angle-axis
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = xi.head<3>();
  const double angle = w.norm();
  if (angle > 1e-12) T.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  T.translation() = xi.tail<3>();
  return T;
}

struct Accumulator {
  Matrix6 H = Matrix6::Zero();
  Vector6 g = Vector6::Zero();
  double r2 = 0.0;
  size_t inliers = 0, edge = 0;
};

}  // namespace

std::vector<Eigen::Vector3d> PrepareRegistrationCloud(const std::vector<Eigen::Vector3d>& cloud_B,
                                                      const geometry::Mesh& model, const Eigen::Isometry3d& X_BW_nominal,
                                                      const RegistrationParams& p) {
  // crop to the model's bounds in its own frame, widened by the misplacement expected
  Eigen::AlignedBox3d box = model.Bounds().cast<double>();
  box.min() -= Eigen::Vector3d::Constant(p.max_offset);
  box.max() += Eigen::Vector3d::Constant(p.max_offset);
  const Eigen::Isometry3d X_WB = X_BW_nominal.inverse();
  std::vector<Eigen::Vector3d> cropped;  // in the nominal model frame
  cropped.reserve(cloud_B.size() / 4);
  for (const auto& x : cloud_B) {
    const Eigen::Vector3d q = X_WB * x;
    if (box.contains(q)) cropped.push_back(q);
  }
  std::vector<Eigen::Vector3d> points = VoxelDownsample(cropped, p.voxel);
  if (points.size() > p.max_points) {
    const size_t stride = (points.size() + p.max_points - 1) / p.max_points;
    std::vector<Eigen::Vector3d> kept;
    for (size_t i = 0; i < points.size(); i += stride) kept.push_back(points[i]);
    points.swap(kept);
  }
  return points;
}

RegistrationResult RegisterWorkpiece(const std::vector<Eigen::Vector3d>& cloud_B, const geometry::Mesh& model,
                                     const Eigen::Isometry3d& X_BW_nominal, const RegistrationParams& p) {
  RegistrationResult result;
  result.X_BW = X_BW_nominal;
  std::vector<Eigen::Vector3d> points = PrepareRegistrationCloud(cloud_B, model, X_BW_nominal, p);
  result.points_used = points.size();
  if (points.size() < 50) return result;

  geometry::MeshDistance surface(model);  // the model in its own frame
  const double length = std::max(0.1, 0.5 * model.Bounds().sizes().cast<double>().norm());  // rotation scale
  // T maps the cloud (in the nominal model frame) onto the model: the estimate of X_WB_actual * X_BW_nominal
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const int threads = std::max(1, p.threads);
  std::vector<int32_t> hints(points.size(), -1);
  // Points far from the surface (the arm, the table, clutter) are the most expensive to query and
  // contribute nothing: each keeps the distance of its last query and the path length `moved` had
  // then; a point cannot have come closer than that distance minus what the estimate moved since
  // (a bound on how far any point moved), so while that stays beyond the gate it is not queried.
  std::vector<float> last_distance(points.size(), 0.0f), moved_at(points.size(), 0.0f);
  double reach = 0.0;  // the farthest point from the model frame's origin: a rotation's lever
  for (const auto& x : points) reach = std::max(reach, x.norm());
  double moved = 0.0;
  double scale = p.initial_scale;
  size_t edge_points = 0;
  Matrix6 last_H = Matrix6::Zero();
  for (int it = 0; it < p.max_iterations; ++it) {
    std::vector<Accumulator> acc(static_cast<size_t>(threads));
    // coarse to fine: while the kernel is wide, a fifth of the points (in a fixed pattern) is enough
    const bool coarse = scale > 2.0 * p.final_scale;
    const size_t step = static_cast<size_t>(threads) * (coarse ? 5 : 1);
    auto work = [&](int k) {
      Accumulator& a = acc[static_cast<size_t>(k)];
      for (size_t i = static_cast<size_t>(k); i < points.size(); i += step) {
        if (last_distance[i] - (moved - moved_at[i]) > 2.0 * scale) continue;  // still beyond the gate
        const Eigen::Vector3d q = T * points[i];
        const geometry::ClosestPoint c = surface.Query(q, hints[i]);
        hints[i] = c.triangle;
        last_distance[i] = static_cast<float>(c.distance);
        moved_at[i] = static_cast<float>(moved);
        if (c.distance > 2.0 * scale) continue;  // not the workpiece (or not yet)
        const Eigen::Vector3d& n = c.normal;
        const Eigen::Vector3d e = q - c.point;
        const double r = e.dot(n);
        const double tangential = (e - r * n).norm();
        const double w = 1.0 / (1.0 + (c.distance / scale) * (c.distance / scale));  // Cauchy
        if (tangential < 2e-4 + 0.05 * c.distance) {
          // over the surface: point-to-plane
          Vector6 J;
          J.head<3>() = q.cross(n) / length;  // rotation scaled by the model's size: balanced units
          J.tail<3>() = n;
          a.H += w * J * J.transpose();
          a.g += w * J * r;
          a.r2 += r * r;
          ++a.inliers;
        } else {
          // beyond the model's boundary: the real part reaches further than the model is placed;
          // point-to-point to its edge pulls the model that way (the only in-plane information a
          // smooth sheet gives)
          for (int axis = 0; axis < 3; ++axis) {
            const Eigen::Vector3d u = Eigen::Vector3d::Unit(axis);
            Vector6 J;
            J.head<3>() = q.cross(u) / length;
            J.tail<3>() = u;
            a.H += w * J * J.transpose();
            a.g += w * J * e[axis];
          }
          a.r2 += c.distance * c.distance;
          ++a.edge;
        }
      }
    };
    std::vector<std::thread> pool;
    for (int k = 1; k < threads; ++k) pool.emplace_back(work, k);
    work(0);
    for (auto& t : pool) t.join();
    Accumulator total;
    for (const auto& a : acc) {
      total.H += a.H;
      total.g += a.g;
      total.r2 += a.r2;
      total.inliers += a.inliers;
      total.edge += a.edge;
    }
    result.iterations = it + 1;
    if (total.inliers < 20) break;
    last_H = total.H;
    // Levenberg-Marquardt damping, and steps bounded (1 cm, 1 deg) so that one poorly constrained
    // iteration cannot throw the estimate away
    Matrix6 A = total.H;
    A.diagonal() *= 1.0 + 1e-3;
    A.diagonal().array() += 1e-9 * std::max(1.0, total.H.diagonal().maxCoeff());
    Vector6 xi = -A.ldlt().solve(total.g);
    xi.head<3>() /= length;
    const double rot = xi.head<3>().norm(), trans = xi.tail<3>().norm();
    const double limit = std::max(rot / (M_PI / 180.0), trans / 0.01);
    if (limit > 1.0) xi /= limit;
    T = Exp(xi) * T;
    // no point moved farther than the step's translation plus its rotation times the lever (with
    // margin for the step's coupling and float rounding)
    moved += 1.01 * (xi.tail<3>().norm() + xi.head<3>().norm() * (reach + T.translation().norm())) + 1e-6;
    result.inliers = total.inliers;
    edge_points = total.edge;
    result.rms_residual = std::sqrt(total.r2 / static_cast<double>(total.inliers));
    const bool small = xi.head<3>().norm() < 4e-5 && xi.tail<3>().norm() < 2e-5;  // 20 um, 0.0023 deg
    if (!coarse && scale <= p.final_scale * 1.0001 && small) {
      result.converged = true;
      break;
    }
    scale = std::max(p.final_scale, 0.8 * scale);
  }
  // the cloud, moved by T, lies on the model placed at X_BW_nominal: the real model pose is X_BW_nominal T^-1
  result.X_BW = X_BW_nominal * T.inverse();
  result.inlier_fraction = static_cast<double>(result.inliers + edge_points) / static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(last_H);
  const double largest = eig.eigenvalues().maxCoeff();
  result.conditioning = largest > 0.0 ? eig.eigenvalues().minCoeff() / largest : 0.0;
  result.confidence = std::clamp(result.inlier_fraction, 0.0, 1.0) * std::clamp(result.conditioning / 0.01, 0.0, 1.0) *
                      (result.converged ? 1.0 : 0.5);
  return result;
}

}  // namespace avt::vision
