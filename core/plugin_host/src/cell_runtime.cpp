#include "avt/plugin_host/cell_runtime.h"

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "avt/plugin_host/robot_model.h"

namespace avt::plugin_host {

namespace {

bool Finite(const double* v, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

int Rank(const std::string& kind) { return kind == AVT_PLUGIN_KIND_CONTROLLER ? 1 : 0; }

}  // namespace

std::string PluginKind(const PluginRegistry& registry, const std::string& plugin_id) {
  const auto library = registry.LibraryFor(plugin_id);
  const avt_plugin_descriptor_t* d = library->Find(plugin_id);
  return d && d->kind ? d->kind : "";
}

CellRuntime::CellRuntime(const config::CellConfig& cell, const PluginRegistry& registry, LogSink sink,
                         const SimScene* sim_scene, Site site, bool paced)
    : sink_(std::move(sink)) {
  clock_.SetSimulated(true);
  clock_.SetPaced(paced);  // before any init: a plugin sees one is_simulated from init to deactivate
  const std::string file = cell.source.string();
  // the workpiece as avt.cell-state/1 reports it: xyz and rpy turned into a quaternion
  avt_pose_t workpiece_pose{};
  {
    const auto& X = cell.workpiece.X_BO;
    const double cr = std::cos(X.rpy[0] / 2), sr = std::sin(X.rpy[0] / 2), cp = std::cos(X.rpy[1] / 2),
                 sp = std::sin(X.rpy[1] / 2), cy = std::cos(X.rpy[2] / 2), sy = std::sin(X.rpy[2] / 2);
    const double w = cr * cp * cy + sr * sp * sy, x = sr * cp * cy - cr * sp * sy, y = cr * sp * cy + sr * cp * sy,
                 z = cr * cp * sy - sr * sp * cy;
    workpiece_pose = {{X.xyz[0], X.xyz[1], X.xyz[2]}, {w, x, y, z}};
  }
  // the cell's robot for avt.robot-model/1: named once, in [robot]
  if (!cell.robot.urdf.empty()) {
    try {
      robot_model_ = std::make_unique<RobotModel>(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link,
                                                  cell.robot.joints, cell.robot.home,
                                                  cell.tool ? cell.tool->sensor_link : std::string());
    } catch (const std::exception& e) {
      throw ConfigError(file, "robot.urdf", e.what());
    }
    robot_named_in_ = "[robot] in " + std::filesystem::path(file).filename().string();
  }
  std::vector<const config::PluginConfig*> here;  // the plugins this site runs
  for (const auto& pc : cell.plugins) {
    std::shared_ptr<PluginLibrary> library;
    try {
      library = registry.LibraryFor(pc.plugin_id);
    } catch (const ConfigError& e) {
      throw ConfigError(file, "plugins." + pc.name + ".plugin", e.reason(), pc.line);
    }
    if (site != Site::kBoth) {
      const avt_plugin_descriptor_t* d = library->Find(pc.plugin_id);
      const bool haptic = d && d->kind && std::strcmp(d->kind, AVT_PLUGIN_KIND_HAPTIC) == 0;
      if (haptic != (site == Site::kOperator)) continue;  // the other site's
    }
    here.push_back(&pc);
    auto instance = PluginInstance::Create(library, pc.plugin_id, pc.name, pc.params, &clock_, sink_,
                                           [&](InstanceHost& host) {
                                             host.SetCellState(&last_valid_state_, &have_valid_state_);
                                             host.SetWorkpiece(workpiece_pose, cell.workpiece.mesh.string());
                                             host.SetSimScene(sim_scene);
                                             if (robot_model_) host.SetRobotModel(&robot_model_->model(), robot_named_in_);
                                           });
    if (instance->kind() == AVT_PLUGIN_KIND_ROBOT) {
      if (robot_) throw ConfigError(file, "plugins." + pc.name, "a cell has one robot; '" + robot_->name() + "' is one already", pc.line);
      robot_ = instance.get();
    }
    if (instance->kind() == AVT_PLUGIN_KIND_CONTROLLER) {
      if (controller_) throw ConfigError(file, "plugins." + pc.name, "a cell has one controller; '" + controller_->name() + "' is one already", pc.line);
      controller_ = instance.get();
    }
    if (instance->kind() == AVT_PLUGIN_KIND_WRENCH && !wrench_sensor_) wrench_sensor_ = instance.get();
    if (instance->kind() == AVT_PLUGIN_KIND_HAPTIC) {
      if (haptic_) throw ConfigError(file, "plugins." + pc.name, "a cell has one haptic device; '" + haptic_->name() + "' is one already", pc.line);
      haptic_ = instance.get();
    }
    if (instance->kind() == AVT_PLUGIN_KIND_DEPTH) {
      DepthCamera camera;
      camera.instance = instance.get();
      camera.intrinsics.struct_size = sizeof camera.intrinsics;
      instance->depth()->get_intrinsics(instance->plugin(), &camera.intrinsics);
      instance->depth()->get_extrinsics(instance->plugin(), &camera.X_BC);
      const auto& k = camera.intrinsics;
      const bool pose_finite = Finite(camera.X_BC.position, 3) && Finite(camera.X_BC.orientation, 4);
      if (k.width == 0 || k.height == 0 || k.width > 8192 || k.height > 8192 || !(k.fx > 0.0) || !(k.fy > 0.0) ||
          !std::isfinite(k.cx) || !std::isfinite(k.cy) || !(k.max_depth_m > k.min_depth_m) || !pose_finite) {
        throw ConfigError(file, "plugins." + pc.name,
                          "the depth camera reports an unusable calibration (size, focal lengths, depth range or pose)",
                          pc.line);
      }
      depth_.push_back(camera);
    }
    instances_.push_back(std::move(instance));
  }
  if (controller_ && !robot_) {
    throw ConfigError(file, "plugins." + controller_->name(), "a controller needs a robot plugin in the cell");
  }
  std::stable_sort(instances_.begin(), instances_.end(),
                   [](const auto& a, const auto& b) { return Rank(a->kind()) < Rank(b->kind()); });

  // every period must be a whole number of base periods
  // (a site with none of the cell's plugins, e.g. a station with an ideal stylus, keeps the cell's)
  double shortest = 1e9;
  for (const auto* pc : here) shortest = std::min(shortest, pc->period_s);
  if (here.empty()) {
    for (const auto& pc : cell.plugins) shortest = std::min(shortest, pc.period_s);
  }
  if (!cell.plugins.empty()) base_period_s_ = shortest;
  for (const auto& instance : instances_) {
    const auto it = std::find_if(cell.plugins.begin(), cell.plugins.end(),
                                 [&](const auto& pc) { return pc.name == instance->name(); });
    const double ratio = it->period_s / base_period_s_;
    const double rounded = std::round(ratio);
    if (std::abs(ratio - rounded) > 1e-6 * rounded) {
      throw ConfigError(file, "plugins." + instance->name() + ".period",
                        "must be a whole multiple of the shortest period in the cell (" +
                            std::to_string(base_period_s_) + " s)", it->line);
    }
    ratios_.push_back(static_cast<uint64_t>(rounded));
    if (instance.get() == controller_) controller_ratio_ = static_cast<uint64_t>(rounded);
    if (instance.get() == haptic_) haptic_ratio_ = static_cast<uint64_t>(rounded);
    if (instance.get() == robot_) robot_ratio_ = static_cast<uint64_t>(rounded);
    if (instance.get() == wrench_sensor_) wrench_ratio_ = static_cast<uint64_t>(rounded);
  }
  robot_state_.struct_size = sizeof robot_state_;
  wrench_.struct_size = sizeof wrench_;
  controller_input_.struct_size = sizeof controller_input_;
  controller_input_.robot.struct_size = sizeof controller_input_.robot;
  controller_output_.struct_size = sizeof controller_output_;
  command_.struct_size = sizeof command_;
  haptic_state_.struct_size = sizeof haptic_state_;
  haptic_limits_.struct_size = sizeof haptic_limits_;
  if (haptic_) {
    if (!haptic_->haptic()) throw ConfigError(file, "plugins." + haptic_->name(), "the haptic plugin has no avt.haptic/1 extension");
    haptic_->haptic()->get_limits(haptic_->plugin(), &haptic_limits_);
  }
}

CellRuntime::~CellRuntime() { Deactivate(); }

PluginInstance* CellRuntime::Find(const std::string& name) const {
  for (const auto& instance : instances_) {
    if (instance->name() == name) return instance.get();
  }
  return nullptr;
}

void CellRuntime::Activate() {
  for (size_t i = 0; i < instances_.size(); ++i) {
    instances_[i]->Activate(static_cast<double>(ratios_[i]) * base_period_s_);
  }
}

void CellRuntime::Deactivate() {
  for (auto it = instances_.rbegin(); it != instances_.rend(); ++it) (*it)->Deactivate();
}

void CellRuntime::SetReference(const double p_ref[3], bool engaged) {
  std::memcpy(controller_input_.p_ref, p_ref, sizeof controller_input_.p_ref);
  controller_input_.flags |= AVT_CONTROLLER_INPUT_REFERENCE_VALID;
  controller_input_.reference_stamp_s = clock_.now_s();
  if (engaged) {
    controller_input_.flags |= AVT_CONTROLLER_INPUT_ENGAGED;
  } else {
    controller_input_.flags &= ~AVT_CONTROLLER_INPUT_ENGAGED;
  }
}

void CellRuntime::SetVision(double d, const double n[3]) {
  controller_input_.d = d;
  std::memcpy(controller_input_.n, n, sizeof controller_input_.n);
  controller_input_.flags |= AVT_CONTROLLER_INPUT_VISION_VALID;
  controller_input_.vision_stamp_s = clock_.now_s();
}

void CellRuntime::UpdateInstance(PluginInstance& instance, uint64_t ratio) {
  if (!instance.running() || tick_ % ratio != 0) return;
  avt_update_context_t context{};
  context.struct_size = sizeof context;
  context.tick = tick_ / ratio;
  context.time_s = clock_.now_s();
  context.period_s = static_cast<double>(ratio) * base_period_s_;
  if (!instance.Update(context)) instance.FinishStop();
  instance.host().DrainLog();
}

void CellRuntime::Settle(PluginInstance& instance) {
  if (instance.stop_pending()) instance.FinishStop();
}

void CellRuntime::ReadRobot() {
  robot_state_valid_ = false;
  robot_state_read_ = false;
  if (!robot_ || !robot_->running()) return;
  robot_state_.struct_size = sizeof robot_state_;
  const avt_status_t status = robot_->ReadRobotState(&robot_state_);
  Settle(*robot_);
  if (status != AVT_OK && status != AVT_ERROR_NOT_FINITE) return;
  robot_state_read_ = true;
  robot_fault_ = status == AVT_OK && (robot_state_.flags & AVT_ROBOT_STATE_FAULT);
  if (status != AVT_OK || robot_fault_) return;
  const uint32_t n = robot_state_.joint_count;
  if (n == 0 || n > AVT_MAX_JOINTS || !Finite(robot_state_.q, n) || !Finite(robot_state_.q_dot, n) ||
      !(robot_state_.flags & AVT_ROBOT_STATE_VALID)) {
    return;
  }
  robot_state_valid_ = true;
  last_valid_state_ = robot_state_;
  have_valid_state_ = true;
}

void CellRuntime::ReadWrench() {
  wrench_valid_ = false;
  wrench_read_ = false;
  if (!wrench_sensor_ || !wrench_sensor_->running()) return;
  wrench_.struct_size = sizeof wrench_;
  const avt_status_t status = wrench_sensor_->ReadWrench(&wrench_);
  Settle(*wrench_sensor_);
  if (status != AVT_OK && status != AVT_ERROR_NOT_FINITE) return;
  wrench_read_ = true;
  if (status != AVT_OK) return;
  if (!(wrench_.flags & AVT_WRENCH_VALID)) return;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(wrench_.force[i]) || !std::isfinite(wrench_.torque[i])) return;
  }
  wrench_valid_ = true;
}

