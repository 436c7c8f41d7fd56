// libFuzzer target: the URDF chain loader (urdfdom, then our checks of the chain).
#include <cstdint>
#include <string_view>

#include "avt/base/error.h"
#include "avt/kinematics/chain.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view xml(reinterpret_cast<const char*>(data), size);
  try {
    const auto chain = avt::kinematics::Chain::FromUrdfString(xml, "fuzz.urdf", "base_link", "tool0");
    avt::kinematics::JointVector q = avt::kinematics::JointVector::Zero(chain.num_joints());
    (void)chain.ForwardKinematics(q);
  } catch (const avt::ConfigError&) {
  }
  return 0;
}
