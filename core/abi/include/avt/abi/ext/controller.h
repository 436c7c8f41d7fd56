/* Plugin extension "avt.controller/1": the high-level controller (paper Section 4).
 * Every period it turns the robot state, the operator's tool-position reference and the vision
 * data {d, n} into a joint command. */
#ifndef AVT_ABI_EXT_CONTROLLER_H
#define AVT_ABI_EXT_CONTROLLER_H

#include "avt/abi/ext/robot.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_CONTROLLER "avt.controller/1"

#define AVT_CONTROLLER_INPUT_VISION_VALID 1u     /* d and n are current */
#define AVT_CONTROLLER_INPUT_REFERENCE_VALID 2u  /* p_ref is current */
#define AVT_CONTROLLER_INPUT_ENGAGED 4u          /* the operator holds the deadman */

typedef struct avt_controller_input {
  uint32_t struct_size;
  uint32_t flags;               /* AVT_CONTROLLER_INPUT_* */
  double time_s;                /* s, host clock */
  avt_joint_state_t robot;      /* q, q_dot */
  double p_ref[3];              /* m, B: the tool-position reference from the operator */
  double d;                     /* m, tool to the nearest workpiece point */
  double n[3];                  /* unit, B: from the tool towards that point */
  double vision_stamp_s;        /* s, host clock, when d and n were measured */
  double reference_stamp_s;     /* s, host clock, when p_ref was produced */
} avt_controller_input_t;

#define AVT_CONTROLLER_OUTPUT_HOLDING 1u      /* the controller holds the robot (see reason) */
#define AVT_CONTROLLER_OUTPUT_APPROACH_ACTIVE 2u  /* the Level 2 constraint is active */

typedef struct avt_controller_output {
  uint32_t struct_size;
  uint32_t flags;               /* AVT_CONTROLLER_OUTPUT_* */
  avt_joint_command_t command;  /* q_c, q_dot_c */
  double phi_d;                 /* m, the Level 2 constraint function */
  char reason[64];              /* why it holds, NUL-terminated, when HOLDING */
  double q_ddot_c[AVT_MAX_JOINTS];           /* rad/s^2, the commanded acceleration, after limits */
  double q_ddot_level[3][AVT_MAX_JOINTS];    /* rad/s^2, the solution after levels 1, 2 and 3 */
  double p_ref_used[3];         /* m, B: the reference Level 3 tracked (the operator's or automatic) */
  uint32_t automatic;           /* 1 when the reference came from the controller's automatic mode */
  uint32_t reserved;
} avt_controller_output_t;

typedef struct avt_plugin_controller {
  /* One control period. AVT_ERROR_NOT_READY: not yet (no command this period: the host holds
   * the robot, the controller keeps running); AVT_ENDED: done (the host holds the robot for the
   * rest of the run); another negative status stops the controller (the robot holds). [rt-thread] */
  avt_status_t (*step)(const avt_plugin_t* plugin, const avt_controller_input_t* input,
                       avt_controller_output_t* output);
} avt_plugin_controller_t;

#ifdef __cplusplus
}
#endif

#endif
