/* Host extension "avt.sim-scene/1": the simulated cell's ground truth at the host's current time,
 * for simulated sensors — where the workpiece really is (it may be bumped during a run) and the
 * things the cell's model does not have (a person's arm reaching in, a cable): a simulated depth
 * camera draws them, a simulated F/T sensor touches the workpiece where it really is. Like
 * avt.sim-operator/1 it serves simulation only: a real sensor sees the real cell. */
#ifndef AVT_ABI_EXT_SIM_SCENE_H
#define AVT_ABI_EXT_SIM_SCENE_H

#include "avt/abi/host.h"
#include "avt/abi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_SIM_SCENE "avt.sim-scene/1"

typedef enum avt_sim_shape {
  AVT_SIM_SHAPE_BOX = 0,      /* size: full extents along the object's x, y, z (m) */
  AVT_SIM_SHAPE_CYLINDER = 1, /* size[0]: radius, size[1]: length along the object's z (m) */
} avt_sim_shape_t;

typedef struct avt_sim_object {
  uint32_t struct_size;
  uint32_t shape;      /* avt_sim_shape_t */
  uint32_t visible;    /* 0: not in the scene at this time (not arrived yet, or gone) */
  uint32_t reserved;
  double size[3];      /* m, see avt_sim_shape_t */
  avt_pose_t X_B;      /* its pose in B at the host's current time */
} avt_sim_object_t;

typedef struct avt_host_sim_scene {
  /* Where the workpiece really is now (it differs from avt.cell-state/1's pose when the scenario
   * misplaced it or bumped it and vision has not registered it). AVT_ERROR_NOT_READY without a
   * workpiece. [rt-thread] */
  avt_status_t (*workpiece_pose)(const avt_host_t* host, avt_pose_t* X_BW);
  /* How many non-modelled objects the scenario has (constant over a run). [rt-thread] */
  uint32_t (*object_count)(const avt_host_t* host);
  /* Object `index` at the host's current time; AVT_ERROR_BAD_ARGUMENT past the count or when
   * object->struct_size is too small. [rt-thread] */
  avt_status_t (*object)(const avt_host_t* host, uint32_t index, avt_sim_object_t* object);
} avt_host_sim_scene_t;

#ifdef __cplusplus
}
#endif

#endif
