// The vision system of a simulated or real cell at run time (docs/VISION.md), between the cell
// runtime's depth cameras and the controller's {d, n} query:
//
// - before the task, the registration cameras' fused cloud registers the workpiece (the robot is
//   stopped by the supervisor until it is registered);
// - on every later set of registration frames the fit of the registered model is checked; after
//   `refit_frames` degraded checks in a row (the workpiece was bumped) the robot is stopped again
//   and vision re-registers; RequestRegistration() does the same on demand (the GUI's button);
// - on every frame of every camera the non-modelled data: each point's distance to the model
//   (the robot's links at the measured joints, the workpiece at its registered pose, the table)
//   and the intrusion verdict, a warning — and a stop when the cell config says so.
//
// On the wall clock the vision work runs on a thread of its own: the cell's loop copies a set of
// frames into preallocated buffers and wakes the vision thread (a semaphore: it sleeps until there
// is work, no polling); a set that arrives while the thread is still busy is dropped and counted.
#pragma once

#include <array>

#include <atomic>
#include <memory>
#include <semaphore>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "avt/base/triple_buffer.h"
#include "avt/base/latest.h"
#include "avt/config/cell_config.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/visuals.h"
#include "avt/plugin_host/cell_runtime.h"
#include "avt/render/renderer.h"
#include "avt/vision/cell_vision.h"

namespace avt::cell {

// The cloud the operator sees: vision's last checked cloud (B) with each point's distance to the
// model, handed from the vision thread to the GUI without a lock.
using CloudExchange = TripleBuffer<std::vector<render::CloudPoint>>;

// The same cloud with the run's time it was checked at, for a second consumer (the recording).
struct StampedCloud {
  double t = 0.0;
  std::vector<render::CloudPoint> points;
};
using StampedCloudExchange = TripleBuffer<StampedCloud>;


struct VisionRuntimeStats {
  int registrations = 0;                  // accepted (a refused one is logged and retried)
  double first_registration_s = -1.0;     // simulated time the first registration was accepted
  vision::RegistrationResult last_result;
  double last_registration_wall_s = 0.0;  // wall time of the last registration
  vision::FitCheck last_fit;
  int degraded_checks = 0;                // fit checks found degraded (all of them)
  double first_degraded_s = -1.0;
  int intrusion_frames = 0, checked_frames = 0;  // frame sets with an intrusion / checked
  double first_intrusion_s = -1.0;
  size_t largest_cluster = 0;             // over the run
  double max_check_wall_s = 0.0;          // the slowest intrusion check (wall)
};

class VisionRuntime {
 public:
  // `register_at_start`: register before the task (else the nominal pose is used until the fit
  // monitor finds it degraded). `threaded`: vision runs on its own thread and the cell's thread
  // only copies the frames over (the wall clock: the GUI); otherwise it runs inside Update (in
  // simulated time, deterministic). `cloud_out`: where each checked cloud goes (may be null).
  VisionRuntime(const config::CellConfig& cell, const plugin_host::CellRuntime& runtime, const kinematics::Chain& chain,
             const Eigen::Isometry3d& X_BW_nominal, bool register_at_start, bool threaded = false,
             CloudExchange* cloud_out = nullptr);
  ~VisionRuntime();

  bool enabled() const { return !runtime_.depth_cameras().empty(); }
  // A second place each checked cloud goes, with its time (the recording). [before the first Update]
  void SetCloudRecord(StampedCloudExchange* out) { cloud_record_ = out; }
  // The frames the cameras delivered this period (after CellRuntime::BeginStep): processed now, or
  // copied to the vision thread when it is idle (dropped when it is still busy: counted). Returns
  // true when the workpiece pose in use changed (a registration was accepted). [the cell's thread]
  bool Update(double t, const kinematics::JointVector& q);
  void RequestRegistration() { need_registration_.store(true); }
  // Waits for the vision thread to finish its work and stops it; stats() is complete after it.
  void Finish();

