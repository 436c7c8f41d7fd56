/* avteleop plugin ABI: shared types, status codes and limits.
 *
 * Units are SI everywhere and stated at each field: m, rad, s, N, N*m, m/s, rad/s.
 * Frames: B is the robot base frame of the cell; a pose is a position (m) and a unit quaternion
 * (w, x, y, z).
 *
 * Thread tags on every callback:
 *   [main-thread]            the host's main thread only
 *   [main-thread & !active]  main thread, instance not active
 *   [main-thread & active]   main thread, instance active
 *   [rt-thread]              the host's real-time thread of that instance: no allocation, no
 *                            locks, no blocking I/O, no exceptions, bounded time
 *   [thread-safe]            any thread
 */
#ifndef AVT_ABI_TYPES_H
#define AVT_ABI_TYPES_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define AVT_EXPORT __declspec(dllexport)
#else
#define AVT_EXPORT __attribute__((visibility("default")))
#endif

/* Return codes of real-time calls: 0 is success, negative values are errors. */
typedef int32_t avt_status_t;
#define AVT_OK 0
#define AVT_ERROR_GENERIC (-1)        /* failed; the plugin logged why */
#define AVT_ERROR_NOT_READY (-2)      /* no data yet (e.g. a device still connecting) */
#define AVT_ERROR_STALE (-3)          /* data older than the stream allows */
#define AVT_ERROR_NOT_FINITE (-4)     /* NaN or Inf in an input or a reading */
#define AVT_ERROR_BAD_ARGUMENT (-5)   /* a size, index or pointer that is not valid */
#define AVT_ERROR_DEVICE (-6)         /* the device reported a fault */
#define AVT_ERROR_LIMIT (-7)          /* a command outside the device's limits was refused */

/* The most joints a robot plugin may report. */
#define AVT_MAX_JOINTS 8

typedef struct avt_pose {
  double position[3];     /* m */
  double orientation[4];  /* unit quaternion w, x, y, z */
} avt_pose_t;

#ifdef __cplusplus
}
#endif

#endif /* AVT_ABI_TYPES_H */
