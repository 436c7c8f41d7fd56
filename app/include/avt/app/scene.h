// The AV scene of a cell for the renderer: the robot from its URDF visuals, the workpiece and the
// table from the cell config, the state indicator on the end-effector in the supervisor's colours
// (docs/SAFETY.md), the stylus proxy, the goal marks and paths of a scenario drawn on the
// workpiece's surface, and a point cloud of the real scene coloured against the model.
//
// Until the vision issue's simulated cameras exist, the cloud is sampled from the scene's real
// surfaces (the workpiece where it really is — misplaced, if the scenario says so — and the table),
// area-uniform, with 1 mm of seeded Gaussian noise; each point carries its distance to the modelled
// surfaces (the workpiece at its nominal or registered pose, the table). Deterministic for a seed.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "avt/app/cell_run.h"
#include "avt/app/treatment_view.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/visuals.h"
#include "avt/render/renderer.h"
#include "avt/treatment/treatment_map.h"

namespace avt::app {

// How the cloud is drawn, as the operator asked (`--cloud-path`, `--cloud-stride`): path "" keeps
// the renderer's default (every point splatted on software GL, GL points on a GPU), "points" or
// "splat"; stride 0 keeps its own (1, or on the points path on software GL its budget's).
// Throws std::invalid_argument naming a path it does not know.
void SetCloudDrawing(render::Renderer* renderer, const std::string& path, int stride);

class AvScene {
 public:
  // Loads the meshes into `renderer` (its GL context current). Throws ConfigError naming files.
  AvScene(const config::CellConfig& cell, render::Renderer* renderer);

  // Goal marks (the points a scenario presses) and paths, from an operator script, projected on
  // the modelled workpiece.
  void SetScript(const config::OperatorScript& script, const Eigen::Vector3d& stylus_start);
  // Samples `points` cloud points from the real scene (the workpiece at X_BW_actual) and uploads
  // them. The model the distances are measured against is the workpiece at `X_BW_model`.
  void SimulateCloud(const Eigen::Isometry3d& X_BW_actual, const Eigen::Isometry3d& X_BW_model, size_t points,
                     uint32_t seed = 1);

  // Where the model of the workpiece is drawn (and the cloud's distances measured): the registered
  // pose, once there is one.
  void SetWorkpiecePose(const Eigen::Isometry3d& X_BW);

  // The treatment map on the workpiece (docs/TREATMENT.md), coloured as `shading` says, with its
  // legend at the left edge; the first call uploads the map's elements. `visible` false: not drawn.
  void SetTreatment(const treatment::TreatmentMap& map, const TreatmentShading& shading);
  void set_treatment_visible(bool visible) { treatment_visible_ = visible; }
  // the map's coverage as last coloured (SetTreatment computes it once for the legend)
  const treatment::Coverage& treatment_coverage() const { return treatment_coverage_; }
  // the map's elements a frame draws (0 while it is hidden)
  size_t treatment_drawn() const {
    return treatment_mesh_ < 0 || !treatment_visible_ ? 0 : renderer_->colored_drawn(treatment_mesh_);
  }

  render::Frame MakeFrame(const CellFrameState& state) const;
  const Eigen::Isometry3d& X_BW() const { return X_BW_; }
  Eigen::Vector3d WorkpieceCentre() const;
  const kinematics::Chain& chain() const { return chain_; }

 private:
  render::Renderer* renderer_;
  kinematics::Chain chain_;
  std::vector<kinematics::LinkVisual> visuals_;
  std::vector<int> visual_meshes_;
  int workpiece_mesh_ = -1, table_mesh_ = -1;
  Eigen::Isometry3d X_BW_ = Eigen::Isometry3d::Identity(), X_BT_table_ = Eigen::Isometry3d::Identity();
  geometry::Mesh workpiece_, table_;
  bool has_table_ = false;
  std::unique_ptr<geometry::MeshDistance> model_;
  int treatment_mesh_ = -1;
  bool treatment_visible_ = true;
  render::MapLegend treatment_legend_;
  treatment::Coverage treatment_coverage_;
  std::vector<std::array<float, 3>> treatment_rgb_;
  std::vector<uint8_t> treatment_drawn_;
  std::vector<Eigen::Vector3d> goals_;
  std::vector<std::vector<Eigen::Vector3d>> paths_;
};

}  // namespace avt::app
