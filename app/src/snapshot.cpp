#include "avt/app/snapshot.h"

#include <chrono>
#include <cstdio>
#include <optional>
#include <thread>

#include "avt/app/cell_run.h"
#include "avt/app/treatment_run.h"
#include "avt/app/treatment_view.h"
#include "avt/base/error.h"
#include "avt/geometry/mesh.h"
#include "avt/app/scene.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "avt/kinematics/rpy.h"
#include "avt/render/egl_context.h"
#include "avt/render/renderer.h"
#include "avt/app/xr.h"
#include "avt/xr/headset.h"
#include "placement.h"

namespace avt::app {

bool ParseShading(const std::string& name, TreatmentShading* shading) {
  if (name == "band") {
    shading->band = true;
    return true;
  }
  shading->band = false;
  return treatment::ParseQuantity(name, &shading->quantity);
}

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
  TreatmentShading shading;
  if (!o.treatment.empty() && !ParseShading(o.treatment, &shading)) {
    throw ConfigError("", "treatment", "'" + o.treatment + "': one of force_time, dwell, passes, band");
  }
  std::optional<treatment::TreatmentMap> map;
  if (!o.treatment.empty()) map.emplace(geometry::LoadMesh(cell.workpiece.mesh), TreatmentParamsOf(cell));
  // a vision cell: the cameras' cloud as the GUI shows it (the last before T), not a sampled one
  const bool cameras = cell.vision.line > 0 && o.cloud_points > 0;
  cell::CloudExchange camera_cloud;
  std::vector<render::CloudPoint> shown_cloud;
  if (o.time > 0.0) {
    CellRunOptions run;
    ApplyScenario(scenario, &run);
    run.duration_s = o.time;
    run.on_period = [&](const CellFrameState& s) {
      state = s;
      if (cameras && camera_cloud.Take()) shown_cloud = camera_cloud.Read();
    };
    if (cameras) run.cloud_out = &camera_cloud;
    if (map) run.treatment = &*map;
    X_BW_vision = RunCell(cell, run, {}).X_BW_vision;
    have_vision_pose = true;
  }
  render::EglContext context;
  const std::string& name = context.renderer();
  const bool software = name.find("llvmpipe") != std::string::npos || name.find("softpipe") != std::string::npos;
  render::Renderer renderer(software);
  SetCloudDrawing(&renderer, o.cloud_path, o.cloud_stride);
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
    if (!cameras) scene.SimulateCloud(actual, model, o.cloud_points);
  }
  if (cameras) {  // (a vision thread's last cloud may come after the last period: taken here)
    if (camera_cloud.Take()) shown_cloud = camera_cloud.Read();
    renderer.SetCloud(shown_cloud);
  }
  if (map) scene.SetTreatment(*map, shading);
  render::Camera camera = render::Camera::Named(o.view, scene.WorkpieceCentre());
  camera.zoom = o.zoom;
  render::Frame frame = scene.MakeFrame(state);
  frame.coloring = o.coloring;
  frame.legend = o.legend;
  frame.show_cloud = o.cloud_points > 0;
  if (o.coloring == render::CloudColoring::kHeight) frame.range = {0.15f, 0.45f};
  if (o.coloring == render::CloudColoring::kDepth) frame.range = {1.0f, 3.0f};
  SnapshotResult r;
  if (o.xr) {
    frame.legend = false;  // the legend's 2-D overlay has no place in a stereo view (the panel is the headset's 2-D)
    xr::HeadsetOptions ho;
    ho.graphics.api = xr::GraphicsApi::kEgl;
    ho.graphics.egl_display = context.native_display();
    ho.graphics.egl_config = context.native_config();
    ho.graphics.egl_context = context.native_context();
    ho.width = o.width;
    ho.height = o.height;
    ho.validation = o.xr_validation;
    xr::Headset headset(ho);
    XrPresenter presenter(&headset, &renderer, scene.WorkpieceCentre());
    SetCloudDrawing(&renderer, o.cloud_path, o.cloud_stride);
    presenter.SetZoom(o.zoom);
    std::array<render::Image, 2> eyes;
    const auto panel = StatusPanel(state, o.zoom, false);
    // the session goes IDLE -> READY -> begun within a few frames; bounded in frames and in time
    bool done = false;
    for (int i = 0; i < 600 && !done; ++i) {
      const XrFrameResult f = presenter.Frame(frame, panel, 0, 0, &eyes);
      if (!f.submitted) {
        if (!headset.ended().empty()) throw xr::XrError("snapshot --xr: " + headset.ended(), 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      done = f.rendered && f.timing.views_valid;
    }
    if (!done) throw xr::XrError("snapshot --xr: the session rendered no frame in 600 iterations", 0);
    render::WritePng(eyes[0], png);
    render::WritePng(eyes[1], o.right_png);
    r.xr_runtime = headset.runtime();
    r.xr_system = headset.system();
    r.eye_width = headset.eye_width();
    r.eye_height = headset.eye_height();
    r.xr_frames = headset.stats().frames;
    r.xr_errors = headset.messages().errors;
    headset.ExitSession();  // to EXITING: a clean end of the session
  } else {
    render::OffscreenTarget target(o.width, o.height);
    target.Bind();
    renderer.Render(frame, camera, o.width, o.height);
    render::WritePng(target.Read(), png);
  }
  r.renderer = name;
  r.cloud_points = renderer.cloud_size();  // (no SetCloud without a cloud: 0)
  r.camera_cloud = cameras;
  r.treatment_drawn = scene.treatment_drawn();
  r.time = state.t;
  r.indicator = state.indicator;
  return r;
}

}  // namespace avt::app
