// For the plugins of this tree that need the robot's chain. The robot is named once, in the
// cell's [robot]: without a `urdf` parameter the chain is the cell's (avt.robot-model/1: its URDF
// and base link, and its tool link for "tip_link" or the F/T sensor's for "sensor_link"; a
// `base_link` / tip parameter still picks another link of that URDF). With a `urdf` parameter the
// plugin loads it and, for the tool chain, declares it to the host, which refuses it when it is
// not the cell's robot (both chains in the message). What is missing or wrong is refused by key
// (the host reports the file, line and key).
#pragma once

#include <optional>
#include <string>

#include "avt/kinematics/chain.h"
#include "avt/sdk/sdk.h"

namespace avt::plugins {

inline std::optional<kinematics::Chain> ChainFromParams(const sdk::Host& host, const char* tip_key = "tip_link") {
  const bool tool_chain = std::string(tip_key) == "tip_link";
  avt_robot_model_t model;
  const bool from_cell = host.RobotModel(&model);
  std::string urdf = host.Path("urdf", "");
  const bool own_urdf = !urdf.empty();
  std::string base = host.String("base_link", "");
  std::string tip = host.String(tip_key, "");
  const bool base_given = !base.empty();
  if (!own_urdf && from_cell) {  // the cell's robot
    urdf = model.urdf;
    if (base.empty()) base = model.base_link;
    if (tip.empty()) tip = tool_chain ? model.tip_link : std::string(tip_key) == "sensor_link" ? model.sensor_link : "";
  }
  if (urdf.empty() || base.empty() || tip.empty()) {
    const char* key = urdf.empty() ? "urdf" : base.empty() ? "base_link" : tip_key;
    host.Reject(key, from_cell ? "is required (the cell's robot does not name it)"
                               : "is required (this host offers no robot model: name the robot's URDF chain)");
    return std::nullopt;
  }
  try {
    auto chain = kinematics::Chain::FromUrdfFile(urdf, base, tip);
    if (own_urdf && tool_chain) {  // a URDF of its own: it must be the cell's robot
      avt_robot_model_t mine{};
      mine.struct_size = sizeof mine;
      mine.joint_count = static_cast<uint32_t>(chain.num_joints());
      mine.urdf = urdf.c_str();
      mine.base_link = chain.base_link().c_str();
      mine.tip_link = chain.tip_link().c_str();
      for (int i = 0; i < chain.num_joints() && i < AVT_MAX_JOINTS; ++i) {
        mine.joint_names[i] = chain.joint(i).name.c_str();
        mine.lower[i] = chain.joint(i).lower;
        mine.upper[i] = chain.joint(i).upper;
        mine.velocity[i] = chain.joint(i).velocity;
      }
      if (!host.DeclareChain(mine)) return std::nullopt;  // the host has the reason, by key "urdf"
    }
    return chain;
  } catch (const std::exception& e) {
    host.Reject(own_urdf ? "urdf" : base_given ? "base_link" : tip_key, e.what());
    return std::nullopt;
  }
}

}  // namespace avt::plugins
