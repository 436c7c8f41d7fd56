// The simulated depth camera: a Kinect v1 or v2 at a calibrated pose, rendering depth images of
// the actual scene offscreen (EGL) every period (33 ms: 30 Hz) — the workpiece where it really is
// (avt.cell-state/1), the robot at its current joint state (its URDF visuals), optionally the
// table — with the Kinect's measured noise and invalid pixels (core/vision). README.md has the
// parameters.
//
// In simulated time a frame is rendered inside Update (deterministic: the scene of that instant).
// On the wall clock a render (10-20 ms of llvmpipe for a 640x480 frame with its noise) would hold
// the cell's thread for that many control periods, so the camera renders on its own thread, as a
// real camera exposes on its own time: Update hands it the scene of now and publishes the frame it
// finished for the previous update — one camera period of latency, as a real camera's frame has
// when it arrives. No lock between them: the worker's sequence numbers (atomic wait/notify) say
// whose turn the buffers are; a render still running at the next update skips that update's frame.
#include <atomic>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "avt/geometry/mesh.h"
#include "avt/kinematics/visuals.h"
#include "avt/plugins/chain_params.h"
#include "avt/plugins/depth_camera_plugin.h"
#include "avt/render/depth_renderer.h"
#include "avt/render/egl_context.h"
#include "avt/sdk/sdk.h"
#include "avt/vision/depth_camera.h"

namespace {

using avt::geometry::FromAbiPose;

class SimDepth final : public avt::plugins::DepthCameraPlugin {
 public:
  using DepthCameraPlugin::DepthCameraPlugin;

  bool Init() override {
    if (!ReadModel() || !ReadLookAt()) return false;
    noise_ = host().Bool("noise", true);
    rng_.seed(static_cast<uint32_t>(host().Integer("seed", 1)));
    cell_ = static_cast<const avt_host_cell_state_t*>(host().raw()->get_extension(host().raw(), AVT_EXT_CELL_STATE));
    if (!cell_) {
      host().Log(AVT_LOG_ERROR, "the host has no avt.cell-state/1: a simulated camera needs the scene");
      return false;
    }
    char path[4096];
    avt_pose_t pose{};
    const int64_t length = cell_->workpiece(host().raw(), &pose, path, sizeof path);
    if (length < 0 || length >= static_cast<int64_t>(sizeof path)) {
      host().Log(AVT_LOG_ERROR, "the cell has no workpiece to see");
      return false;
    }
    try {
      workpiece_ = avt::geometry::LoadMesh(path);
    } catch (const std::exception& e) {
      host().Log(AVT_LOG_ERROR, e.what());
      return false;
    }
    X_BW_ = FromAbiPose(pose);
    // the simulation's truth, when the host has one: the workpiece where it really is now and the
    // scenario's non-modelled objects (an arm reaching in, a cable)
    scene_truth_ = static_cast<const avt_host_sim_scene_t*>(host().raw()->get_extension(host().raw(), AVT_EXT_SIM_SCENE));
    if (scene_truth_) {
      const uint32_t count = scene_truth_->object_count(host().raw());
      for (uint32_t i = 0; i < count; ++i) {
        avt_sim_object_t o{};
        o.struct_size = sizeof o;
        if (scene_truth_->object(host().raw(), i, &o) != AVT_OK) {
          host().Log(AVT_LOG_ERROR, "the host's avt.sim-scene/1 refused object " + std::to_string(i));
          return false;
        }
        if (o.shape == AVT_SIM_SHAPE_BOX) {
          object_meshes_.push_back(avt::geometry::MakeBox(Eigen::Vector3d(o.size[0], o.size[1], o.size[2])));
        } else if (o.shape == AVT_SIM_SHAPE_CYLINDER) {
          object_meshes_.push_back(avt::geometry::MakeCylinder(Eigen::Vector3d(0, 0, -0.5 * o.size[1]),
                                                               Eigen::Vector3d(0, 0, 0.5 * o.size[1]), o.size[0]));
        } else {
          host().Log(AVT_LOG_ERROR, "object " + std::to_string(i) + " has an unknown shape " + std::to_string(o.shape));
          return false;
        }
      }
    }
    // the robot: the cell's (avt.robot-model/1) unless `robot = false`, or the URDF chain the
    // parameters name (checked against the cell's)
    const std::string own_urdf = host().Path("urdf", "");
    avt_robot_model_t model;
    const bool draw_robot = host().Bool("robot", true);
    const bool cell_robot = host().RobotModel(&model);
    if (!own_urdf.empty() || (draw_robot && cell_robot)) {
      chain_ = avt::plugins::ChainFromParams(host(), "tip_link");
      if (!chain_) return false;
      const std::string urdf = own_urdf.empty() ? std::string(model.urdf) : own_urdf;
      try {
        visuals_ = avt::kinematics::LoadVisuals(urdf, *chain_);
        for (const auto& v : visuals_) visual_meshes_.push_back(avt::geometry::LoadMesh(v.mesh));
      } catch (const std::exception& e) {
        host().Reject("urdf", e.what());
        return false;
      }
    }
    const std::string table = host().Path("table", "");
    if (!table.empty()) {
      const auto xyz = host().Numbers("table_xyz", {0, 0, 0});
      if (xyz.size() != 3) return host().Reject("table_xyz", "needs 3 numbers"), false;
      try {
        table_ = avt::geometry::LoadMesh(table);
      } catch (const std::exception& e) {
        host().Reject("table", e.what());
        return false;
      }
      X_BT_ = Eigen::Isometry3d(Eigen::Translation3d(xyz[0], xyz[1], xyz[2]));
    }
    return true;
  }

