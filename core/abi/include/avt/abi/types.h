/* avteleop plugin ABI: shared types, status codes and limits.
 *
 * Units are SI everywhere and stated at each field: m, rad, s, N, N*m, m/s, rad/s.
 * Frames: B is the robot base frame of the cell; a pose is a position (m) and a unit quaternion
 * (w, x, y, z).
 *
 * Thread tags on every callback:
 *   [main-thread]            the instance's owning thread: the one that created it (the host's
 *                            main thread; in the GUI, the thread that runs the cell)
 *   [main-thread & !active]  that thread, instance not active
 *   [main-thread & active]   that thread, instance active
 *   [rt-thread]              the cell's period, inside the host's real-time scope (the thread
 *                            check's is_rt_thread() answers true): no allocation, no locks, no
 *                            blocking I/O, no exceptions, bounded time. It may be the same OS
 *                            thread as [main-thread] (a headless run steps the cell on its main
 *                            thread), never at the same time as a [main-thread] call.
 *   [thread-safe]            any thread
 *
 * Ordering. The host never makes two calls into one instance at once, except [thread-safe] ones.
 * Within one base period of the cell, on one thread: every due device's update (in the cell file's
 * order), then read_state of the robot, read of the F/T sensor, read_state of the stylus,
 * acquire_frame of each camera; the host's supervisor; the controller's update and step (when
 * due); write_command to the robot; release_frame of each frame acquired. The stylus's force
 * (write_force) is written after its read_state, in the same period. Every [rt-thread] call is
 * timed against the instance's period (docs/PLUGINS.md, "Threads").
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

/* Return codes of real-time calls: 0 is success, negative values are errors, positive values
 * are the normal outcomes below (a host treats a positive value it does not know as AVT_OK). */
typedef int32_t avt_status_t;
#define AVT_OK 0
#define AVT_ENDED 1                   /* since 1.3: the stream ended normally (a replay reached its
                                         end, a script is done): the host deactivates the instance
                                         and reports it as ended, not as a fault */
#define AVT_ERROR_GENERIC (-1)        /* failed; the plugin logged why */
#define AVT_ERROR_NOT_READY (-2)      /* not yet: no data yet (a device still connecting, a
                                         controller without its first inputs). Never stops the
                                         instance; since 1.3 also from update and step (the host
                                         counts it; a controller's "not yet" holds the robot) */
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
