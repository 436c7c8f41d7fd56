// What the in-tree depth cameras share: their calibration (a pinhole and range, a pose in B) and
// the hand-out of each new frame once (avt.depth/1's acquire_frame). A camera sets k_ and X_BC_ in
// its init and calls Publish() from its update when it has a frame; the buffer must stay valid
// until the next Publish.
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "avt/geometry/abi_pose.h"
#include "avt/sdk/sdk.h"
#include "avt/vision/abi_camera.h"
#include "avt/vision/depth_camera.h"

namespace avt::plugins {

class DepthCameraPlugin : public sdk::DepthPlugin {
 public:
  using DepthPlugin::DepthPlugin;

  void Intrinsics(avt_depth_intrinsics_t* k) override { *k = vision::ToAbiIntrinsics(k_); }
  void Extrinsics(avt_pose_t* X) override { *X = geometry::ToAbiPose(X_BC_); }

  avt_status_t AcquireFrame(avt_depth_frame_t* f) override {
    if (!fresh_) return AVT_ERROR_NOT_READY;
    fresh_ = false;
    f->struct_size = sizeof *f;
    f->width = static_cast<uint32_t>(k_.width);
    f->height = static_cast<uint32_t>(k_.height);
    f->stamp_s = stamp_s_;
    f->sequence = sequence_;
    f->depth_m = frame_;
    return AVT_OK;
  }

 protected:
  // A new frame (k_.width x k_.height depths in m) taken at `stamp_s`. [rt-thread]
  void Publish(const float* depth, double stamp_s) {
    frame_ = depth;
    stamp_s_ = stamp_s;
    ++sequence_;
    fresh_ = true;
  }
  // Init's parameters: `model` ("kinect_v1", the default, or "kinect_v2") into k_ (its name into
  // *model when given); `eye` and `target` (m, B) into X_BC_. False once a key is rejected; `note` ends the
  // rejection's text. [main-thread: Init]
  bool ReadModel(std::string* model = nullptr, const std::string& note = "") {
    const std::string name = host().String("model", "kinect_v1");
    if (name == "kinect_v1") k_ = vision::KinectV1();
    else if (name == "kinect_v2") k_ = vision::KinectV2();
    else return host().Reject("model", ("must be kinect_v1 or kinect_v2" + note).c_str()), false;
    if (model) *model = name;
    return true;
  }
  bool ReadLookAt(const std::string& eye_note = "") {
    const auto eye = host().Numbers("eye", {});
    const auto target = host().Numbers("target", {});
    if (eye.size() != 3) return host().Reject("eye", ("needs x, y, z (m, B): where the camera is" + eye_note).c_str()), false;
    if (target.size() != 3) return host().Reject("target", "needs x, y, z (m, B): what it looks at"), false;
    X_BC_ = vision::LookAt({eye[0], eye[1], eye[2]}, {target[0], target[1], target[2]});
    return true;
  }
  // No frame out, the sequence from 0 again (at activation). [main-thread]
  void ResetFrames() {
    frame_ = nullptr;
    fresh_ = false;
    sequence_ = 0;
  }

  vision::CameraIntrinsics k_;
  Eigen::Isometry3d X_BC_ = Eigen::Isometry3d::Identity();

 private:
  const float* frame_ = nullptr;
  double stamp_s_ = 0.0;
  uint64_t sequence_ = 0;
  bool fresh_ = false;
};

}  // namespace avt::plugins