  bool Activate(double /*period_s*/) override {
    have_robot_ = false;
    if (chain_) q_.resize(chain_->num_joints());
    frame_.assign(static_cast<size_t>(k_.width) * k_.height, 0.0f);
    ResetFrames();
    if (!host().Simulated()) return StartWorker();
    if (!MakeRenderer()) {
      host().Log(AVT_LOG_ERROR, error_);
      return false;
    }
    WarmUp(&frame_);
    return true;
  }

  void Deactivate() override {
    if (worker_.joinable()) {
      stop_.store(true, std::memory_order_release);
      job_seq_.fetch_add(1, std::memory_order_release);
      job_seq_.notify_one();
      worker_.join();
      if (skipped_ > 0)
        host().Log(AVT_LOG_WARNING, std::to_string(skipped_) + " frame(s) skipped: a render took longer than the camera's period");
    }
    renderer_.reset();
    context_.reset();
  }

  avt_status_t Update(const avt_update_context_t& context) override {
    if (!worker_.joinable()) {  // simulated time: render now
      context_->MakeCurrent();
      CollectScene(&scene_);
      renderer_->Render(scene_, X_BC_, &frame_);
      if (noise_) avt::vision::ApplyDepthNoise(k_, {}, rng_, &frame_);
      Publish(frame_.data(), context.time_s);
      return AVT_OK;
    }
    // the wall clock: the worker's turn until it has finished the job it was given
    const uint32_t given = job_seq_.load(std::memory_order_relaxed);
    if (done_seq_.load(std::memory_order_acquire) != given) {
      ++skipped_;
      return AVT_OK;  // still rendering: no new frame this period
    }
    if (given > 0) {  // the frame of the previous update, taken then
      frame_.swap(worker_frame_);  // the previous frame went back at the host's end of that step
      Publish(frame_.data(), job_time_s_);
    }
    CollectScene(&job_scene_);
    job_time_s_ = context.time_s;
    job_seq_.store(given + 1, std::memory_order_release);
    job_seq_.notify_one();
    return AVT_OK;
  }

 private:
  // The renderer and the scene's meshes, in the calling thread's EGL context.
  bool MakeRenderer() {
    try {
      context_ = std::make_unique<avt::render::EglContext>();
      renderer_ = std::make_unique<avt::render::DepthRenderer>(k_);
    } catch (const std::exception& e) {
      error_ = e.what();
      return false;
    }
    scene_.clear();
    scene_.push_back({renderer_->AddMesh(workpiece_), X_BW_});
    if (table_) scene_.push_back({renderer_->AddMesh(*table_), X_BT_});
    first_visual_ = scene_.size();
    visual_ids_.clear();
    object_ids_.clear();
    for (const auto& m : visual_meshes_) visual_ids_.push_back(renderer_->AddMesh(m));
    for (const auto& m : object_meshes_) object_ids_.push_back(renderer_->AddMesh(m));
    scene_.reserve(first_visual_ + visual_ids_.size() + object_ids_.size());
    job_scene_ = scene_;
    job_scene_.reserve(scene_.capacity());
    X_BV_.assign(visuals_.size(), Eigen::Isometry3d::Identity());  // VisualPoses fills it in place
    return true;
  }

  // One frame of every mesh and the noise, off the real-time path: llvmpipe compiles its shaders
  // and uploads each mesh at its first draw (~1 s of CPU on the first frame with the robot), which
  // would otherwise land in the first updates. The noise draws from its own generator here.
  void WarmUp(std::vector<float>* frame) {
    std::vector<avt::render::DepthRenderer::Instance> all(scene_.begin(), scene_.begin() + static_cast<long>(first_visual_));
    for (int id : visual_ids_) all.push_back({id, Eigen::Isometry3d::Identity()});
    for (int id : object_ids_) all.push_back({id, Eigen::Isometry3d::Identity()});
    renderer_->Render(all, X_BC_, frame);
    std::mt19937 scratch(1);
    if (noise_) avt::vision::ApplyDepthNoise(k_, {}, scratch, frame);
  }

