#include "avt/app/snapshot.h"

#include <cstdio>

#include "avt/app/cell_run.h"
#include "avt/app/scene.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "avt/kinematics/rpy.h"
#include "avt/render/egl_context.h"
#include "avt/render/renderer.h"
#include "placement.h"

namespace avt::app {

SnapshotResult Snapshot(const SnapshotOptions& o, const std::filesystem::path& png) {
  config::ScenarioConfig scenario;
  config::CellConfig cell;
  if (!o.scenario.empty()) {
    scenario = config::LoadScenarioConfig(o.scenario);
    cell = config::LoadCellConfig(scenario.cell);
  } else {
    cell = config::LoadCellConfig(o.cell.empty() ? config::DefaultCellConfigPath() : o.cell);
  }
  // the cell at time T: a run in simulated time up to T, keeping the last control period's state
  CellFrameState state;
  state.SetJoints(cell.robot.home);
  bool have_vision_pose = false;
  Eigen::Isometry3d X_BW_vision = Eigen::Isometry3d::Identity();
  if (o.time > 0.0) {
    CellRunOptions run;
    ApplyScenario(scenario, &run);
    run.duration_s = o.time;
    run.on_period = [&](const CellFrameState& s) { state = s; };
    X_BW_vision = RunCell(cell, run, {}).X_BW_vision;
    have_vision_pose = true;
  }
  render::EglContext context;
  const std::string& name = context.renderer();
  const bool software = name.find("llvmpipe") != std::string::npos || name.find("softpipe") != std::string::npos;
  render::Renderer renderer(software);
  AvScene scene(cell, &renderer);
  if (have_vision_pose) scene.SetWorkpiecePose(X_BW_vision);  // the model where vision put it
  if (scenario.has_operator) {
    kinematics::JointVector q(scene.chain().num_joints());
    for (int i = 0; i < q.size(); ++i) q[i] = i < static_cast<int>(cell.robot.home.size()) ? cell.robot.home[static_cast<size_t>(i)] : 0.0;
    scene.SetScript(scenario.operator_script, scene.chain().ForwardKinematics(q).translation());
  }
  if (o.cloud_points > 0) {
    Eigen::Isometry3d actual = ToIsometry(cell.workpiece.X_BO);
    const Eigen::Isometry3d model = scene.X_BW();  // nominal, or registered after a run
    if (scenario.misplaced) {
      const auto& m = scenario.misplacement;
      actual.translation() += Eigen::Vector3d(m.offset_xyz[0], m.offset_xyz[1], m.offset_xyz[2]);
      actual.linear() = actual.linear() * kinematics::RotationFromRpy({m.offset_rpy[0], m.offset_rpy[1], m.offset_rpy[2]});
    }
    scene.SimulateCloud(actual, model, o.cloud_points);
  }
  render::Camera camera = render::Camera::Named(o.view, scene.WorkpieceCentre());
  camera.zoom = o.zoom;
  render::Frame frame = scene.MakeFrame(state);
  frame.coloring = o.coloring;
  frame.legend = o.legend;
  frame.show_cloud = o.cloud_points > 0;
  if (o.coloring == render::CloudColoring::kHeight) frame.range = {0.15f, 0.45f};
  if (o.coloring == render::CloudColoring::kDepth) frame.range = {1.0f, 3.0f};
  render::OffscreenTarget target(o.width, o.height);
  target.Bind();
  renderer.Render(frame, camera, o.width, o.height);
  render::WritePng(target.Read(), png);
  SnapshotResult r;
  r.renderer = name;
  r.time = state.t;
  r.indicator = state.indicator;
  return r;
}

}  // namespace avt::app
