#include "scenario_scene.h"

#include <algorithm>

#include "avt/geometry/abi_pose.h"
#include "avt/kinematics/rpy.h"

namespace avt::app {

namespace {

Eigen::Isometry3d Offset(const Eigen::Isometry3d& nominal, const std::array<double, 3>& xyz, const std::array<double, 3>& rpy) {
  Eigen::Isometry3d X = nominal;
  X.translation() += Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  X.linear() = nominal.linear() * kinematics::RotationFromRpy({rpy[0], rpy[1], rpy[2]});
  return X;
}


}  // namespace

ScenarioScene::ScenarioScene(const Eigen::Isometry3d& X_BW_initial, const Eigen::Isometry3d& X_BW_nominal,
                             const std::vector<config::WorkpieceMove>* moves,
                             const std::vector<config::SceneObject>* objects)
    : initial_(X_BW_initial), nominal_(X_BW_nominal) {
  if (moves) {
    for (const auto& m : *moves) moves_.emplace_back(m.at, Offset(nominal_, m.offset_xyz, m.offset_rpy));
  }
  if (objects) objects_ = *objects;
}

Eigen::Isometry3d ScenarioScene::WorkpieceAt(double t) const {
  Eigen::Isometry3d X = initial_;
  for (const auto& [at, pose] : moves_) {
    if (t + 1e-9 >= at) X = pose;
  }
  return X;
}

bool ScenarioScene::WorkpiecePose(avt_pose_t* X_BW) const {
  *X_BW = geometry::ToAbiPose(WorkpieceAt(now()));
  return true;
}

bool ScenarioScene::Object(uint32_t index, avt_sim_object_t* object) const {
  if (index >= objects_.size()) return false;
  const config::SceneObject& o = objects_[index];
  const double t = now();
  object->shape = o.shape == config::SceneObject::Shape::kBox ? AVT_SIM_SHAPE_BOX : AVT_SIM_SHAPE_CYLINDER;
  object->visible = t >= o.appear && t < o.vanish ? 1u : 0u;
  for (int i = 0; i < 3; ++i) object->size[i] = o.size[static_cast<size_t>(i)];
  const double s = o.end > o.start ? std::clamp((t - o.start) / (o.end - o.start), 0.0, 1.0) : (t >= o.start ? 1.0 : 0.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = kinematics::RotationFromRpy({o.rpy[0], o.rpy[1], o.rpy[2]});
  X.translation() = (1.0 - s) * Eigen::Vector3d(o.xyz[0], o.xyz[1], o.xyz[2]) + s * Eigen::Vector3d(o.to[0], o.to[1], o.to[2]);
  object->X_B = geometry::ToAbiPose(X);
  return true;
}

}  // namespace avt::app
