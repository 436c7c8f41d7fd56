// The simulated force/torque sensor of the embedded default cell: the 45 mm F/T sensor between
// the flange and the polisher (paper Section 5.1), reading the contact of the polishing pad with
// the workpiece, the tool's weight, a bias and noise, every period (10 ms in the paper).
//
// Contact model (plugins/common's pad_contact.h, documented in README.md): the compliant pad
// against the workpiece mesh (the same {d, n} query as the controller's), the tool's weight. The
// robot's pose comes from the host (avt.cell-state/1).
#include <array>
#include <cmath>
#include <optional>
#include <random>

#include "avt/geometry/abi_pose.h"
#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/rpy.h"
#include "avt/plugins/chain_params.h"
#include "avt/plugins/pad_contact.h"
#include "avt/sdk/sdk.h"

namespace {

class SimWrench final : public avt::sdk::WrenchPlugin {
 public:
  using WrenchPlugin::WrenchPlugin;

  bool Init() override {
    auto tcp_chain = avt::plugins::ChainFromParams(host(), "tip_link");
    auto sensor_chain = avt::plugins::ChainFromParams(host(), "sensor_link");
    if (!tcp_chain || !sensor_chain) return false;
    cell_ = static_cast<const avt_host_cell_state_t*>(host().raw()->get_extension(host().raw(), AVT_EXT_CELL_STATE));
    if (!cell_) {
      host().Log(AVT_LOG_ERROR, "the host has no avt.cell-state/1: a simulated F/T sensor needs the robot's pose");
      return false;
    }
    // the workpiece: the cell's (its mesh and registered pose), unless the parameters name one
    std::string mesh = host().Path("workpiece", "");
    avt_pose_t cell_pose{};
    const bool from_cell = mesh.empty();
    if (from_cell) {
      char path[4096];
      const int64_t length = cell_->workpiece(host().raw(), &cell_pose, path, sizeof path);
      if (length < 0 || length >= static_cast<int64_t>(sizeof path)) {
        host().Reject("workpiece", "is required: the cell has no workpiece to touch");
        return false;
      }
      mesh = path;
    }
    std::optional<avt::geometry::MeshDistance> distance;
    try {
      distance.emplace(avt::geometry::LoadMesh(mesh));
    } catch (const std::exception& e) {
      host().Reject("workpiece", e.what());
      return false;
    }
    Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
    if (from_cell) {
      X_BW = avt::geometry::FromAbiPose(cell_pose);
    } else {  // a workpiece of its own (tests, a sensor that sees another object)
      const auto xyz = host().Numbers("workpiece_xyz", {0, 0, 0});
      const auto rpy = host().Numbers("workpiece_rpy", {0, 0, 0});
      if (xyz.size() != 3 || rpy.size() != 3) {
        host().Reject(xyz.size() != 3 ? "workpiece_xyz" : "workpiece_rpy", "needs 3 numbers");
        return false;
      }
      X_BW.linear() = avt::kinematics::RotationFromRpy({rpy[0], rpy[1], rpy[2]});
      X_BW.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    }
    distance->SetPose(X_BW);
    // a simulation's truth: the workpiece where it is now (a scenario may bump it during the run)
    if (from_cell) {
      scene_truth_ = static_cast<const avt_host_sim_scene_t*>(host().raw()->get_extension(host().raw(), AVT_EXT_SIM_SCENE));
    }
    avt::plugins::PadParams pad;
    pad.pad = host().Number("pad_thickness", 0.003);
    pad.stiffness = host().Number("stiffness", 4700.0);
    pad.damping = host().Number("damping", 30.0);
    pad.friction = host().Number("friction", 0.3);
    pad.mass = host().Number("tool_mass", 1.2);
    const auto com = host().Numbers("tool_com", {0.0, 0.0, 0.08});
    const auto bias = host().Numbers("bias", {0.8, -0.5, 1.5, 0.02, -0.01, 0.005});
    noise_ = host().Number("noise", 0.05);
    const int64_t seed = host().Integer("seed", 1);
    if (com.size() != 3 || bias.size() != 6) {
      host().Reject(com.size() != 3 ? "tool_com" : "bias", com.size() != 3 ? "needs 3 numbers" : "needs 6 numbers");
      return false;
    }
    if (!(pad.pad >= 0 && pad.stiffness > 0 && pad.damping >= 0 && pad.friction >= 0 && pad.mass >= 0 && noise_ >= 0)) {
      host().Reject("stiffness", "pad_thickness, damping, friction, tool_mass, noise must be >= 0, stiffness > 0");
      return false;
    }
    pad.com = Eigen::Vector3d(com[0], com[1], com[2]);
    for (int i = 0; i < 6; ++i) bias_[static_cast<size_t>(i)] = bias[static_cast<size_t>(i)];
    rng_.seed(static_cast<uint32_t>(seed));
    q_.resize(tcp_chain->num_joints());
    contact_.emplace(std::move(*tcp_chain), std::move(*sensor_chain), std::move(*distance), pad);
    return true;
  }

  bool Activate(double period_s) override {
    period_s_ = period_s;
    have_sample_ = false;
    contact_->Reset();
    sequence_ = 0;
    return true;
  }

  avt_status_t Update(const avt_update_context_t& context) override {
    avt_joint_state_t state;
    if (cell_->robot_state(host().raw(), &state) != AVT_OK) return AVT_OK;  // no robot yet: no sample
    if (static_cast<int>(state.joint_count) != contact_->num_joints()) return AVT_ERROR_BAD_ARGUMENT;
    for (int i = 0; i < q_.size(); ++i) q_[i] = state.q[i];
    if (scene_truth_) {
      avt_pose_t pose;
      if (scene_truth_->workpiece_pose(host().raw(), &pose) == AVT_OK) contact_->SetWorkpiecePose(avt::geometry::FromAbiPose(pose));
    }
    Eigen::Vector3d force, torque;
    contact_->Compute(q_, period_s_, &force, &torque);
    std::normal_distribution<double> noise(0.0, noise_);
    sample_.struct_size = sizeof(avt_wrench_sample_t);
    sample_.flags = AVT_WRENCH_VALID;
    sample_.stamp_s = context.time_s;
    sample_.sequence = sequence_++;
    for (int i = 0; i < 3; ++i) {
      sample_.force[i] = force[i] + bias_[static_cast<size_t>(i)] + noise(rng_);
      sample_.torque[i] = torque[i] + bias_[static_cast<size_t>(3 + i)] + 0.01 * noise(rng_);
    }
    have_sample_ = true;
    return AVT_OK;
  }

  avt_status_t Read(avt_wrench_sample_t* sample) override {
    if (!have_sample_) return AVT_ERROR_NOT_READY;
    *sample = sample_;
    return AVT_OK;
  }

 private:
  std::optional<avt::plugins::PadContact> contact_;
  const avt_host_cell_state_t* cell_ = nullptr;
  const avt_host_sim_scene_t* scene_truth_ = nullptr;
  avt::kinematics::JointVector q_;
  double noise_ = 0.05, period_s_ = 0.01;
  std::array<double, 6> bias_{};
  std::mt19937 rng_;
  avt_wrench_sample_t sample_{};
  uint64_t sequence_ = 0;
  bool have_sample_ = false;
};

const avt_plugin_descriptor_t kSimWrench = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.sim.wrench",
    "Simulated F/T sensor (polishing-pad contact, tool weight, bias, noise)",
    "avteleop",
    "1.0.0",
    "The embedded default's F/T sensor: a compliant pad against the workpiece mesh.",
    AVT_PLUGIN_KIND_WRENCH,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kSimWrench, &avt::sdk::Create<SimWrench>});
