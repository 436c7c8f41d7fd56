/* Host extension "avt.cell-state/1": what the host knows of the cell, for plugins that need it —
 * a simulated sensor that must know where the arm is, or a real one that compensates for it. */
#ifndef AVT_ABI_EXT_CELL_STATE_H
#define AVT_ABI_EXT_CELL_STATE_H

#include "avt/abi/ext/robot.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_CELL_STATE "avt.cell-state/1"

typedef struct avt_host_cell_state {
  /* The latest valid joint state of the cell's robot; AVT_ERROR_NOT_READY before the first.
   * [rt-thread] */
  avt_status_t (*robot_state)(const avt_host_t* host, avt_joint_state_t* state);
  /* The workpiece: its pose in B (a simulated cell: where it really is; a real one: the registered
   * pose) and its mesh file, NUL-terminated into mesh_path (capacity bytes). Returns the length of
   * the path, or -1 when the cell has no workpiece. [main-thread] */
  int64_t (*workpiece)(const avt_host_t* host, avt_pose_t* X_BW, char* mesh_path, size_t capacity);
} avt_host_cell_state_t;

#ifdef __cplusplus
}
#endif

#endif
