/* avteleop plugin ABI: the host, as a plugin sees it.
 *
 * The host gives every plugin instance its own avt_host_t (host_data identifies the instance).
 * Services are extensions queried by id, like the plugin's own: see ext/log.h, ext/clock.h,
 * ext/params.h, ext/thread_check.h.
 */
#ifndef AVT_ABI_HOST_H
#define AVT_ABI_HOST_H

#include "avt/abi/version.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct avt_host {
  avt_version_t abi_version;  /* the host's ABI version */
  void* host_data;            /* reserved for the host */
  const char* name;           /* e.g. "avteleop" */
  const char* vendor;
  const char* version;        /* the host application's version, e.g. "0.1.0" */

  /* Returns the host extension with this id ("avt.log/1", ...), or NULL if the host has none.
   * [thread-safe] */
  const void* (*get_extension)(const struct avt_host* host, const char* extension_id);
} avt_host_t;

#ifdef __cplusplus
}
#endif

#endif /* AVT_ABI_HOST_H */
