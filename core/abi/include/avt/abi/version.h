/* avteleop plugin ABI: versions.
 *
 * Every top-level struct of the ABI starts with an avt_version_t. The host reads it before it
 * calls anything: a plugin of another major version is refused; a plugin of a newer minor version
 * loads when it only uses what the host offers (it must check each extension it asks for).
 * Function tables are never changed in place: a change ships as a new extension id "name/N".
 *
 * API changes, newest first:
 *   1.3.0 (2026-12-18)  host service avt.robot-model/1 (the cell's robot, named once; a plugin's
 *                       own chain declared and refused when it is another robot); status
 *                       AVT_ENDED (a stream's normal end); AVT_ERROR_NOT_READY never stops an
 *                       instance; the thread tags and the order of calls within a period stated
 *                       (types.h); every real-time call timed.
 *   1.2.0 (2026-12-14)  host service avt.sim-scene/1 (the simulated cell's truth: the workpiece's
 *                       real pose, non-modelled objects, for simulated sensors).
 *   1.1.0 (2026-12-14)  host service avt.sim-operator/1 (the simulated operator's hand, for
 *                       simulated haptic devices).
 *   1.0.0 (2026-12-14)  first release: entry, factory, instance; host services avt.log/1,
 *                       avt.clock/1, avt.params/1, avt.thread-check/1, avt.cell-state/1;
 *                       extensions avt.robot/1, avt.haptic/1, avt.wrench/1, avt.depth/1,
 *                       avt.controller/1.
 */
#ifndef AVT_ABI_VERSION_H
#define AVT_ABI_VERSION_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_ABI_VERSION_MAJOR 1
#define AVT_ABI_VERSION_MINOR 3
#define AVT_ABI_VERSION_REVISION 0

typedef struct avt_version {
  uint32_t major;     /* incompatible changes */
  uint32_t minor;     /* additions: new extensions, new optional fields at the end of structs */
  uint32_t revision;  /* fixes */
} avt_version_t;

#define AVT_ABI_VERSION_INIT {AVT_ABI_VERSION_MAJOR, AVT_ABI_VERSION_MINOR, AVT_ABI_VERSION_REVISION}

/* True when a plugin (or host) of version v can be used with this header's major version. */
static inline bool avt_version_is_compatible(avt_version_t v) {
  return v.major == AVT_ABI_VERSION_MAJOR;
}

#ifdef __cplusplus
}
#endif

#endif /* AVT_ABI_VERSION_H */
