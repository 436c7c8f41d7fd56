/* avteleop plugin ABI: the entry point of a plugin file.
 *
 * A plugin file (a shared library) exports exactly one symbol, the data object
 * `avt_plugin_entry`. The host reads abi_version first and calls nothing of a plugin whose major
 * version differs. Then init, once per load; get_factory as often as it likes; deinit before the
 * file is unloaded.
 */
#ifndef AVT_ABI_ENTRY_H
#define AVT_ABI_ENTRY_H

#include "avt/abi/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct avt_plugin_entry {
  avt_version_t abi_version;  /* AVT_ABI_VERSION_INIT of the header the plugin was built with */

  /* Called once after loading; plugin_path is the file. Must be fast and do no device I/O (the
   * host calls it just to list plugins). False: the file is unloaded. [main-thread] */
  bool (*init)(const char* plugin_path);

  /* Called once before unloading. [main-thread] */
  void (*deinit)(void);

  /* Returns the factory with this id (AVT_PLUGIN_FACTORY_ID), or NULL. [thread-safe] */
  const void* (*get_factory)(const char* factory_id);
} avt_plugin_entry_t;

/* The symbol every plugin file exports. */
extern AVT_EXPORT const avt_plugin_entry_t avt_plugin_entry;
#define AVT_PLUGIN_ENTRY_SYMBOL "avt_plugin_entry"

#define AVT_PLUGIN_FACTORY_ID "avt.plugin-factory/1"

typedef struct avt_plugin_factory {
  /* Number of plugins in this file. [thread-safe] */
  uint32_t (*get_plugin_count)(const struct avt_plugin_factory* factory);

  /* Descriptor of plugin `index`, or NULL. Lives as long as the file is loaded. [thread-safe] */
  const avt_plugin_descriptor_t* (*get_plugin_descriptor)(const struct avt_plugin_factory* factory,
                                                          uint32_t index);

  /* Creates an instance of `plugin_id` for `host` (which outlives it), or NULL. The host then
   * calls init. [main-thread] */
  const avt_plugin_t* (*create_plugin)(const struct avt_plugin_factory* factory,
                                       const avt_host_t* host, const char* plugin_id);
} avt_plugin_factory_t;

#ifdef __cplusplus
}
#endif

#endif /* AVT_ABI_ENTRY_H */
