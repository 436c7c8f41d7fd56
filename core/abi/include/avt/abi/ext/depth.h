/* Plugin extension "avt.depth/1": a depth camera (Kinect class). */
#ifndef AVT_ABI_EXT_DEPTH_H
#define AVT_ABI_EXT_DEPTH_H

#include "avt/abi/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_DEPTH "avt.depth/1"

typedef struct avt_depth_intrinsics {
  uint32_t struct_size;
  uint32_t width, height;  /* px */
  uint32_t reserved;
  double fx, fy, cx, cy;   /* px, pinhole model */
  double min_depth_m, max_depth_m;
} avt_depth_intrinsics_t;

typedef struct avt_depth_frame {
  uint32_t struct_size;
  uint32_t width, height;  /* px */
  uint32_t reserved;
  double stamp_s;          /* s, host clock */
  uint64_t sequence;
  /* row-major width*height depths along the optical axis, m; 0 or NaN marks an invalid pixel.
   * Valid until the next acquire_frame or release_frame. */
  const float* depth_m;
} avt_depth_frame_t;

typedef struct avt_plugin_depth {
  /* [main-thread] */
  void (*get_intrinsics)(const avt_plugin_t* plugin, avt_depth_intrinsics_t* intrinsics);
  /* The camera's pose in B as calibrated (X_BC). [main-thread] */
  void (*get_extrinsics)(const avt_plugin_t* plugin, avt_pose_t* X_BC);
  /* The newest frame, AVT_ERROR_NOT_READY when there is none since the last one. [rt-thread] */
  avt_status_t (*acquire_frame)(const avt_plugin_t* plugin, avt_depth_frame_t* frame);
  /* [rt-thread] */
  void (*release_frame)(const avt_plugin_t* plugin, const avt_depth_frame_t* frame);
} avt_plugin_depth_t;

#ifdef __cplusplus
}
#endif

#endif
