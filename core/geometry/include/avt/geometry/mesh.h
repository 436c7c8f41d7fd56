// Triangle meshes, in metres, in the frame of the object they describe.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace avt::geometry {

struct Mesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;  // one per position, or empty
  std::vector<std::array<uint32_t, 3>> triangles;

  size_t num_vertices() const { return positions.size(); }
  size_t num_triangles() const { return triangles.size(); }
  Eigen::AlignedBox3f Bounds() const;
  // Appends `other` moved by X (pose of other's frame in this mesh's frame).
  void Append(const Mesh& other, const Eigen::Isometry3d& X = Eigen::Isometry3d::Identity());
};

// A box of `size` (m) centred at X's origin, axes along X's. Flat normals (24 vertices).
Mesh MakeBox(const Eigen::Vector3d& size, const Eigen::Isometry3d& X = Eigen::Isometry3d::Identity());

// A closed cylinder from point a to point b with flat caps.
Mesh MakeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                  int segments = 32);

// Writes Wavefront OBJ ("v", "vn", "f a//a ...") with 6 decimals: the same mesh always gives the
// same bytes. `header` lines are written as comments first. Throws avt::ConfigError on I/O error.
void WriteObj(const Mesh& mesh, const std::filesystem::path& file, std::string_view header);

// Loads any mesh file assimp reads (OBJ, STL, PLY, DAE, ...), triangulated, all meshes of the file
// merged in its root frame. Throws avt::ConfigError naming the file and assimp's reason.
Mesh LoadMesh(const std::filesystem::path& file);

}  // namespace avt::geometry
