// The three Kinect v1 of the paper's cell looking at the door, rendered through EGL, for tests
// and the registration benchmark: the door where it really is, the table, an arm reaching over
// the door and clutter on the table.
#pragma once

#include <random>
#include <vector>

#include "avt/geometry/door_panel.h"
#include "avt/geometry/mesh.h"
#include "avt/render/depth_renderer.h"
#include "avt/render/egl_context.h"
#include "avt/vision/cloud.h"
#include "avt/vision/depth_camera.h"

namespace avt::test {

inline Eigen::Isometry3d DoorNominal() {  // as in assets/cells/teleoperation.toml
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0.5, 0.0, 0.27);
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

inline Eigen::Isometry3d Misplace(const Eigen::Isometry3d& X, const Eigen::Vector3d& offset, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d Y = X;
  Y.translation() += offset;
  Y.linear() = X.linear() * (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return Y;
}

struct VisionScene {
  render::EglContext context;
  geometry::Mesh door = geometry::DoorPanel().MakeMesh();
  std::unique_ptr<render::DepthRenderer> renderer;
  int door_mesh, table_mesh, arm_mesh, box_mesh;
  std::vector<Eigen::Isometry3d> cameras;
  vision::CameraIntrinsics k = vision::KinectV1();

  VisionScene() {
    renderer = std::make_unique<render::DepthRenderer>(k);
    door_mesh = renderer->AddMesh(door);
    table_mesh = renderer->AddMesh(geometry::MakeBox(Eigen::Vector3d(1.2, 0.8, 0.04),
                                                     Eigen::Isometry3d(Eigen::Translation3d(0.55, 0.0, 0.18))));
    arm_mesh = renderer->AddMesh(geometry::MakeCylinder(Eigen::Vector3d(0.1, 0.9, 0.45), Eigen::Vector3d(0.45, 0.1, 0.38), 0.045));
    box_mesh = renderer->AddMesh(geometry::MakeBox(Eigen::Vector3d(0.12, 0.10, 0.15),
                                                   Eigen::Isometry3d(Eigen::Translation3d(0.95, 0.30, 0.27))));
    // three Kinect v1 around and above the door, ~1 m away (the paper's Fig. 6 arrangement)
    const Eigen::Vector3d centre(0.5, 0.0, 0.28);
    cameras = {vision::LookAt(Eigen::Vector3d(0.95, 0.55, 1.05), centre), vision::LookAt(Eigen::Vector3d(0.95, -0.55, 1.05), centre),
               vision::LookAt(Eigen::Vector3d(0.05, 0.0, 1.15), centre)};
  }

  // The three cameras' depth images (Kinect noise) of the door at X_BW_actual; `arm`: the arm and
  // clutter in view. The views point into this scene's buffers: valid until the next call.
  std::vector<vision::DepthView> Views(const Eigen::Isometry3d& X_BW_actual, bool arm, uint32_t seed) {
    std::vector<render::DepthRenderer::Instance> scene = {{door_mesh, X_BW_actual},
                                                          {table_mesh, Eigen::Isometry3d::Identity()}};
    if (arm) {
      scene.push_back({arm_mesh, Eigen::Isometry3d::Identity()});
      scene.push_back({box_mesh, Eigen::Isometry3d::Identity()});
    }
    std::mt19937 rng(seed);
    depths.resize(cameras.size());
    std::vector<vision::DepthView> views;
    for (size_t i = 0; i < cameras.size(); ++i) {
      renderer->Render(scene, cameras[i], &depths[i]);
      vision::ApplyDepthNoise(k, vision::DepthNoise{}, rng, &depths[i]);
      views.push_back({depths[i].data(), k, cameras[i]});
    }
    return views;
  }
  std::vector<std::vector<float>> depths;
};

// The largest displacement between two placements of the door over its vertices (m), and the
// angle between their rotations (rad).
inline void PoseError(const geometry::Mesh& mesh, const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double* max_m,
                      double* angle) {
  *max_m = 0.0;
  for (const auto& v : mesh.positions) *max_m = std::max(*max_m, (a * v.cast<double>() - b * v.cast<double>()).norm());
  *angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

}  // namespace avt::test
