#include "avt/cell/vision_runtime.h"

#include <chrono>
#include <cstdio>

#include "avt/base/error.h"
#include "avt/geometry/abi_pose.h"
#include "avt/geometry/mesh.h"
#include "avt/kinematics/rpy.h"
#include "avt/vision/abi_camera.h"

namespace avt::cell {

namespace {

Eigen::Isometry3d ToIsometry(const config::Placement& placement) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = kinematics::RotationFromRpy(Eigen::Vector3d(placement.rpy[0], placement.rpy[1], placement.rpy[2]));
  X.translation() = Eigen::Vector3d(placement.xyz[0], placement.xyz[1], placement.xyz[2]);
  return X;
}

constexpr const char* kNotRegistered = "vision: registering the workpiece before the task";
constexpr const char* kRefitting = "vision: the workpiece moved (its fit degraded): re-registering it";
constexpr const char* kIntrusion = "vision: something unmodelled in the robot's workspace (intrusion stop)";

}  // namespace

VisionRuntime::VisionRuntime(const config::CellConfig& cell, const plugin_host::CellRuntime& runtime,
                       const kinematics::Chain& chain, const Eigen::Isometry3d& X_BW_nominal, bool register_at_start,
                       bool threaded, CloudExchange* cloud_out)
    : config_(cell.vision), runtime_(runtime), chain_(chain), cloud_out_(cloud_out), X_BW_(X_BW_nominal) {
  const auto& cameras = runtime.depth_cameras();
  if (cameras.empty()) return;
  vision::CellVisionParams p;
  p.refit_distance = config_.refit_rms;
  p.cloud_stride = config_.cloud_stride;
  p.intrusion.explained = config_.explained_distance;
  p.intrusion.min_cluster_points = config_.intrusion_points;
  vision_ = std::make_unique<vision::CellVision>(p, geometry::LoadMesh(cell.workpiece.mesh), X_BW_nominal);
  if (cell.table) vision_->AddModelled(geometry::LoadMesh(cell.table->mesh), ToIsometry(cell.table->X_BO));
  visuals_ = kinematics::LoadVisuals(cell.robot.urdf, chain);
  for (const auto& v : visuals_) visual_objects_.push_back(vision_->AddModelled(geometry::LoadMesh(v.mesh)));
  for (size_t i = 0; i < cameras.size(); ++i) {
    intrinsics_.push_back(vision::FromAbiIntrinsics(cameras[i].intrinsics));
    X_BC_.push_back(geometry::FromAbiPose(cameras[i].X_BC));
    all_cameras_.push_back(i);
  }
  const std::string file = cell.source.string();
  if (config_.registration_cameras.empty()) {
    registration_cameras_ = all_cameras_;
  } else {
    for (const std::string& name : config_.registration_cameras) {
      size_t found = cameras.size();
      for (size_t i = 0; i < cameras.size(); ++i) {
        if (cameras[i].instance->name() == name) found = i;
      }
      if (found == cameras.size()) {
        throw ConfigError(file, "vision.registration_cameras", "'" + name + "' is not a depth camera (avt.depth/1)", config_.line);
      }
      registration_cameras_.push_back(found);
    }
  }
  const double period = cameras[registration_cameras_.front()].instance->period_s();
  for (size_t i : registration_cameras_) {
    if (std::abs(cameras[i].instance->period_s() - period) > 1e-9) {
      throw ConfigError(file, "vision.registration_cameras",
                        "the registration cameras must share one period (their frames are fused together)", config_.line);
    }
  }
  need_registration_.store(register_at_start);
  direct_.depth.assign(cameras.size(), nullptr);
  direct_.stamp.assign(cameras.size(), 0.0);
  direct_.q.assign(cameras.size(), kinematics::JointVector::Zero(chain_.num_joints()));
  // 4 s of the cell's periods at 1 kHz: more than any camera's period and latency
  history_.assign(4096, JointSample{-1e300, kinematics::JointVector::Zero(chain_.num_joints())});
  threaded_ = threaded;
  if (threaded_) {  // the copies the vision thread works on, allocated once
    job_.depth.assign(cameras.size(), nullptr);
    job_.stamp.assign(cameras.size(), 0.0);
    job_.q.assign(cameras.size(), kinematics::JointVector::Zero(chain_.num_joints()));
    job_.storage.resize(cameras.size());
    for (size_t i = 0; i < cameras.size(); ++i) {
      job_.storage[i].assign(static_cast<size_t>(intrinsics_[i].width) * intrinsics_[i].height, 0.0f);
    }
    thread_ = std::thread([this] {
      for (;;) {
        work_.acquire();  // sleeps until a job (or the quit) is handed over
        if (busy_.load(std::memory_order_acquire)) {
          Process(job_);
          busy_.store(false, std::memory_order_release);
        }
        if (quit_.load(std::memory_order_acquire)) return;
      }
    });
  }
}

VisionRuntime::~VisionRuntime() { Finish(); }

