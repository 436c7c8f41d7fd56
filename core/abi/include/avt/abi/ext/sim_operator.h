/* Host extension "avt.sim-operator/1": the simulated person at a simulated device. A simulated
 * haptic stylus asks the host where the operator's hand means the stylus to be and which buttons
 * it presses; the host runs the scenario's scripted operator (or a desktop stand-in) behind it.
 * Like avt.cell-state/1 it serves simulation: a real device has a real hand on it. */
#ifndef AVT_ABI_EXT_SIM_OPERATOR_H
#define AVT_ABI_EXT_SIM_OPERATOR_H

#include "avt/abi/host.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_SIM_OPERATOR "avt.sim-operator/1"

typedef struct avt_sim_hand {
  uint32_t struct_size;
  uint32_t buttons;     /* bit mask, AVT_HAPTIC_BUTTON_* */
  double position[3];   /* m, device frame: where the hand pulls the stylus */
  double velocity[3];   /* m/s, device frame */
} avt_sim_hand_t;

typedef struct avt_host_sim_operator {
  /* The hand at the host's current time; AVT_ERROR_NOT_READY when no simulated operator is
   * attached (the device then rests where it is with no button pressed). [rt-thread] */
  avt_status_t (*hand)(const avt_host_t* host, avt_sim_hand_t* hand);
} avt_host_sim_operator_t;

#ifdef __cplusplus
}
#endif

#endif