void CellRuntime::ReadDepth() {
  for (auto& camera : depth_) {
    camera.fresh = false;
    if (!camera.instance->running()) continue;
    camera.frame.struct_size = sizeof camera.frame;
    const avt_status_t status = camera.instance->AcquireFrame(&camera.frame);
    if (status != AVT_OK) {
      Settle(*camera.instance);
      continue;
    }
    if (camera.frame.width != camera.intrinsics.width || camera.frame.height != camera.intrinsics.height ||
        !camera.frame.depth_m || !std::isfinite(camera.frame.stamp_s)) {
      ++camera.rejected;
      camera.instance->ReleaseFrame(&camera.frame);
      Settle(*camera.instance);
      continue;
    }
    camera.fresh = true;
    ++camera.frames;
  }
}

void CellRuntime::ReleaseDepth() {
  for (auto& camera : depth_) {
    if (!camera.fresh) continue;
    camera.fresh = false;
    camera.instance->ReleaseFrame(&camera.frame);
    Settle(*camera.instance);
  }
}

void CellRuntime::ReadHaptic() {
  haptic_valid_ = false;
  if (!haptic_ || !haptic_->running()) return;
  haptic_state_.struct_size = sizeof haptic_state_;
  const avt_status_t status = haptic_->ReadHapticState(&haptic_state_);
  Settle(*haptic_);
  if (status != AVT_OK) return;
  haptic_valid_ = true;
}

