// The simulated cell's truth behind avt.sim-scene/1: where the workpiece really is over a scenario
// (misplaced at the start, bumped during the run) and the scenario's non-modelled objects. The
// simulated sensors see this world; vision finds out about it only through the cameras.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "avt/config/scenario_config.h"
#include "avt/plugin_host/cell_runtime.h"

namespace avt::app {

// The scenario's world for simulated sensors. Allocates nothing after construction.
class ScenarioScene final : public plugin_host::SimScene {
 public:
  ScenarioScene(const Eigen::Isometry3d& X_BW_initial, const Eigen::Isometry3d& X_BW_nominal,
                const std::vector<config::WorkpieceMove>* moves, const std::vector<config::SceneObject>* objects);
  void SetClock(const plugin_host::CellRuntime* runtime) { runtime_ = runtime; }
  // where the workpiece really is at `t`
  Eigen::Isometry3d WorkpieceAt(double t) const;

  bool WorkpiecePose(avt_pose_t* X_BW) const override;
  uint32_t ObjectCount() const override { return static_cast<uint32_t>(objects_.size()); }
  bool Object(uint32_t index, avt_sim_object_t* object) const override;

 private:
  double now() const { return runtime_ ? runtime_->time_s() : 0.0; }
  Eigen::Isometry3d initial_, nominal_;
  std::vector<std::pair<double, Eigen::Isometry3d>> moves_;
  std::vector<config::SceneObject> objects_;
  const plugin_host::CellRuntime* runtime_ = nullptr;
};

}  // namespace avt::app
