/* Plugin extension "avt.robot/1": a robot arm behind its manufacturer's joint controller.
 *
 * The host reads the joint state and writes joint position commands q_c once per period (the
 * paper's Fig. 4: the inner loop of the robot tracks q_c; its tracking error d_c stays inside the
 * robot). Joint order and units follow the robot's URDF: rad and rad/s (m, m/s for prismatic).
 */
#ifndef AVT_ABI_EXT_ROBOT_H
#define AVT_ABI_EXT_ROBOT_H

#include "avt/abi/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_ROBOT "avt.robot/1"

/* Flags of a joint state. */
#define AVT_ROBOT_STATE_VALID 1u        /* the reading is current and complete */
#define AVT_ROBOT_STATE_FAULT 2u        /* the robot controller reports a fault or a stop */
#define AVT_ROBOT_STATE_AT_LIMIT 4u     /* a joint is at a position limit */

typedef struct avt_joint_state {
  uint32_t struct_size;           /* sizeof(avt_joint_state_t) of the writer's header */
  uint32_t joint_count;           /* <= AVT_MAX_JOINTS */
  double stamp_s;                 /* s, host clock, when the robot measured it */
  double q[AVT_MAX_JOINTS];       /* rad (m) */
  double q_dot[AVT_MAX_JOINTS];   /* rad/s (m/s) */
  uint32_t flags;                 /* AVT_ROBOT_STATE_* */
  uint32_t reserved;
} avt_joint_state_t;

typedef struct avt_joint_command {
  uint32_t struct_size;           /* sizeof(avt_joint_command_t) of the writer's header */
  uint32_t joint_count;
  double stamp_s;                 /* s, host clock, when it was computed */
  double q_c[AVT_MAX_JOINTS];     /* rad (m), commanded positions */
  double q_dot_c[AVT_MAX_JOINTS]; /* rad/s (m/s), commanded velocities (feed-forward) */
} avt_joint_command_t;

typedef struct avt_plugin_robot {
  /* Number of joints; fixed after init. [thread-safe] */
  uint32_t (*joint_count)(const avt_plugin_t* plugin);
  /* The latest joint state. AVT_ERROR_NOT_READY before the first one. [rt-thread] */
  avt_status_t (*read_state)(const avt_plugin_t* plugin, avt_joint_state_t* state);
  /* The command for the next period; a command with non-finite values or outside the joint
   * limits is refused (AVT_ERROR_NOT_FINITE, AVT_ERROR_LIMIT) and the robot holds. [rt-thread] */
  avt_status_t (*write_command)(const avt_plugin_t* plugin, const avt_joint_command_t* command);
} avt_plugin_robot_t;

#ifdef __cplusplus
}
#endif

#endif
