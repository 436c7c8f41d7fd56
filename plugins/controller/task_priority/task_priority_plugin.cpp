// The paper's high-level controller (core/control) as an avt.controller/1 plugin.
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>

#include "avt/control/automatic_mode.h"
#include "avt/control/task_priority_controller.h"
#include "avt/plugins/chain_params.h"
#include "avt/sdk/sdk.h"

namespace {

using avt::control::ControllerParams;

class TaskPriorityPlugin final : public avt::sdk::ControllerPlugin {
 public:
  using ControllerPlugin::ControllerPlugin;

  // Parameters: see plugins/controller/task_priority/README.md.
  bool Init() override {
    chain_ = avt::plugins::ChainFromParams(host());
    if (!chain_) return false;
    ControllerParams& p = params_;
    const std::string mode = host().String("mode", "robust");
    if (mode == "paper_exact") {
      p.mode = avt::control::Mode::kPaperExact;
    } else if (mode != "robust") {
      host().Reject("mode", "must be \"robust\" or \"paper_exact\"");
      return false;
    }
    p.Kp1 = host().Number("Kp1", p.Kp1);
    p.Kd1 = host().Number("Kd1", p.Kd1);
    p.u1 = host().Number("u1", p.u1);
    p.eps_d = host().Number("eps_d", p.eps_d);
    p.K2 = host().Number("K2", p.K2);
    p.u2 = host().Number("u2", p.u2);
    p.Kp3 = host().Number("Kp3", p.Kp3);
    p.Kd3 = host().Number("Kd3", p.Kd3);
    p.u3 = host().Number("u3", p.u3);
    p.filter_orientation_reference = host().Bool("filter_orientation_reference", p.filter_orientation_reference);
    p.orientation_filter_hz = host().Number("orientation_filter_hz", p.orientation_filter_hz);
    p.orientation_rate_limit = host().Number("orientation_rate_limit", p.orientation_rate_limit);
    p.orientation_accel_limit = host().Number("orientation_accel_limit", p.orientation_accel_limit);
    p.include_jdot_qdot = host().Bool("include_jdot_qdot", p.include_jdot_qdot);
    p.hold_yaw = host().Bool("hold_yaw", p.hold_yaw);
    p.Kp_yaw = host().Number("Kp_yaw", p.Kp_yaw);
    p.Kd_yaw = host().Number("Kd_yaw", p.Kd_yaw);
    p.damp_null_space = host().Bool("damp_null_space", p.damp_null_space);
    p.null_space_damping = host().Number("null_space_damping", p.null_space_damping);
    p.null_space_centering = host().Number("null_space_centering", p.null_space_centering);
    p.pinv_damping = host().Number("pinv_damping", p.pinv_damping);
    p.pinv_epsilon = host().Number("pinv_epsilon", p.pinv_epsilon);
    p.vector_switching = host().Bool("vector_switching", p.vector_switching);
    p.switching_band_1 = host().Number("switching_band_1", p.switching_band_1);
    p.switching_band_3 = host().Number("switching_band_3", p.switching_band_3);
    p.approach_reaching_law = host().Bool("approach_reaching_law", p.approach_reaching_law);
    p.approach_on_command = host().Bool("approach_on_command", p.approach_on_command);
    p.enforce_limits = host().Bool("enforce_limits", p.enforce_limits);
    p.max_input_age = host().Number("max_input_age", p.max_input_age);
    const auto accel = host().Numbers("acceleration_limits", {});
    if (!accel.empty()) {
      if (static_cast<int>(accel.size()) != chain_->num_joints()) {
        host().Reject("acceleration_limits", "needs one value per joint");
        return false;
      }
      for (size_t i = 0; i < accel.size(); ++i) p.acceleration_limits[i] = accel[i];
    }
    // the automatic mode of Section 6: a path treated whenever the operator is not engaged
    const auto path = host().Numbers("automatic_path", {});
    if (path.size() % 3 != 0) {
      host().Reject("automatic_path", "needs x, y, z triples (m, base frame)");
      return false;
    }
    for (size_t i = 0; i + 2 < path.size(); i += 3) automatic_path_.emplace_back(path[i], path[i + 1], path[i + 2]);
    limits_.speed = host().Number("automatic_speed", limits_.speed);
    limits_.transfer_speed = host().Number("automatic_transfer_speed", limits_.transfer_speed);
    limits_.acceleration = host().Number("automatic_acceleration", limits_.acceleration);
    limits_.dwell = host().Number("automatic_dwell", limits_.dwell);
    limits_.clearance = host().Number("automatic_clearance", limits_.clearance);
    limits_.follow_tolerance = host().Number("automatic_follow_tolerance", limits_.follow_tolerance);
    const auto axis = host().Numbers("automatic_approach_axis", {0.0, 0.0, 1.0});
    if (axis.size() != 3 || Eigen::Vector3d(axis[0], axis[1], axis[2]).norm() < 1e-9) {
      host().Reject("automatic_approach_axis", "needs a non-zero x, y, z");
      return false;
    }
    approach_axis_ = Eigen::Vector3d(axis[0], axis[1], axis[2]);
    if (!(limits_.speed > 0 && limits_.transfer_speed > 0 && limits_.acceleration > 0 && limits_.dwell >= 0 &&
          limits_.clearance >= 0 && limits_.follow_tolerance >= 0)) {
      host().Reject("automatic_speed", "automatic speeds and acceleration must be positive, dwell and clearance >= 0");
      return false;
    }
    // validate now, with the period the host will most likely use; Activate builds the real one
    try {
      avt::control::TaskPriorityController check(*chain_, p);
    } catch (const std::exception& e) {
      host().Reject("controller", e.what());
      return false;
    }
    return true;
  }

