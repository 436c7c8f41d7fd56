/* Plugin extension "avt.wrench/1": a force/torque sensor at the robot flange.
 * Readings are raw (not tool-compensated); the host compensates the tool's weight and bias. */
#ifndef AVT_ABI_EXT_WRENCH_H
#define AVT_ABI_EXT_WRENCH_H

#include "avt/abi/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_WRENCH "avt.wrench/1"

#define AVT_WRENCH_VALID 1u
#define AVT_WRENCH_SATURATED 2u

typedef struct avt_wrench_sample {
  uint32_t struct_size;
  uint32_t flags;          /* AVT_WRENCH_* */
  double stamp_s;          /* s, host clock */
  uint64_t sequence;       /* the sensor's own sample counter */
  double force[3];         /* N, in the sensor frame */
  double torque[3];        /* N*m, in the sensor frame */
} avt_wrench_sample_t;

typedef struct avt_plugin_wrench {
  /* The latest sample. [rt-thread] */
  avt_status_t (*read)(const avt_plugin_t* plugin, avt_wrench_sample_t* sample);
} avt_plugin_wrench_t;

#ifdef __cplusplus
}
#endif

#endif