void VisionRuntime::Finish() {
  if (!thread_.joinable()) return;
  quit_.store(true, std::memory_order_release);
  work_.release();  // a job still pending is processed first
  thread_.join();
}

std::vector<vision::DepthView> VisionRuntime::Views(const Job& job, const std::vector<size_t>& cameras) const {
  std::vector<vision::DepthView> views;
  for (size_t i : cameras) {
    if (job.depth[i]) views.push_back({job.depth[i], intrinsics_[i], X_BC_[i]});
  }
  return views;
}

const kinematics::JointVector& VisionRuntime::JointsAt(double t) const {
  // the newest sample taken at or before t (the oldest kept when t is older still)
  const size_t n = history_.size();
  size_t best = (history_next_ + n - 1) % n;
  for (size_t k = 1; k <= n; ++k) {
    const size_t i = (history_next_ + n - k) % n;
    if (history_[i].t <= t + 1e-9) return history_[i].q;
    if (history_[i].t > -1e299) best = i;
  }
  return history_[best].q;
}

void VisionRuntime::Fill(Job* job, bool copy) {
  const auto& all = runtime_.depth_cameras();
  for (size_t i : all_cameras_) {
    job->depth[i] = nullptr;
    if (!all[i].fresh) continue;
    if (copy) {  // no allocation: the buffers are the cameras' size
      std::copy(all[i].frame.depth_m, all[i].frame.depth_m + job->storage[i].size(), job->storage[i].begin());
      job->depth[i] = job->storage[i].data();
    } else {
      job->depth[i] = all[i].frame.depth_m;
    }
    job->stamp[i] = all[i].frame.stamp_s;
    job->q[i] = JointsAt(all[i].frame.stamp_s);
  }
  job->t = now_;
}

bool VisionRuntime::Update(double t, const kinematics::JointVector& q) {
  if (!enabled()) return false;
  now_ = t;
  history_[history_next_].t = t;
  history_[history_next_].q = q;
  history_next_ = (history_next_ + 1) % history_.size();
  const auto& all = runtime_.depth_cameras();
  bool any = false;
  for (size_t i : all_cameras_) any = any || all[i].fresh;
  if (any) {
    if (!threaded_) {
      Fill(&direct_, false);
      Process(direct_);
    } else if (!busy_.load(std::memory_order_acquire)) {
      Fill(&job_, true);  // copies the frames over and hands them on
      busy_.store(true, std::memory_order_release);
      work_.release();
    } else {
      dropped_.fetch_add(1);
    }
  }
  // a new registered pose (from this call, or from the vision thread since the last)
  const uint64_t version = pose_version_.load(std::memory_order_acquire);
  if (version == seen_version_) return false;
  PoseWire wire;
  if (!pose_.Read(&wire)) return false;
  seen_version_ = version;
  X_BW_.matrix() = Eigen::Map<const Eigen::Matrix4d>(wire.m);
  return true;
}

