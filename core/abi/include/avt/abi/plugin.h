/* avteleop plugin ABI: a plugin instance.
 *
 * Life cycle, driven by the host:
 *   create_plugin -> init -> (activate -> update* -> deactivate)* -> destroy
 * init reads parameters and prepares; activate opens devices and starts streams at the given
 * period; update runs once per period on the instance's real-time thread; deactivate stops;
 * destroy frees everything. A call out of this order is a host bug.
 */
#ifndef AVT_ABI_PLUGIN_H
#define AVT_ABI_PLUGIN_H

#include "avt/abi/host.h"
#include "avt/abi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The kinds of plugin; a descriptor names one. */
#define AVT_PLUGIN_KIND_ROBOT "robot"
#define AVT_PLUGIN_KIND_HAPTIC "haptic"
#define AVT_PLUGIN_KIND_WRENCH "wrench"
#define AVT_PLUGIN_KIND_DEPTH "depth"
#define AVT_PLUGIN_KIND_CONTROLLER "controller"

typedef struct avt_plugin_descriptor {
  avt_version_t abi_version;  /* the ABI the plugin was built against */
  const char* id;             /* unique, reverse-DNS: "org.avteleop.sim.robot" */
  const char* name;           /* human-readable */
  const char* vendor;
  const char* version;        /* the plugin's own version */
  const char* description;
  const char* kind;           /* one of AVT_PLUGIN_KIND_* */
} avt_plugin_descriptor_t;

/* What the host tells update() about this period. */
typedef struct avt_update_context {
  uint32_t struct_size;  /* sizeof(avt_update_context_t) as the host knows it */
  uint32_t reserved;
  uint64_t tick;         /* number of this period since activate, from 0 */
  double time_s;         /* s, the host clock (simulated time in headless runs) */
  double period_s;       /* s, the nominal period */
} avt_update_context_t;

typedef struct avt_plugin {
  const avt_plugin_descriptor_t* desc;
  void* plugin_data;  /* reserved for the plugin */

  /* Reads parameters, allocates what the instance needs. No device I/O. False: refused; the
   * plugin logged why. [main-thread] */
  bool (*init)(const struct avt_plugin* plugin);

  /* Frees everything; the pointer is invalid afterwards. [main-thread & !active] */
  void (*destroy)(const struct avt_plugin* plugin);

  /* Opens devices and starts streams; update() will be called every period_s seconds.
   * False: not activated; the plugin logged why. [main-thread & !active] */
  bool (*activate)(const struct avt_plugin* plugin, double period_s);

  /* Stops streams and closes devices. [main-thread & active] */
  void (*deactivate)(const struct avt_plugin* plugin);

  /* One period of work. Must return well within period_s: a host stops an instance whose update
   * overruns its period. A negative status stops the instance, except AVT_ERROR_NOT_READY (not
   * yet: counted); AVT_ENDED ends it normally. [rt-thread] */
  avt_status_t (*update)(const struct avt_plugin* plugin, const avt_update_context_t* context);

  /* Returns the plugin extension with this id ("avt.robot/1", ...), or NULL.
   * The returned table lives as long as the instance. [thread-safe] */
  const void* (*get_extension)(const struct avt_plugin* plugin, const char* extension_id);
} avt_plugin_t;

#ifdef __cplusplus
}
#endif

#endif /* AVT_ABI_PLUGIN_H */
