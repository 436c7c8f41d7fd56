// For the plugins of this tree that need the robot's chain: read `urdf` (a path), `base_link` and a
// tip link from the instance's parameters and load it, or refuse the parameter that is missing or
// wrong (the host reports it with the file, line and key).
#pragma once

#include <optional>
#include <string>

#include "avt/kinematics/chain.h"
#include "avt/sdk/sdk.h"

namespace avt::plugins {

inline std::optional<kinematics::Chain> ChainFromParams(const sdk::Host& host, const char* tip_key = "tip_link") {
  const std::string urdf = host.Path("urdf", "");
  const std::string base = host.String("base_link", "");
  const std::string tip = host.String(tip_key, "");
  if (urdf.empty() || base.empty() || tip.empty()) {
    host.Reject(urdf.empty() ? "urdf" : base.empty() ? "base_link" : tip_key, "is required");
    return std::nullopt;
  }
  try {
    return kinematics::Chain::FromUrdfFile(urdf, base, tip);
  } catch (const std::exception& e) {
    host.Reject("urdf", e.what());
    return std::nullopt;
  }
}

}  // namespace avt::plugins
