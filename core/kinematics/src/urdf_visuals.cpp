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

}  // namespace

std::vector<LinkVisual> LoadVisuals(const std::filesystem::path& urdf, const Chain& chain) {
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
      std::string file = mesh->filename;
      if (file.rfind("file://", 0) == 0) file = file.substr(7);
      v.mesh = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : urdf.parent_path() / file;
      if (!std::filesystem::exists(v.mesh)) {
        throw ConfigError(urdf.string(), "link " + link->name + " visual", "mesh not found: " + v.mesh.string());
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
