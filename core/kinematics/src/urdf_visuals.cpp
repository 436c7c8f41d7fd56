#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include <urdf_parser/urdf_parser.h>

#include "avt/base/input_file.h"
#include "avt/base/error.h"
#include "avt/kinematics/visuals.h"

namespace avt::kinematics {

namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}

// The <name> of a package.xml (empty when there is none or it has none).
std::string PackageName(const std::filesystem::path& folder) {
  std::ifstream in(folder / "package.xml");
  if (!in) return {};
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t open = text.find("<name>");
  const size_t close = open == std::string::npos ? std::string::npos : text.find("</name>", open);
  if (close == std::string::npos) return {};
  std::string name = text.substr(open + 6, close - open - 6);
  const auto first = name.find_first_not_of(" \t\r\n"), last = name.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? std::string() : name.substr(first, last - first + 1);
}

bool IsPackage(const std::filesystem::path& folder, const std::string& name) {
  std::error_code ec;
  if (!std::filesystem::exists(folder / "package.xml", ec)) return false;
  const std::string declared = PackageName(folder);
  return declared == name || (declared.empty() && folder.filename() == name);
}

bool FindPackage(const std::filesystem::path& folder, const std::string& name, int depth, std::filesystem::path* out) {
  if (IsPackage(folder, name)) {
    *out = folder;
    return true;
  }
  if (depth == 0) return false;
  std::error_code ec;
  std::vector<std::filesystem::path> children;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    if (entry.is_directory(ec) && entry.path().filename().string()[0] != '.') children.push_back(entry.path());
  }
  std::sort(children.begin(), children.end());
  for (const auto& child : children) {
    if (FindPackage(child, name, depth - 1, out)) return true;
  }
  return false;
}

}  // namespace

PackagePaths PackagePaths::WithEnvironment(std::vector<std::pair<std::string, std::filesystem::path>> named) {
  PackagePaths p;
  p.named = std::move(named);
  if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
    std::stringstream items(env);
    for (std::string item; std::getline(items, item, ':');) {
      if (!item.empty()) p.search.emplace_back(item);
    }
  }
  return p;
}

std::filesystem::path ResolveMeshUri(const std::string& uri, const std::filesystem::path& urdf,
                                     const PackagePaths& packages, const std::string& where) {
  constexpr std::string_view kPackage = "package://";
  if (uri.rfind(kPackage, 0) == 0) {
    const std::string rest = uri.substr(kPackage.size());
    const size_t slash = rest.find('/');
    if (slash == std::string::npos || slash == 0) {
      throw ConfigError(urdf.string(), where, "'" + uri + "' is not package://NAME/PATH");
    }
    const std::string name = rest.substr(0, slash), path = rest.substr(slash + 1);
    for (const auto& [n, folder] : packages.named) {
      if (n == name) return folder / path;
    }
    std::filesystem::path found;
    for (const auto& folder : packages.search) {
      if (FindPackage(folder, name, 3, &found)) return found / path;
    }
    std::string searched = "the cell's [packages] table (";
    for (size_t i = 0; i < packages.named.size(); ++i) searched += (i ? ", " : "") + packages.named[i].first;
    searched += packages.named.empty() ? "none)" : ")";
    searched += packages.search.empty() ? "; ROS_PACKAGE_PATH is not set" : "; ROS_PACKAGE_PATH:";
    for (const auto& folder : packages.search) searched += " " + folder.string();
    throw ConfigError(urdf.string(), where,
                      "package '" + name + "' of '" + uri + "' not found (searched " + searched +
                          "): name its folder in the cell's [packages] table, or add the folder that holds it to ROS_PACKAGE_PATH");
  }
  std::string file = uri;
  if (file.rfind("file://", 0) == 0) file = file.substr(7);
  return std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : urdf.parent_path() / file;
}

std::vector<LinkVisual> LoadVisuals(const std::filesystem::path& urdf, const Chain& chain, const PackagePaths& packages) {
  const std::string text = ReadInputFile(urdf, kUrdfInput);
  if (!IsValidUtf8(text)) throw ConfigError(urdf.string(), "", "not valid UTF-8 text: not a URDF");
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  if (!model) throw ConfigError(urdf.string(), "", "the URDF does not parse");
  std::map<std::string, int> chain_joint;
  for (int i = 0; i < chain.num_joints(); ++i) chain_joint[chain.joint(i).name] = i;

  std::vector<LinkVisual> out;
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  for (const auto& link : links) {
    std::vector<urdf::VisualSharedPtr> visuals = link->visual_array;
    if (visuals.empty() && link->visual) visuals.push_back(link->visual);
    if (visuals.empty()) continue;
    // walk up to the base or to a moving joint of the chain, composing the fixed transforms
    Eigen::Isometry3d X_AL = Eigen::Isometry3d::Identity();
    int anchor = -1;
    bool reaches_base = link->name == chain.base_link();
    for (urdf::LinkConstSharedPtr l = link; l && !reaches_base;) {
      const urdf::JointConstSharedPtr joint = l->parent_joint;
      if (!joint) break;  // the root, and it is not the chain's base: not part of this robot's chain
      const auto it = chain_joint.find(joint->name);
      if (it != chain_joint.end()) {
        anchor = it->second;
        reaches_base = true;
        break;
      }
      X_AL = ToIsometry(joint->parent_to_joint_origin_transform) * X_AL;  // a fixed (or branch, at 0) joint
      l = model->getLink(joint->parent_link_name);
      reaches_base = l && l->name == chain.base_link();
    }
    if (!reaches_base) continue;
    for (const auto& visual : visuals) {
      if (!visual || !visual->geometry || visual->geometry->type != urdf::Geometry::MESH) continue;
      const auto* mesh = static_cast<const urdf::Mesh*>(visual->geometry.get());
      LinkVisual v;
      v.link = link->name;
      const std::string where = "link " + link->name + " visual";
      v.mesh = ResolveMeshUri(mesh->filename, urdf, packages, where);
      if (!std::filesystem::exists(v.mesh)) {
        throw ConfigError(urdf.string(), where, "mesh not found: " + v.mesh.string() +
                                                    (v.mesh.string() != mesh->filename ? " (from '" + mesh->filename + "')" : ""));
      }
      v.scale = Eigen::Vector3d(mesh->scale.x, mesh->scale.y, mesh->scale.z);
      if (visual->material) {
        const auto& c = visual->material->color;
        v.rgba = {c.r, c.g, c.b, c.a};
      }
      v.anchor = anchor;
      v.X_AV = X_AL * ToIsometry(visual->origin);
      out.push_back(std::move(v));
    }
  }
  return out;
}

void VisualPoses(const Chain& chain, const std::vector<LinkVisual>& visuals, const JointVector& q,
                 std::vector<Eigen::Isometry3d>* X_BV) {
  std::array<Eigen::Isometry3d, kMaxJoints> X_BL;
  chain.LinkPoses(q, &X_BL);
  X_BV->resize(visuals.size());
  for (size_t i = 0; i < visuals.size(); ++i) {
    const auto& v = visuals[i];
    (*X_BV)[i] = v.anchor < 0 ? v.X_AV : X_BL[static_cast<size_t>(v.anchor)] * v.X_AV;
  }
}

}  // namespace avt::kinematics
