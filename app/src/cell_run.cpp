#include "avt/app/cell_run.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <thread>
#include <cstdio>
#include <fstream>
#include <limits>

#include "avt/base/error.h"
#include "placement.h"
#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/rpy.h"
#include "avt/plugin_host/cell_runtime.h"
#include "avt/app/scripted_operator.h"
#include "avt/control/task_priority_controller.h"

namespace avt::app {

CellRunSummary RunCell(const config::CellConfig& nominal_cell, const CellRunOptions& options,
                       const std::filesystem::path& log_file) {
  // where the workpiece really is (the simulated sensors see it there) and where vision thinks
  config::CellConfig cell = nominal_cell;
  Eigen::Isometry3d X_BW_vision = ToIsometry(nominal_cell.workpiece.X_BO);
  if (options.misplacement) {
    const auto& m = *options.misplacement;
    Eigen::Isometry3d X_BW = ToIsometry(nominal_cell.workpiece.X_BO);
    X_BW.translation() += Eigen::Vector3d(m.offset_xyz[0], m.offset_xyz[1], m.offset_xyz[2]);
    X_BW.linear() = X_BW.linear() * kinematics::RotationFromRpy({m.offset_rpy[0], m.offset_rpy[1], m.offset_rpy[2]});
    const auto p = kinematics::PoseVector(X_BW);
    cell.workpiece.X_BO.xyz = {p[0], p[1], p[2]};
    cell.workpiece.X_BO.rpy = {p[3], p[4], p[5]};
    if (m.registered) X_BW_vision = X_BW;
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const auto chain = kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link,
                                                      cell.robot.joints);
  geometry::MeshDistance vision(geometry::LoadMesh(cell.workpiece.mesh));
  vision.SetPose(X_BW_vision);

  const plugin_host::PluginRegistry registry;
  plugin_host::CellRuntime runtime(cell, registry);
  if (!runtime.has_controller() || !runtime.has_robot()) {
    throw ConfigError(cell.source.string(), "plugins", "a closed-loop run needs a robot and a controller plugin");
  }
  runtime.Activate();

  if (!log_file.parent_path().empty()) std::filesystem::create_directories(log_file.parent_path());
  std::ofstream log(log_file);
  if (!log) throw ConfigError(log_file.string(), "", "cannot write the log");
  const int n = chain.num_joints();
  log << "t";
  for (int i = 0; i < n; ++i) log << ",q" << (i + 1);
  log << ",x,y,z,roll,pitch,yaw,x_ref,y_ref,z_ref,roll_ref,pitch_ref,d,nx,ny,nz,phi_d,approach_active,fx,fy,fz,"
         "force_normal,haptic_fx,haptic_fy,haptic_fz,qdd_level1,qdd_level2,qdd_level3,state\n";

  // The force the stylus would render (Eq. (10)): F_h = K_h e_h + D_h de_h + A_h dde_h, e_h the tool
  // minus the stylus, only while engaged, saturated per axis at the Touch's 1 N. The paper gives
  // K_h = 4.5, D_h = 0.1, A_h = 0.02 without units; read as per-cm gains (4.5 N/cm = 450 N/m,
  // 10 N s/m, 2 N s^2/m), a 1 cm lag saturates the stylus, as in its Fig. 11. Here at the control
  // rate; the haptic loop of the haptics issue renders it at 1 kHz.
  constexpr double kKh = 450.0, kDh = 10.0, kAh = 2.0, kHapticLimit = 1.0;
  Eigen::Vector3d e_h_prev = Eigen::Vector3d::Zero(), e_h_dot_prev = Eigen::Vector3d::Zero();
  int haptic_history = 0;

  // F/T compensation: the tool's weight from the cell's [tool], the bias estimated while the robot
  // is still at the start (out of contact), both subtracted from every reading
  std::optional<kinematics::Chain> sensor_chain;
  if (cell.tool) sensor_chain.emplace(kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link,
                                                                       cell.tool->sensor_link));
  Eigen::Vector3d bias = Eigen::Vector3d::Zero(), bias_sum = Eigen::Vector3d::Zero();
  int bias_samples = 0;
  bool tared = false;
  Eigen::Vector3d contact_B = Eigen::Vector3d::Zero();
  bool have_force = false;