  bool Activate(double period_s) override {
    params_.Ts = period_s;
    controller_ = std::make_unique<avt::control::TaskPriorityController>(*chain_, params_);
    automatic_.reset();
    if (!automatic_path_.empty()) {
      automatic_ = std::make_unique<avt::control::AutomaticMode>(limits_, approach_axis_);
      automatic_->AddArea(automatic_path_);
    }
    input_.q.resize(chain_->num_joints());
    input_.q_dot.resize(chain_->num_joints());
    started_ = false;
    return true;
  }

  void Deactivate() override { controller_.reset(); }

  avt_status_t Step(const avt_controller_input_t& in, avt_controller_output_t* out) override {
    const int n = chain_->num_joints();
    if (!controller_ || static_cast<int>(in.robot.joint_count) != n) return AVT_ERROR_BAD_ARGUMENT;
    for (int i = 0; i < n; ++i) {
      input_.q[i] = in.robot.q[i];
      input_.q_dot[i] = in.robot.q_dot[i];
    }
    if (!started_ && input_.q.allFinite() && input_.q_dot.allFinite()) {
      controller_->Reset(input_.q, input_.q_dot);
      started_ = true;
    }
    input_.time_s = in.time_s;
    input_.robot_stamp_s = in.robot.stamp_s;
    input_.p_ref = Eigen::Vector3d(in.p_ref[0], in.p_ref[1], in.p_ref[2]);
    input_.reference_valid = (in.flags & AVT_CONTROLLER_INPUT_REFERENCE_VALID) != 0;
    input_.reference_stamp_s = in.reference_stamp_s;
    input_.engaged = (in.flags & AVT_CONTROLLER_INPUT_ENGAGED) != 0;
    input_.d = in.d;
    input_.n = Eigen::Vector3d(in.n[0], in.n[1], in.n[2]);
    input_.vision_valid = (in.flags & AVT_CONTROLLER_INPUT_VISION_VALID) != 0;
    input_.vision_stamp_s = in.vision_stamp_s;

    bool automatic = false;
    if (automatic_ && input_.q.allFinite()) {
      // replanning after a release allocates; it happens once per release, not per period
      const Eigen::Vector3d tool = chain_->ForwardKinematics(input_.q).translation();
      avt::control::ReferenceSample r;
      const bool engaged = input_.engaged && input_.reference_valid;
      if (automatic_->Reference(in.time_s, engaged, input_.p_ref, tool, &r)) {
        input_.p_ref = r.p;
        input_.reference_valid = true;
        input_.reference_stamp_s = in.time_s;
        automatic = !engaged;
        input_.engaged = true;
      }
    }

    controller_->Step(input_, &output_);

    out->struct_size = sizeof(avt_controller_output_t);
    out->flags = (output_.holding ? AVT_CONTROLLER_OUTPUT_HOLDING : 0u) |
                 (output_.terms.approach_active ? AVT_CONTROLLER_OUTPUT_APPROACH_ACTIVE : 0u);
    out->command.struct_size = sizeof(avt_joint_command_t);
    out->command.joint_count = static_cast<uint32_t>(n);
    out->command.stamp_s = in.time_s;
    for (int i = 0; i < AVT_MAX_JOINTS; ++i) {
      const bool used = i < n;
      out->command.q_c[i] = used ? output_.q_c[i] : 0.0;
      out->command.q_dot_c[i] = used ? output_.q_dot_c[i] : 0.0;
      out->q_ddot_c[i] = used ? output_.q_ddot_c[i] : 0.0;
      for (int level = 0; level < 3; ++level) {
        out->q_ddot_level[level][i] = used ? output_.x_level[static_cast<size_t>(level)][i] : 0.0;
      }
    }
    out->phi_d = output_.terms.phi_d;
    for (int k = 0; k < 3; ++k) out->p_ref_used[k] = input_.p_ref[k];
    out->automatic = automatic ? 1u : 0u;
    std::snprintf(out->reason, sizeof out->reason, "%s", avt::control::HoldReasonText(output_.hold_reason));
    return AVT_OK;
  }

 private:
  std::optional<avt::kinematics::Chain> chain_;
  ControllerParams params_;
  std::unique_ptr<avt::control::TaskPriorityController> controller_;
  avt::control::ControllerInput input_;
  avt::control::ControllerOutput output_;
  bool started_ = false;
  std::vector<Eigen::Vector3d> automatic_path_;
  avt::control::TrajectoryLimits limits_;
  Eigen::Vector3d approach_axis_ = Eigen::Vector3d::UnitZ();
  std::unique_ptr<avt::control::AutomaticMode> automatic_;
};

const avt_plugin_descriptor_t kTaskPriority = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.controller.task_priority",
    "Task-priority controller (Gonzalez, Solanes et al., Table 1)",
    "avteleop",
    "1.0.0",
    "Orientation, approach (sliding mode) and teleoperation levels solved by task priority; "
    "paper_exact or robust mode, joint limits kept, holds on bad inputs.",
    AVT_PLUGIN_KIND_CONTROLLER,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kTaskPriority, &avt::sdk::Create<TaskPriorityPlugin>});
