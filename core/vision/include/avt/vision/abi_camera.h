// A depth camera's pinhole and range across the plugin ABI (avt_depth_intrinsics_t), both ways.
#pragma once

#include "avt/abi/ext/depth.h"
#include "avt/vision/depth_camera.h"

namespace avt::vision {

inline avt_depth_intrinsics_t ToAbiIntrinsics(const CameraIntrinsics& k) {
  avt_depth_intrinsics_t out{};
  out.struct_size = sizeof out;
  out.width = static_cast<uint32_t>(k.width);
  out.height = static_cast<uint32_t>(k.height);
  out.fx = k.fx;
  out.fy = k.fy;
  out.cx = k.cx;
  out.cy = k.cy;
  out.min_depth_m = k.min_depth;
  out.max_depth_m = k.max_depth;
  return out;
}

inline CameraIntrinsics FromAbiIntrinsics(const avt_depth_intrinsics_t& in) {
  CameraIntrinsics k;
  k.width = static_cast<int>(in.width);
  k.height = static_cast<int>(in.height);
  k.fx = in.fx;
  k.fy = in.fy;
  k.cx = in.cx;
  k.cy = in.cy;
  k.min_depth = in.min_depth_m;
  k.max_depth = in.max_depth_m;
  return k;
}

}  // namespace avt::vision
