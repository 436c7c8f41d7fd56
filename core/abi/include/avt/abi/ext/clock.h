/* Host extension "avt.clock/1": the host's time base. In a headless run it is simulated time,
 * which a plugin must use instead of the wall clock so that runs are reproducible. */
#ifndef AVT_ABI_EXT_CLOCK_H
#define AVT_ABI_EXT_CLOCK_H

#include "avt/abi/host.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_CLOCK "avt.clock/1"

typedef struct avt_host_clock {
  /* Seconds since the host started its cell (s). [thread-safe] */
  double (*now_s)(const avt_host_t* host);
  /* True when the clock is simulated (runs faster than real time). [thread-safe] */
  bool (*is_simulated)(const avt_host_t* host);
} avt_host_clock_t;

#ifdef __cplusplus
}
#endif

#endif
