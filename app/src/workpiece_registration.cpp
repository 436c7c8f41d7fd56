#include "avt/app/workpiece_registration.h"

#include <chrono>
#include <random>

#include "avt/geometry/mesh.h"
#include "avt/render/depth_renderer.h"
#include "avt/render/egl_context.h"
#include "avt/vision/cloud.h"
#include "avt/vision/depth_camera.h"
#include "placement.h"

namespace avt::app {

SimulatedRegistration RegisterWithSimulatedCameras(const config::CellConfig& cell, const Eigen::Isometry3d& X_BW_actual,
                                                   const Eigen::Isometry3d& X_BW_nominal, uint32_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  render::EglContext context;
  const vision::CameraIntrinsics k = vision::KinectV1();
  render::DepthRenderer renderer(k);
  const geometry::Mesh workpiece = geometry::LoadMesh(cell.workpiece.mesh);
  std::vector<render::DepthRenderer::Instance> scene = {{renderer.AddMesh(workpiece), X_BW_actual}};
  if (cell.table) scene.push_back({renderer.AddMesh(geometry::LoadMesh(cell.table->mesh)), ToIsometry(cell.table->X_BO)});
  // three cameras around and ~1 m above the workpiece (the paper's Fig. 6 arrangement)
  const Eigen::Vector3d centre = X_BW_nominal * workpiece.Bounds().center().cast<double>();
  const Eigen::Isometry3d cameras[] = {vision::LookAt(centre + Eigen::Vector3d(0.45, 0.55, 0.78), centre),
                                       vision::LookAt(centre + Eigen::Vector3d(0.45, -0.55, 0.78), centre),
                                       vision::LookAt(centre + Eigen::Vector3d(-0.45, 0.0, 0.88), centre)};
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector3d> cloud;
  std::vector<float> depth;
  for (const auto& X_BC : cameras) {
    renderer.Render(scene, X_BC, &depth);
    vision::ApplyDepthNoise(k, {}, rng, &depth);
    vision::BackProject(depth, k, X_BC, 1, &cloud);
  }
  SimulatedRegistration out;
  out.cloud_points = cloud.size();
  out.result = vision::RegisterWorkpiece(cloud, workpiece, X_BW_nominal);
  out.X_BW = out.result.X_BW;
  for (const auto& v : workpiece.positions) {
    out.error_m = std::max(out.error_m, (out.X_BW * v.cast<double>() - X_BW_actual * v.cast<double>()).norm());
  }
  out.error_rad = Eigen::AngleAxisd(out.X_BW.linear().transpose() * X_BW_actual.linear()).angle();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace avt::app
