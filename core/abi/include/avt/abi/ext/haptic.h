/* Plugin extension "avt.haptic/1": a haptic stylus (Phantom Omni / Touch class).
 * Positions are in the device frame (m); the host maps them into the robot workspace. */
#ifndef AVT_ABI_EXT_HAPTIC_H
#define AVT_ABI_EXT_HAPTIC_H

#include "avt/abi/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_HAPTIC "avt.haptic/1"

#define AVT_HAPTIC_BUTTON_DEADMAN 1u  /* bit of the deadman switch in `buttons` */

typedef struct avt_haptic_state {
  uint32_t struct_size;
  uint32_t buttons;        /* bit mask, AVT_HAPTIC_BUTTON_* */
  double stamp_s;          /* s, host clock */
  avt_pose_t stylus;       /* m, unit quaternion; device frame */
  double velocity[3];      /* m/s, device frame */
} avt_haptic_state_t;

typedef struct avt_haptic_limits {
  uint32_t struct_size;
  uint32_t reserved;
  double max_force_n[3];        /* N, per axis (+-) */
  double max_stiffness_n_per_m; /* N/m the device renders stably */
  double workspace_min[3];      /* m, device frame */
  double workspace_max[3];      /* m, device frame */
} avt_haptic_limits_t;

typedef struct avt_plugin_haptic {
  /* [main-thread] */
  void (*get_limits)(const avt_plugin_t* plugin, avt_haptic_limits_t* limits);
  /* [rt-thread] */
  avt_status_t (*read_state)(const avt_plugin_t* plugin, avt_haptic_state_t* state);
  /* Force to render (N, device frame); the plugin saturates at its limits. [rt-thread] */
  avt_status_t (*write_force)(const avt_plugin_t* plugin, const double force[3]);
} avt_plugin_haptic_t;

#ifdef __cplusplus
}
#endif

#endif
