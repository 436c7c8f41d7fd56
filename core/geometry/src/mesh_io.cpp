#include <algorithm>
#include <cctype>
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

// COLLADA's <up_axis> (X_UP, Y_UP or Z_UP; Y_UP when absent, as the specification says), read from
// the file's <asset>; empty for other formats.
std::string ColladaUpAxis(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".dae") return {};
  std::ifstream in(file, std::ios::binary);
  std::string head(65536, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const size_t asset_end = head.find("</asset>");
  const size_t at = head.find("<up_axis>");
  if (at == std::string::npos || (asset_end != std::string::npos && at > asset_end)) return "Y_UP";
  const size_t start = head.find_first_not_of(" \t\r\n", at + 9);
  return start == std::string::npos ? "Y_UP" : head.substr(start, 4);
}

// The rotation that takes a COLLADA file's up axis to +z, the URDF's (and ROS's) up: a Z_UP file's
// coordinates are used as they are (assimp would turn them to its Y-up, 90 deg about x).
aiMatrix4x4 ToZUp(const std::string& up) {
  if (up == "Y_UP") return aiMatrix4x4(1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1);  // y -> z, z -> -y
  if (up == "X_UP") return aiMatrix4x4(0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1);  // x -> z, z -> -x
  return aiMatrix4x4();
}

bool NormalsUsable(const Mesh& mesh) {
  if (mesh.normals.size() != mesh.positions.size()) return false;
  for (const auto& n : mesh.normals) {
    if (!n.allFinite() || n.squaredNorm() < 0.25f) return false;  // zero in the file (STL exporters write 0 0 0)
  }
  return true;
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
  const std::string up = ColladaUpAxis(file);
  auto read = [&](bool generate_normals) {
    Assimp::Importer importer;
    importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);  // ToZUp instead
    unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;
    if (generate_normals) {  // the file's are missing or zero: flat ones, from the faces
      importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS);
      flags |= aiProcess_RemoveComponent | aiProcess_GenNormals;
    }
    const aiScene* scene = importer.ReadFile(file.string(), flags);
    if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode) {
      throw ConfigError(file.string(), "", std::string("cannot load the mesh: ") + importer.GetErrorString());
    }
    Mesh m;
    AppendNode(scene, scene->mRootNode, ToZUp(up), &m);
    return m;
  };
  Mesh mesh = read(false);
  if (mesh.triangles.empty()) throw ConfigError(file.string(), "", "the mesh has no triangles");
  if (!NormalsUsable(mesh)) mesh = read(true);
  if (!NormalsUsable(mesh)) mesh.normals.clear();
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
