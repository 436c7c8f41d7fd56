/* Host extension "avt.params/1": the instance's parameters, from its table in the cell config.
 *
 * Every parameter the config gives must be read by the plugin during init: a key nobody read is
 * reported by the host as an unknown parameter (a misspelling never falls back to a default).
 * A getter answers false (or -1) both for a key that is absent and for one of another type; the
 * host tells them apart: a key present with the wrong type (a string where a number is read, nan,
 * 2.0 read as an integer, an array with a string in it) is a configuration error naming the file,
 * line, key, the type read and the value found, as a rejection is — the plugin's default is never
 * used for it (since 1.2's hosts of 2026-12-18; no change of the ABI).
 */
#ifndef AVT_ABI_EXT_PARAMS_H
#define AVT_ABI_EXT_PARAMS_H

#include "avt/abi/host.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_PARAMS "avt.params/1"

typedef struct avt_host_params {
  /* True and *value set when `key` exists and is a finite number. [main-thread] */
  bool (*get_number)(const avt_host_t* host, const char* key, double* value);
  /* True and *value set when `key` exists and is an integer. [main-thread] */
  bool (*get_integer)(const avt_host_t* host, const char* key, int64_t* value);
  /* True and *value set when `key` exists and is a boolean. [main-thread] */
  bool (*get_bool)(const avt_host_t* host, const char* key, bool* value);
  /* Copies the string value, NUL-terminated, into buffer (capacity bytes). Returns the length of
   * the value (which may exceed capacity - 1: then it was truncated), or -1 when `key` does not
   * exist or is not a string. [main-thread] */
  int64_t (*get_string)(const avt_host_t* host, const char* key, char* buffer, size_t capacity);
  /* Copies up to capacity numbers of an array value; returns the array's length, or -1 when `key`
   * does not exist or is not an array of finite numbers. [main-thread] */
  int64_t (*get_numbers)(const avt_host_t* host, const char* key, double* values, size_t capacity);
  /* Like get_string, for a file path: a relative path is resolved against the folder of the config
   * file it was written in. [main-thread] */
  int64_t (*get_path)(const avt_host_t* host, const char* key, char* buffer, size_t capacity);
  /* Reports a parameter the plugin cannot accept (out of range, inconsistent): the host turns it
   * into a configuration error naming the file, line and key. [main-thread] */
  void (*reject)(const avt_host_t* host, const char* key, const char* reason);
} avt_host_params_t;

#ifdef __cplusplus
}
#endif

#endif
