#include "avt/plugin_host/robot_model.h"

#include <cmath>

#include "avt/kinematics/chain.h"

namespace avt::plugin_host {

RobotModel::RobotModel(const std::filesystem::path& urdf, const std::string& base_link, const std::string& tip_link,
                       int joints, const std::vector<double>& home, const std::string& sensor_link) {
  const auto chain = kinematics::Chain::FromUrdfFile(urdf, base_link, tip_link, joints);
  const int n = chain.num_joints();
  strings_[0] = std::filesystem::absolute(urdf).lexically_normal().string();
  strings_[1] = base_link;
  strings_[2] = tip_link;
  strings_[3] = sensor_link;
  model_.struct_size = sizeof model_;
  model_.joint_count = static_cast<uint32_t>(n);
  model_.urdf = strings_[0].c_str();
  model_.base_link = strings_[1].c_str();
  model_.tip_link = strings_[2].c_str();
  model_.sensor_link = strings_[3].c_str();
  for (int i = 0; i < n && i < AVT_MAX_JOINTS; ++i) {
    const auto& joint = chain.joint(i);
    const auto k = static_cast<size_t>(i);
    strings_[4 + k] = joint.name;
    model_.joint_names[i] = strings_[4 + k].c_str();
    model_.lower[i] = joint.lower;
    model_.upper[i] = joint.upper;
    model_.velocity[i] = joint.velocity;
    // home, or mid-range (a continuous joint: 0), as CONFIG.md documents robot.home
    const bool bounded = std::isfinite(joint.lower) && std::isfinite(joint.upper);
    model_.home[i] = k < home.size() ? home[k] : bounded ? 0.5 * (joint.lower + joint.upper) : 0.0;
  }
}

}  // namespace avt::plugin_host