  CellRunSummary summary;
  summary.log = log_file;
  summary.min_distance_m = std::numeric_limits<double>::infinity();
  kinematics::JointVector q(n);
  int32_t hint = -1;
  double d = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  char line[512];
  const auto ticks = static_cast<uint64_t>(std::llround(options.duration_s / runtime.base_period_s()));
  std::unique_ptr<ScriptedOperator> operator_script;
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();
  bool deadman = false;
  for (uint64_t k = 0; k < ticks; ++k) {
    if (options.realtime) {
      std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(runtime.time_s()));
    }
    runtime.Step();
    if (!runtime.robot_state_valid()) continue;
    if (static_cast<int>(runtime.robot_state().joint_count) != n) {
      throw ConfigError(cell.source.string(), "plugins",
                        "the robot plugin reports " + std::to_string(runtime.robot_state().joint_count) +
                            " joints, the cell's URDF chain has " + std::to_string(n));
    }
    if (options.operator_script) {
      if (!operator_script) {  // the stylus starts where the tool is
        for (int i = 0; i < n; ++i) q[i] = runtime.robot_state().q[i];
        operator_script = std::make_unique<ScriptedOperator>(*options.operator_script,
                                                             chain.ForwardKinematics(q).translation());
      }
      operator_script->Sample(runtime.time_s(), &stylus, &deadman);
      bool link_lost = false;
      if (options.faults) {
        for (const auto& f : *options.faults) {
          link_lost |= f.kind == config::Fault::Kind::kOperatorLinkLost && runtime.time_s() >= f.start &&
                       runtime.time_s() < f.start + f.duration;
        }
      }
      if (!link_lost) runtime.SetReference(stylus.data(), deadman);
    }
    for (int i = 0; i < n; ++i) q[i] = runtime.robot_state().q[i];
    const Eigen::Isometry3d X_BT = chain.ForwardKinematics(q);
    vision.Measure(X_BT.translation(), &d, &normal, &hint);
    // injected faults: a stream that stops or sends NaN
    bool vision_dropout = false, vision_nan = false;
    if (options.faults) {
      for (const auto& f : *options.faults) {
        if (runtime.time_s() < f.start || runtime.time_s() >= f.start + f.duration) continue;
        vision_dropout |= f.kind == config::Fault::Kind::kVisionDropout;
        vision_nan |= f.kind == config::Fault::Kind::kVisionNaN;
      }
    }
    if (vision_nan) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const double nan_n[3] = {nan, nan, nan};
      runtime.SetVision(nan, nan_n);
    } else if (!vision_dropout) {
      runtime.SetVision(d, normal.data());
    }
    summary.min_distance_m = std::min(summary.min_distance_m, d);
    if (sensor_chain && runtime.wrench_valid()) {
      const Eigen::Matrix3d R_BS = sensor_chain->ForwardKinematics(q).linear();
      const Eigen::Vector3d raw(runtime.wrench().force[0], runtime.wrench().force[1], runtime.wrench().force[2]);
      const Eigen::Vector3d weight_S = R_BS.transpose() * (cell.tool->mass * Eigen::Vector3d(0, 0, -9.81));
      if (!tared) {
        bias_sum += raw - weight_S;
        ++bias_samples;
        if (runtime.time_s() >= cell.tool->tare_time) {
          bias = bias_sum / bias_samples;
          tared = true;
        }
      } else {
        contact_B = R_BS * (raw - bias - weight_S);  // the surface's force on the tool, in B
        have_force = true;
      }
    }
    if (!runtime.controller_stepped()) continue;

    const auto& out = runtime.controller_output();
    const bool holding = runtime.holding() || (out.flags & AVT_CONTROLLER_OUTPUT_HOLDING);
    const auto p = kinematics::PoseVector(X_BT);
    const Eigen::Vector2d o_ref = control::TaskPriorityController::OrientationOfVector(normal, p[5]);
    Eigen::Vector3d haptic = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    if (operator_script && deadman) {
      const double Ts = runtime.controller_period_s();
      const Eigen::Vector3d e_h = X_BT.translation() - stylus;
      const Eigen::Vector3d e_h_dot = haptic_history >= 1 ? Eigen::Vector3d((e_h - e_h_prev) / Ts) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d e_h_ddot =
          haptic_history >= 2 ? Eigen::Vector3d((e_h_dot - e_h_dot_prev) / Ts) : Eigen::Vector3d::Zero();
      haptic = (kKh * e_h + kDh * e_h_dot + kAh * e_h_ddot).cwiseMax(-kHapticLimit).cwiseMin(kHapticLimit);
      e_h_prev = e_h;
      e_h_dot_prev = e_h_dot;
      haptic_history = std::min(haptic_history + 1, 2);
      summary.max_haptic_n = std::max(summary.max_haptic_n, haptic.cwiseAbs().maxCoeff());
    } else {
      haptic_history = 0;
    }
    std::string state = holding ? std::string("holding:") + (runtime.holding() ? runtime.hold_reason() : out.reason)
                                : (out.automatic ? "automatic" : "engaged");
    for (char& c : state) {
      if (c == ',' || c == '\n') c = ';';
    }
    log << std::to_string(runtime.time_s());
    for (int i = 0; i < n; ++i) {
      std::snprintf(line, sizeof line, ",%.6f", q[i]);
      log << line;
    }
    std::snprintf(line, sizeof line,
                  ",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,", p[0], p[1],
                  p[2], p[3], p[4], p[5], out.p_ref_used[0], out.p_ref_used[1], out.p_ref_used[2], o_ref.x(), o_ref.y(), d,
                  normal.x(), normal.y(), normal.z(), out.phi_d, (out.flags & AVT_CONTROLLER_OUTPUT_APPROACH_ACTIVE) ? 1 : 0);
    log << line;
    if (have_force) {
      // the pressing force: the tool pushes the surface along n
      const double force_normal = -contact_B.dot(normal);
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,%.4f,", contact_B.x(), contact_B.y(), contact_B.z(),
                    force_normal);
      summary.max_force_n = std::max(summary.max_force_n, force_normal);
    } else {
      std::snprintf(line, sizeof line, ",,,,");
    }
    log << line;
    if (std::isfinite(haptic.x())) {
      std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,", haptic.x(), haptic.y(), haptic.z());
    } else {
      std::snprintf(line, sizeof line, ",,,");
    }
    log << line;
    // the commanded joint acceleration after each level of Eqs. (5)-(6), as a norm (rad/s^2)
    double level_norm[3] = {0.0, 0.0, 0.0};
    for (int level = 0; level < 3; ++level) {
      for (int i = 0; i < n; ++i) level_norm[level] += out.q_ddot_level[level][i] * out.q_ddot_level[level][i];
    }
    std::snprintf(line, sizeof line, "%.5f,%.5f,%.5f,%s\n", std::sqrt(level_norm[0]), std::sqrt(level_norm[1]),
                  std::sqrt(level_norm[2]), state.c_str());
    log << line;
    ++summary.rows;
    if (holding) summary.holding_s += runtime.controller_period_s();
    if (!holding && out.automatic) summary.automatic_s += runtime.controller_period_s();
  }
  runtime.Deactivate();
  summary.simulated_s = runtime.time_s();
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace avt::app