void VisionRuntime::Process(const Job& job) {
  const double t = job.t;
  bool registration_set = true;
  for (size_t i : registration_cameras_) registration_set = registration_set && job.depth[i];

  // the workpiece: register when asked (before the task, after a degraded fit, on demand), else
  // watch the fit
  if (registration_set) {
    const auto views = Views(job, registration_cameras_);
    if (need_registration_.load()) {
      const auto t0 = std::chrono::steady_clock::now();
      bool accepted = false;
      stats_.last_result = vision_->Register(views, &accepted);
      stats_.last_registration_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto& r = stats_.last_result;
      std::fprintf(stderr,
                   "[%8.3f s] vision: registration %s (%.2f s, %zu points and %zu silhouette pairs used, %d iterations%s): "
                   "rms %.2f mm, %.0f %% inliers, conditioning %.4f, confidence %.2f\n",
                   t, accepted ? "accepted" : "refused (confidence too low; retrying)", stats_.last_registration_wall_s,
                   r.points_used, r.silhouette_inliers, r.iterations, r.converged ? ", converged" : ", not converged",
                   r.rms_residual * 1e3, r.inlier_fraction * 100.0, r.conditioning, r.confidence);
      if (accepted) {
        ++stats_.registrations;
        if (stats_.first_registration_s < 0.0) stats_.first_registration_s = t;
        degraded_in_a_row_ = 0;
        PoseWire wire;
        Eigen::Map<Eigen::Matrix4d>(wire.m) = vision_->X_BW().matrix();
        pose_.Write(wire);
        pose_version_.fetch_add(1, std::memory_order_release);
        registered_.store(true);
        need_registration_.store(false);
      }
    } else {
      stats_.last_fit = vision_->CheckFit(views);
      fit_median_.store(stats_.last_fit.median_m);
      if (stats_.last_fit.degraded) {
        ++stats_.degraded_checks;
        if (stats_.first_degraded_s < 0.0) stats_.first_degraded_s = t;
        if (++degraded_in_a_row_ >= config_.refit_frames) {
          std::fprintf(stderr, "[%8.3f s] vision: the workpiece's fit degraded (median %.1f mm, %.0f %% near the model, "
                       "its edges %.1f mm off in its plane): re-registering\n", t, stats_.last_fit.median_m * 1e3,
                       stats_.last_fit.fraction * 100.0, stats_.last_fit.edge_shift_m * 1e3);
          need_registration_.store(true);
        }
      } else {
        degraded_in_a_row_ = 0;
      }
    }
  }

  // the non-modelled data on every camera's new frame, the robot where it was when each was taken:
  // one check per stamp (cameras updating together share one), the verdicts and clouds merged
  const auto t0 = std::chrono::steady_clock::now();
  vision::Intrusion intrusion;
  merged_.clear();
  std::vector<vision::DepthView> views;
  for (size_t first : all_cameras_) {
    if (!job.depth[first]) continue;
    bool seen = false;  // this stamp checked with an earlier camera already
    for (size_t j : all_cameras_) {
      if (j == first) break;
      seen = seen || (job.depth[j] && job.stamp[j] == job.stamp[first]);
    }
    if (seen) continue;
    views.clear();
    for (size_t i : all_cameras_) {
      if (job.depth[i] && job.stamp[i] == job.stamp[first]) views.push_back({job.depth[i], intrinsics_[i], X_BC_[i]});
    }
    kinematics::VisualPoses(chain_, visuals_, job.q[first], &X_BV_);
    for (size_t i = 0; i < X_BV_.size(); ++i) vision_->SetModelledPose(visual_objects_[i], X_BV_[i]);
    const vision::Intrusion& group = vision_->CheckIntrusion(views);
    intrusion.detected = intrusion.detected || group.detected;
    intrusion.unexplained += group.unexplained;
    if (group.largest_cluster > intrusion.largest_cluster) {
      intrusion.largest_cluster = group.largest_cluster;
      intrusion.centre = group.centre;
    }
    if (cloud_out_ || cloud_record_) {  // the checked cloud, with its distance to the model
      const auto& cloud = vision_->cloud();
      const auto& d = vision_->distances();
      for (size_t i = 0; i < cloud.size(); ++i) {
        merged_.push_back({static_cast<float>(cloud[i].x()), static_cast<float>(cloud[i].y()),
                           static_cast<float>(cloud[i].z()), d[i]});
      }
    }
    if (cloud_out_ && config_.display_stride > 0) {  // what the operator sees: each camera's pixels
      for (size_t i : all_cameras_) {
        if (!job.depth[i] || job.stamp[i] != job.stamp[first]) continue;
        if (shown_by_camera_.size() <= i) shown_by_camera_.resize(i + 1);
        shown_by_camera_[i].clear();
        vision_->FullCloud({{job.depth[i], intrinsics_[i], X_BC_[i]}}, config_.display_stride, &shown_by_camera_[i]);
      }
    }
  }
  stats_.max_check_wall_s =
      std::max(stats_.max_check_wall_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  ++stats_.checked_frames;
  stats_.largest_cluster = std::max(stats_.largest_cluster, intrusion.largest_cluster);
  if (intrusion.detected != intrusion_now_.load()) {
    if (intrusion.detected) {
      std::fprintf(stderr, "[%8.3f s] vision: intrusion: %zu unexplained points together at (%.2f, %.2f, %.2f) m%s\n", t,
                   intrusion.largest_cluster, intrusion.centre.x(), intrusion.centre.y(), intrusion.centre.z(),
                   config_.intrusion_stop ? ": stopping the robot" : " (warning only: [vision] intrusion_stop = false)");
    } else {
      std::fprintf(stderr, "[%8.3f s] vision: the workspace is clear again\n", t);
    }
  }
  if (intrusion.detected) {
    ++stats_.intrusion_frames;
    if (stats_.first_intrusion_s < 0.0) stats_.first_intrusion_s = t;
    last_intrusion_s_.store(t);
  }
  intrusion_now_.store(intrusion.detected);
  if (cloud_out_) {
    auto& out = cloud_out_->WriteBuffer();
    if (config_.display_stride > 0) {  // every camera's latest frame, fused
      out.clear();
      for (const auto& part : shown_by_camera_) {
        for (const auto& q : part) out.push_back({q[0], q[1], q[2], q[3]});
      }
    } else {
      out.assign(merged_.begin(), merged_.end());
    }
    cloud_out_->Publish();
  }
  if (cloud_record_) {
    auto& out = cloud_record_->WriteBuffer();
    out.t = t;
    out.points.assign(merged_.begin(), merged_.end());
    cloud_record_->Publish();
  }
}

const char* VisionRuntime::stop_reason() const {
  if (!enabled()) return nullptr;
  if (need_registration_.load()) return registered_.load() ? kRefitting : kNotRegistered;
  if (config_.intrusion_stop && (intrusion_now_.load() || now_ - last_intrusion_s_.load() < config_.intrusion_clear_s)) {
    return kIntrusion;
  }
  return nullptr;
}

}  // namespace avt::cell
