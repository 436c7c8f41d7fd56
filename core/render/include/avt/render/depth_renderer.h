// Depth images of a scene for simulated depth cameras: the linear depth along the optical axis
// (m) of every pixel of a pinhole camera, 0 where no surface is within [near, far]. Renders into
// its own R32F framebuffer on the current GL context (EGL offscreen).
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"
#include "avt/geometry/pinhole.h"

namespace avt::render {

// Pixels outside [min_depth, max_depth] read 0.
using PinholeIntrinsics = geometry::PinholeCamera;

class DepthRenderer {
 public:
  explicit DepthRenderer(const PinholeIntrinsics& intrinsics);  // needs a current GL 3.3 context
  ~DepthRenderer();
  DepthRenderer(const DepthRenderer&) = delete;
  DepthRenderer& operator=(const DepthRenderer&) = delete;

  int AddMesh(const geometry::Mesh& mesh);
  struct Instance {
    int mesh;
    Eigen::Isometry3d X_B;
  };
  // X_BC: the camera's optical frame (z forward, x right, y down) in B. depth: width*height,
  // rows top to bottom.
  void Render(const std::vector<Instance>& instances, const Eigen::Isometry3d& X_BC, std::vector<float>* depth);
  const PinholeIntrinsics& intrinsics() const { return k_; }

 private:
  struct GpuMesh {
    unsigned vao = 0, vbo = 0, ebo = 0;
    int indices = 0;
  };
  PinholeIntrinsics k_;
  unsigned program_ = 0, fbo_ = 0, color_ = 0, depth_rb_ = 0;
  std::vector<GpuMesh> meshes_;
  std::vector<float> rows_;
};

}  // namespace avt::render
