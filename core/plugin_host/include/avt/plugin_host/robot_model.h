// The robot behind avt.robot-model/1: a URDF chain as the ABI's struct, owning its strings.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "avt/abi.h"

namespace avt::plugin_host {

class RobotModel {
 public:
  // Loads the chain base -> tip of `urdf` (`joints` > 0: it must have that many moving joints).
  // `home`: rad per joint; shorter or empty: mid-range (0 for a continuous joint). Throws what the
  // URDF loader throws (a message naming the file).
  RobotModel(const std::filesystem::path& urdf, const std::string& base_link, const std::string& tip_link, int joints,
             const std::vector<double>& home, const std::string& sensor_link);
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

  // Valid as long as this object.
  const avt_robot_model_t& model() const { return model_; }

 private:
  avt_robot_model_t model_{};
  std::array<std::string, 4 + AVT_MAX_JOINTS> strings_;
};

}  // namespace avt::plugin_host
