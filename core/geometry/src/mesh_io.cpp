#include <cstdio>
#include <fstream>
#include <string>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "avt/base/input_file.h"
#include "avt/base/error.h"
#include "avt/geometry/mesh.h"

namespace avt::geometry {

namespace {

void AppendNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, Mesh* out) {
  const aiMatrix4x4 X = parent * node->mTransformation;
  aiMatrix3x3 R(X);
  R.Inverse().Transpose();  // normals transform by the inverse transpose
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
    const auto offset = static_cast<uint32_t>(out->positions.size());
    for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
      const aiVector3D p = X * mesh->mVertices[i];
      out->positions.emplace_back(p.x, p.y, p.z);
      if (mesh->HasNormals()) {
        aiVector3D n = R * mesh->mNormals[i];
        n.Normalize();
        out->normals.emplace_back(n.x, n.y, n.z);
      }
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by triangulation
      out->triangles.push_back({offset + face.mIndices[0], offset + face.mIndices[1],
                                offset + face.mIndices[2]});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) AppendNode(scene, node->mChildren[c], X, out);
}

}  // namespace

void WriteObj(const Mesh& mesh, const std::filesystem::path& file, std::string_view header) {
  std::string text;
  text.reserve(mesh.num_vertices() * 64 + mesh.num_triangles() * 32);
  size_t start = 0;
  while (start < header.size()) {
    size_t end = header.find('\n', start);
    if (end == std::string_view::npos) end = header.size();
    text += "# ";
    text += header.substr(start, end - start);
    text += '\n';
    start = end + 1;
  }
  char line[128];
  for (const auto& p : mesh.positions) {
    std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", p.x(), p.y(), p.z());
    text += line;
  }
  const bool normals = mesh.normals.size() == mesh.positions.size();
  if (normals) {
    for (const auto& n : mesh.normals) {
      std::snprintf(line, sizeof line, "vn %.6f %.6f %.6f\n", n.x(), n.y(), n.z());
      text += line;
    }
  }
  for (const auto& t : mesh.triangles) {
    if (normals) {
      std::snprintf(line, sizeof line, "f %u//%u %u//%u %u//%u\n", t[0] + 1, t[0] + 1, t[1] + 1,
                    t[1] + 1, t[2] + 1, t[2] + 1);
    } else {
      std::snprintf(line, sizeof line, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    text += line;
  }
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw ConfigError(file.string(), "", "cannot write the mesh file");
  out << text;
  if (!out) throw ConfigError(file.string(), "", "error while writing the mesh file");
}

Mesh LoadMesh(const std::filesystem::path& file) {
  CheckInputFile(file, kMeshInput);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode) {
    throw ConfigError(file.string(), "", std::string("cannot load the mesh: ") + importer.GetErrorString());
  }
  Mesh mesh;
  AppendNode(scene, scene->mRootNode, aiMatrix4x4(), &mesh);
  if (mesh.triangles.empty()) throw ConfigError(file.string(), "", "the mesh has no triangles");
  if (mesh.normals.size() != mesh.positions.size()) mesh.normals.clear();
  for (const auto& p : mesh.positions) {
    if (!p.allFinite()) throw ConfigError(file.string(), "", "the mesh has non-finite vertices");
  }
  // a mesh whose every triangle has zero area has no surface: {d, n}, the wall and vision would
  // measure nothing (before: d = 0 everywhere)
  size_t usable = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(), b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    if ((b - a).cross(c - a).norm() > 1e-18) ++usable;
  }
  if (usable == 0) {
    throw ConfigError(file.string(), "", "the mesh has no triangle of non-zero area (" +
                                             std::to_string(mesh.triangles.size()) + " triangles, all degenerate)");
  }
  return mesh;
}

}  // namespace avt::geometry
