// Point clouds on disk in PCL's PCD format, through PCL's own I/O (pcl::io), so that recordings
// open in PCL's tools (pcl_viewer) and any PCL program reads them. The only translation unit of
// the core that includes PCL (src/pcd_io.cpp): its headers cost ~15 s each to compile and an
// integrator should not need them to use avteleop.
//
// A depth frame is stored as an organized cloud (width x height points, one per pixel, in the
// camera's optical frame: x right, y down, z forward; NaN where the pixel has no depth) with the
// camera's calibrated pose X_BC as the PCD's VIEWPOINT — the file holds the frame and where it was
// seen from. Binary-compressed (LZF).
#pragma once

#include <filesystem>
#include <vector>

#include <Eigen/Geometry>

#include "avt/vision/depth_camera.h"

namespace avt::pcd {

// Writes `depth` (row-major k.width x k.height, m along the optical axis, 0/NaN invalid) as an
// organized cloud. Throws std::runtime_error naming the file when it cannot be written.
void WriteDepthFrame(const std::filesystem::path& file, const float* depth, const vision::CameraIntrinsics& k,
                     const Eigen::Isometry3d& X_BC);

struct DepthFrameFile {
  int width = 0, height = 0;
  std::vector<float> depth;  // m along the optical axis (the points' z), 0 where invalid
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();  // the file's VIEWPOINT
};

// Reads a frame written by WriteDepthFrame (or any organized PCD with x, y, z). Throws
// avt::ConfigError naming the file: not a PCD, not organized, no xyz, a non-finite viewpoint.
DepthFrameFile ReadDepthFrame(const std::filesystem::path& file);

// An unorganized cloud in B (the fused cloud), and back.
void WriteCloud(const std::filesystem::path& file, const std::vector<Eigen::Vector3d>& points_B);
std::vector<Eigen::Vector3d> ReadCloud(const std::filesystem::path& file);

}  // namespace avt::pcd
