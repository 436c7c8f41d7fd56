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
  /* True when the clock is simulated and not paced to the wall clock (a headless run: it may run
   * faster than real time, and results must be reproducible); false when time passes at the wall
   * clock's pace (a real cell, --realtime, the GUI: a simulated device may then work on its own
   * thread, as the real one does). [thread-safe] */
  bool (*is_simulated)(const avt_host_t* host);
} avt_host_clock_t;

#ifdef __cplusplus
}
#endif

#endif
