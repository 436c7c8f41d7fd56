/* Host extension "avt.robot-model/1" (ABI 1.3): the cell's robot as its [robot] table names it —
 * the URDF, the chain from the base link to the tool, the joints' names, limits and home — so that
 * a plugin needs no robot parameters of its own and the robot is named once, in the cell file.
 *
 * A plugin that loads a robot description of its own (its `urdf` parameter) declares the chain it
 * loaded: a host refuses an instance whose chain is not the cell's robot, with both chains in the
 * message. A host without a cell (a bare `avteleop plugins check`) does not offer the extension. */
#ifndef AVT_ABI_EXT_ROBOT_MODEL_H
#define AVT_ABI_EXT_ROBOT_MODEL_H

#include "avt/abi/host.h"
#include "avt/abi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_ROBOT_MODEL "avt.robot-model/1"

typedef struct avt_robot_model {
  uint32_t struct_size;             /* the reader's sizeof(avt_robot_model_t): the writer fills
                                       only the fields that fit (ABI 1.3: struct_size is the
                                       reader's capacity) */
  uint32_t joint_count;             /* moving joints of the chain, <= AVT_MAX_JOINTS */
  const char* urdf;                 /* the URDF file, an absolute path */
  const char* base_link;            /* the frame B */
  const char* tip_link;             /* the tool frame T */
  const char* sensor_link;          /* the F/T sensor's link ([tool] sensor_link); "" when none */
  const char* joint_names[AVT_MAX_JOINTS];
  double lower[AVT_MAX_JOINTS];     /* rad (m); -inf for a continuous joint */
  double upper[AVT_MAX_JOINTS];     /* rad (m); +inf for a continuous joint */
  double velocity[AVT_MAX_JOINTS];  /* rad/s (m/s), > 0 */
  double home[AVT_MAX_JOINTS];      /* rad (m): where the robot starts ([robot] home) */
} avt_robot_model_t;

typedef struct avt_host_robot_model {
  /* The cell's robot into *model (its struct_size set by the caller). The strings live as long as
   * the instance. [main-thread] */
  avt_status_t (*get)(const avt_host_t* host, avt_robot_model_t* model);
  /* The chain the plugin loaded itself (urdf, base_link, tip_link, joint_count, joint_names, lower,
   * upper; home and sensor_link are not compared). True when it is the cell's robot: the same base
   * and tip links, the same joints in the same order with the same limits. False: the host keeps
   * both chains for its error, and the plugin must fail its init. [main-thread] */
  bool (*declare_chain)(const avt_host_t* host, const avt_robot_model_t* chain);
} avt_host_robot_model_t;

#ifdef __cplusplus
}
#endif

#endif /* AVT_ABI_EXT_ROBOT_MODEL_H */