  // What the camera sees now: the workpiece where it is, the table, the robot at its joints (once
  // the host has a state: not at the origin before), the scenario's objects in the scene now.
  // Allocates nothing (the capacity is reserved). [rt-thread]
  void CollectScene(std::vector<avt::render::DepthRenderer::Instance>* scene) {
    scene->resize(first_visual_);
    (*scene)[0] = scene_[0];
    if (scene_truth_) {
      avt_pose_t pose;
      if (scene_truth_->workpiece_pose(host().raw(), &pose) == AVT_OK) (*scene)[0].X_B = FromAbiPose(pose);
    }
    if (chain_) {
      avt_joint_state_t state;
      if (cell_->robot_state(host().raw(), &state) == AVT_OK && static_cast<int>(state.joint_count) == q_.size()) {
        for (int i = 0; i < q_.size(); ++i) q_[i] = state.q[i];
        avt::kinematics::VisualPoses(*chain_, visuals_, q_, &X_BV_);
        have_robot_ = true;
      }
      if (have_robot_) {
        for (size_t i = 0; i < X_BV_.size(); ++i) scene->push_back({visual_ids_[i], X_BV_[i]});
      }
    }
    if (scene_truth_) {
      for (uint32_t i = 0; i < object_ids_.size(); ++i) {
        avt_sim_object_t o{};
        o.struct_size = sizeof o;
        if (scene_truth_->object(host().raw(), i, &o) == AVT_OK && o.visible) {
          scene->push_back({object_ids_[i], FromAbiPose(o.X_B)});
        }
      }
    }
  }

  // The wall clock's render thread: its own EGL context; one warm-up frame (the shader compiles),
  // then a frame per job until Deactivate.
  bool StartWorker() {
    stop_.store(false);
    job_seq_.store(0);
    done_seq_.store(0);
    skipped_ = 0;
    worker_frame_.assign(frame_.size(), 0.0f);
    std::atomic<int> ready{0};  // 1 ready, -1 failed
    worker_ = std::thread([this, &ready] {
      if (!MakeRenderer()) {
        ready.store(-1);
        ready.notify_one();
        return;
      }
      WarmUp(&worker_frame_);
      ready.store(1);
      ready.notify_one();
      uint32_t seen = 0;
      for (;;) {
        job_seq_.wait(seen, std::memory_order_acquire);
        seen = job_seq_.load(std::memory_order_acquire);
        if (stop_.load(std::memory_order_acquire)) break;
        renderer_->Render(job_scene_, X_BC_, &worker_frame_);
        if (noise_) avt::vision::ApplyDepthNoise(k_, {}, rng_, &worker_frame_);
        done_seq_.store(seen, std::memory_order_release);
      }
      renderer_.reset();  // in the thread that owns the context
      context_.reset();
    });
    ready.wait(0);
    if (ready.load() < 0) {
      worker_.join();
      host().Log(AVT_LOG_ERROR, error_);
      return false;
    }
    host().Log(AVT_LOG_INFO, "rendering on its own thread (wall clock): frames one period late, as a camera's arrive");
    return true;
  }

 private:
  Eigen::Isometry3d X_BW_ = Eigen::Isometry3d::Identity(),
                    X_BT_ = Eigen::Isometry3d::Identity();
  bool noise_ = true;
  std::mt19937 rng_;
  const avt_host_cell_state_t* cell_ = nullptr;
  const avt_host_sim_scene_t* scene_truth_ = nullptr;
  std::vector<avt::geometry::Mesh> object_meshes_;
  std::vector<int> visual_ids_, object_ids_;
  bool have_robot_ = false;
  avt::geometry::Mesh workpiece_;
  std::optional<avt::geometry::Mesh> table_;
  std::optional<avt::kinematics::Chain> chain_;
  std::vector<avt::kinematics::LinkVisual> visuals_;
  std::vector<avt::geometry::Mesh> visual_meshes_;
  std::vector<Eigen::Isometry3d> X_BV_;
  avt::kinematics::JointVector q_;
  std::unique_ptr<avt::render::EglContext> context_;
  std::unique_ptr<avt::render::DepthRenderer> renderer_;
  std::vector<avt::render::DepthRenderer::Instance> scene_;
  size_t first_visual_ = 0;
  std::vector<float> frame_;
  std::string error_;
  // the wall clock's render thread: job_scene_ and worker_frame_ are the worker's from the moment
  // job_seq_ moves past done_seq_ until done_seq_ catches up
  std::thread worker_;
  std::atomic<uint32_t> job_seq_{0}, done_seq_{0};
  std::atomic<bool> stop_{false};
  std::vector<avt::render::DepthRenderer::Instance> job_scene_;
  std::vector<float> worker_frame_;
  double job_time_s_ = 0.0;
  uint64_t skipped_ = 0;
};

const avt_plugin_descriptor_t kSimDepth = {
    AVT_ABI_VERSION_INIT,
    "org.avteleop.sim.depth",
    "Simulated depth camera (Kinect v1 / v2, rendered offscreen, Kinect noise)",
    "avteleop",
    "1.0.0",
    "Depth images of the simulated cell: the workpiece where it really is, the robot at its joints, the table.",
    AVT_PLUGIN_KIND_DEPTH,
};

}  // namespace

AVT_SDK_DEFINE_ENTRY({&kSimDepth, &avt::sdk::Create<SimDepth>});
