/* Host extension "avt.log/1": messages into the host's log, prefixed with the instance name. */
#ifndef AVT_ABI_EXT_LOG_H
#define AVT_ABI_EXT_LOG_H

#include "avt/abi/host.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_LOG "avt.log/1"

typedef enum avt_log_severity {
  AVT_LOG_DEBUG = 0,
  AVT_LOG_INFO = 1,
  AVT_LOG_WARNING = 2,
  AVT_LOG_ERROR = 3,
} avt_log_severity_t;

typedef struct avt_host_log {
  /* Copies the message; on the real-time thread it is queued without allocating and may be
   * truncated to 255 bytes. [thread-safe] */
  void (*log)(const avt_host_t* host, avt_log_severity_t severity, const char* message);
} avt_host_log_t;

#ifdef __cplusplus
}
#endif

#endif