avt_status_t CellRuntime::WriteHapticForce(const double force[3]) {
  if (!haptic_ || !haptic_->running()) return AVT_ERROR_NOT_READY;
  const avt_status_t status = haptic_->WriteForce(force);
  Settle(*haptic_);
  return status;
}

uint32_t CellRuntime::robot_joint_count() const {
  return robot_ ? robot_->robot()->joint_count(robot_->plugin()) : 0u;
}

void CellRuntime::SetRtLog(RtLogFn fn, void* user) {
  rt_log_ = fn;
  rt_log_user_ = user;
  for (auto& instance : instances_) instance->host().SetRtLog(fn, user);
}

void CellRuntime::SetSimOperator(InstanceHost::SimHandFn fn, void* user) {
  for (auto& instance : instances_) instance->host().SetSimOperator(fn, user);
}

void CellRuntime::ForceHold(bool on, const char* reason) {
  forced_hold_ = on;
  if (on) forced_hold_reason_ = reason;
}

void CellRuntime::Hold(const char* reason) {
  holding_ = true;
  if (logged_hold_reason_ != reason) {
    hold_reason_ = reason;
    logged_hold_reason_ = reason;
    if (rt_log_) {
      rt_log_(rt_log_user_, AVT_LOG_WARNING, "cell", "robot held: ", reason);
    } else if (sink_) {
      sink_(AVT_LOG_WARNING, "cell", std::string("robot held: ") + reason);
    }
  }
  if (!robot_ || !robot_->running() || !have_valid_state_) return;
  command_.joint_count = last_valid_state_.joint_count;
  command_.stamp_s = clock_.now_s();
  for (uint32_t i = 0; i < AVT_MAX_JOINTS; ++i) {
    command_.q_c[i] = last_valid_state_.q[i];
    command_.q_dot_c[i] = 0.0;
  }
  command_.struct_size = sizeof command_;
  robot_->WriteCommand(&command_);
  Settle(*robot_);
}

