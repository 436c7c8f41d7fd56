/* Host extension "avt.thread-check/1": lets a plugin assert the thread tags of the ABI. */
#ifndef AVT_ABI_EXT_THREAD_CHECK_H
#define AVT_ABI_EXT_THREAD_CHECK_H

#include "avt/abi/host.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AVT_EXT_THREAD_CHECK "avt.thread-check/1"

typedef struct avt_host_thread_check {
  bool (*is_main_thread)(const avt_host_t* host);  /* [thread-safe] */
  bool (*is_rt_thread)(const avt_host_t* host);    /* [thread-safe] */
} avt_host_thread_check_t;

#ifdef __cplusplus
}
#endif

#endif