  // Why vision stops the robot now (static text), or null. [the cell's thread]
  const char* stop_reason() const;
  bool intrusion() const { return intrusion_now_.load(); }
  // the last fit check's median distance (m) of the workpiece's points to the model [any thread]
  double fit_median() const { return fit_median_.load(); }
  const Eigen::Isometry3d& X_BW() const { return X_BW_; }
  const VisionRuntimeStats& stats() const { return stats_; }  // after Finish() when threaded
  const vision::CellVision& cell_vision() const { return *vision_; }
  uint64_t dropped_frame_sets() const { return dropped_.load(); }

 private:
  struct PoseWire {
    double m[16];
  };
  // One set of frames: each camera's depth (when fresh), its stamp, and the joints the robot had
  // then (a frame arrives after it was taken: a real camera's by its transfer, a simulated one's
  // on the wall clock by its render; the robot has moved on since).
  struct Job {
    std::vector<const float*> depth;           // per camera, null when not fresh
    std::vector<std::vector<float>> storage;   // the copies handed to the vision thread
    std::vector<double> stamp;                 // s, per camera
    std::vector<kinematics::JointVector> q;    // per camera: the joints at its stamp
    double t = 0.0;
  };
  // The joints of the last history_.size() updates, to place the robot where it was when a frame
  // was taken. [the cell's thread; no allocation after construction]
  struct JointSample {
    double t = -1e300;
    kinematics::JointVector q;
  };
  const kinematics::JointVector& JointsAt(double t) const;
  void Fill(Job* job, bool copy);
  std::vector<vision::DepthView> Views(const Job& job, const std::vector<size_t>& cameras) const;
  void Process(const Job& job);  // the vision work (the vision thread, or Update)

  const config::VisionConfig& config_;
  const plugin_host::CellRuntime& runtime_;
  const kinematics::Chain& chain_;
  std::unique_ptr<vision::CellVision> vision_;
  std::vector<vision::CameraIntrinsics> intrinsics_;
  std::vector<Eigen::Isometry3d> X_BC_;
  std::vector<size_t> registration_cameras_, all_cameras_;
  std::vector<kinematics::LinkVisual> visuals_;
  std::vector<int> visual_objects_;
  std::vector<Eigen::Isometry3d> X_BV_;
  CloudExchange* cloud_out_ = nullptr;
  StampedCloudExchange* cloud_record_ = nullptr;
  // shared between the cell's thread and the vision thread
  std::atomic<bool> need_registration_{false}, registered_{false}, intrusion_now_{false};
  std::atomic<double> last_intrusion_s_{-1e9}, fit_median_{0.0};
  std::atomic<uint64_t> pose_version_{0}, dropped_{0};
  Latest<PoseWire> pose_;
  // the vision thread's (or Update's) own
  int degraded_in_a_row_ = 0;
  VisionRuntimeStats stats_;
  // the cell's thread's own
  Eigen::Isometry3d X_BW_ = Eigen::Isometry3d::Identity();
  uint64_t seen_version_ = 0;
  double now_ = 0.0;
  Job direct_;  // the synchronous mode's job: pointers into the runtime's frames
  std::vector<JointSample> history_;
  size_t history_next_ = 0;
  // the vision thread's (or Update's): the merged cloud of the intrusion checks of one set
  std::vector<render::CloudPoint> merged_;       // the checks' voxels (the recording's cloud)
  // what the operator sees ([vision] display_stride): each camera's latest frame, by camera
  // (x, y, z, distance: CellVision::FullCloud's; made CloudPoints once, when published)
  std::vector<std::vector<std::array<float, 4>>> shown_by_camera_;
  // the hand-over to the vision thread
  bool threaded_ = false;
  Job job_;
  std::atomic<bool> busy_{false}, quit_{false};
  std::counting_semaphore<> work_{0};  // released once per job handed over, and once to quit
  std::thread thread_;
};

}  // namespace avt::cell