void CellRuntime::StepController() {
  controller_stepped_ = false;
  if (tick_ % controller_ratio_ != 0) return;
  if (!controller_) return;  // no controller: nobody commands the robot
  controller_stepped_ = true;
  if (forced_hold_) {
    // the controller still runs (its state follows the robot) but its command is not used
    if (controller_->running() && robot_state_valid_) {
      controller_input_.time_s = clock_.now_s();
      controller_input_.robot = robot_state_;
      controller_input_.flags &= ~AVT_CONTROLLER_INPUT_ENGAGED;
      controller_output_.flags = 0;
      controller_output_.reason[0] = '\0';
      controller_output_.struct_size = sizeof controller_output_;
      controller_->Step(&controller_input_, &controller_output_);
      Settle(*controller_);
    }
    return Hold(forced_hold_reason_);
  }
  if (!controller_->running()) return Hold(controller_->ended() ? "the controller ended" : "the controller is stopped");
  if (!robot_state_valid_) return Hold("no valid robot state (missing, stale or not finite)");
  controller_input_.time_s = clock_.now_s();
  controller_input_.robot = robot_state_;
  controller_output_.flags = 0;
  controller_output_.reason[0] = '\0';
  controller_output_.struct_size = sizeof controller_output_;
  const avt_status_t status = controller_->Step(&controller_input_, &controller_output_);
  if (controller_->stop_pending()) {
    controller_->FinishStop();
    return Hold(controller_->ended() ? "the controller ended" : "the controller is stopped");
  }
  if (status == AVT_ERROR_NOT_READY) return Hold("the controller is not ready yet (AVT_ERROR_NOT_READY)");
  const avt_joint_command_t& c = controller_output_.command;
  if (c.joint_count != robot_state_.joint_count || !Finite(c.q_c, c.joint_count) ||
      !Finite(c.q_dot_c, c.joint_count)) {
    return Hold("the controller's command is not finite or has the wrong joint count");
  }
  holding_ = false;
  logged_hold_reason_ = nullptr;
  command_ = c;
  command_.struct_size = sizeof command_;
  const avt_status_t written = robot_->WriteCommand(&command_);
  Settle(*robot_);
  if (written < 0) Hold("the robot refused the command");
}

void CellRuntime::Step() {
  BeginStep();
  EndStep();
}

void CellRuntime::BeginStep() {
  clock_.Set(static_cast<double>(tick_) * base_period_s_);
  for (size_t i = 0; i < instances_.size(); ++i) {
    if (instances_[i].get() != controller_) UpdateInstance(*instances_[i], ratios_[i]);
  }
  ReadRobot();
  ReadWrench();
  ReadHaptic();
  ReadDepth();
}

void CellRuntime::EndStep() {
  if (controller_) UpdateInstance(*controller_, controller_ratio_);
  StepController();
  ReleaseDepth();
  ++tick_;
}

void CellRuntime::RunFor(double duration_s) {
  const auto ticks = static_cast<uint64_t>(std::llround(duration_s / base_period_s_));
  for (uint64_t k = 0; k < ticks; ++k) Step();
}

}  // namespace avt::plugin_host
