#include "open3d_peers.h"

#include <chrono>

#ifdef AVT_HAVE_OPEN3D
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/RobustKernel.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#endif

#include "../src/surface_samples.h"

namespace avt::bench {

#ifndef AVT_HAVE_OPEN3D

bool HaveOpen3d() { return false; }
std::vector<PeerResult> Open3dPeers(const std::vector<Eigen::Vector3d>&, const geometry::Mesh&, const Eigen::Isometry3d&,
                                    double) {
  return {};
}

#else

bool HaveOpen3d() { return true; }

std::vector<PeerResult> Open3dPeers(const std::vector<Eigen::Vector3d>& cloud_B, const geometry::Mesh& model,
                                    const Eigen::Isometry3d& X_BW_nominal, double spacing) {
  namespace reg = open3d::pipelines::registration;
  open3d::geometry::PointCloud source, target;
  source.points_ = cloud_B;
  SampleSurface(model, X_BW_nominal, spacing, &target.points_, &target.normals_);
  std::vector<PeerResult> out;
  struct Variant {
    const char* name;
    std::shared_ptr<reg::RobustKernel> kernel;
  };
  // the same reach as ours and PCL's: a 5 cm gate, at most 100 iterations
  const Variant variants[] = {{"Open3D point-to-plane ICP", nullptr},
                              {"Open3D p2plane + Tukey 1 cm", std::make_shared<reg::TukeyLoss>(0.01)}};
  for (const Variant& v : variants) {
    PeerResult r;
    r.name = v.name;
    r.source_points = source.points_.size();
    r.target_points = target.points_.size();
    const auto t0 = std::chrono::steady_clock::now();
    const reg::TransformationEstimationPointToPlane estimation =
        v.kernel ? reg::TransformationEstimationPointToPlane(v.kernel) : reg::TransformationEstimationPointToPlane();
    const reg::RegistrationResult result =
        reg::RegistrationICP(source, target, 0.05, Eigen::Matrix4d::Identity(), estimation,
                             reg::ICPConvergenceCriteria(1e-8, 1e-8, 100));
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.converged = result.fitness_ > 0.0;
    // T moves the scene onto the model at its nominal pose: the real pose is T^-1 X_nominal
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.matrix() = result.transformation_;
    r.X_BW = T.inverse() * X_BW_nominal;
    out.push_back(r);
  }
  return out;
}

#endif

}  // namespace avt::bench
