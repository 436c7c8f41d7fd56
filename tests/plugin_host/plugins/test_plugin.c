#define _POSIX_C_SOURCE 199309L /* clock_gettime */
/* Test plugins, written in C11 against the ABI alone. Compiled several times, each with one
 * AVT_TEST_FAULT_* defined, into files that each break the contract in one way. Without a fault
 * the file holds a robot (its joints jump to the command, one period late) and a controller that
 * walks the joints towards a `target` at `speed`; the robot refuses a command with NaN or beyond
 * |q| > 3 rad (its joint limits). Every file counts whether its real-time calls run inside the host's
 * real-time scope (avt.thread-check/1) and says so at deactivate. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <time.h>

#include "avt/abi.h"

typedef struct test_state {
  const avt_host_t* host;
  const avt_host_log_t* log;
  const avt_host_params_t* params;
  avt_plugin_t plugin;
  uint32_t joints;
  double q[AVT_MAX_JOINTS], q_c[AVT_MAX_JOINTS], target[AVT_MAX_JOINTS];
  double speed, period_s;
  uint64_t updates;
  bool have_state;
  int robot_fault;         /* AVT_TEST_FAULT_STATE_FAULT: the state says the robot faulted */
  const avt_host_thread_check_t* threads;
  uint64_t rt_calls, rt_inside; /* real-time calls, and those the host said were on its rt thread */
  int init_inside;              /* init (a main-thread call) was said to be on the rt thread */
  int simulated_at_init;        /* avt.clock/1's is_simulated in init */
  uint64_t steps;
} test_state_t;

/* one real-time call: was it inside the host's real-time scope? */
static void rt_call(test_state_t* s) {
  ++s->rt_calls;
  if (s->threads && s->threads->is_rt_thread(s->host)) ++s->rt_inside;
}

/* CPU-busy (thread CPU time) or asleep (wall time, no CPU) for `seconds` */
#if defined(AVT_TEST_FAULT_OVERRUN) || defined(AVT_TEST_FAULT_SLOW_READ) || defined(AVT_TEST_FAULT_SLOW_STEP)
static void busy_for(double seconds) {
  struct timespec start, now;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &start);
  do {
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  } while ((double)(now.tv_sec - start.tv_sec) + 1e-9 * (double)(now.tv_nsec - start.tv_nsec) < seconds);
}
#endif
#if defined(AVT_TEST_FAULT_SLEEP_UPDATE)
static void asleep_for(double seconds) {
  struct timespec t = {(time_t)seconds, (long)((seconds - (double)(time_t)seconds) * 1e9)};
  nanosleep(&t, NULL);
}
#endif

static test_state_t* self_of(const avt_plugin_t* p) { return (test_state_t*)p->plugin_data; }

static void say(test_state_t* s, avt_log_severity_t severity, const char* text) {
  if (s->log) s->log->log(s->host, severity, text);
}

static bool plugin_init(const avt_plugin_t* p) {
  test_state_t* s = self_of(p);
  s->log = (const avt_host_log_t*)s->host->get_extension(s->host, AVT_EXT_LOG);
  s->params = (const avt_host_params_t*)s->host->get_extension(s->host, AVT_EXT_PARAMS);
  s->threads = (const avt_host_thread_check_t*)s->host->get_extension(s->host, AVT_EXT_THREAD_CHECK);
  s->init_inside = s->threads && s->threads->is_rt_thread(s->host);
  const avt_host_clock_t* clock = (const avt_host_clock_t*)s->host->get_extension(s->host, AVT_EXT_CLOCK);
  s->simulated_at_init = clock ? (int)clock->is_simulated(s->host) : -1;
#ifdef AVT_TEST_FAULT_MINOR_NEWER
  /* a newer plugin asks for something this host does not have, and copes */
  if (s->host->get_extension(s->host, "avt.future-service/1") == NULL) {
    say(s, AVT_LOG_INFO, "host has no avt.future-service/1: using the 1.0 behaviour");
  }
#endif
#ifdef AVT_TEST_FAULT_PLUGIN_INIT
  say(s, AVT_LOG_ERROR, "init refused on purpose (test)");
  return false;
#endif
  int64_t joints = 6;
  if (s->params) s->params->get_integer(s->host, "joints", &joints);
  if (joints < 1 || joints > AVT_MAX_JOINTS) {
    say(s, AVT_LOG_ERROR, "joints out of range");
    if (s->params) s->params->reject(s->host, "joints", "must be between 1 and 8");
    return false;
  }
  s->joints = (uint32_t)joints;
  s->speed = 1.0;
  if (s->params) {
    s->params->get_number(s->host, "speed", &s->speed);
    double target[AVT_MAX_JOINTS] = {0};
    const int64_t n = s->params->get_numbers(s->host, "target", target, AVT_MAX_JOINTS);
    if (n >= 0 && n != (int64_t)s->joints) {
      s->params->reject(s->host, "target", "needs one value per joint");
      return false;
    }
    memcpy(s->target, target, sizeof target);
  }
  return true;
}

static void plugin_destroy(const avt_plugin_t* p) {
#ifdef AVT_TEST_FAULT_LEAKY
  (void)p; /* forgets to free its state */
#else
  free(self_of(p));
#endif
}

static bool plugin_activate(const avt_plugin_t* p, double period_s) {
  test_state_t* s = self_of(p);
#ifdef AVT_TEST_FAULT_ACTIVATE_HANG
  if (strcmp(p->desc->kind, AVT_PLUGIN_KIND_ROBOT) == 0) sleep(60); /* a driver waiting for a device that never answers */
#endif
  s->period_s = period_s;
  {
    const avt_host_clock_t* clock = (const avt_host_clock_t*)s->host->get_extension(s->host, AVT_EXT_CLOCK);
    char text[96];
    snprintf(text, sizeof text, "clock: is_simulated %d at init, %d at activate", s->simulated_at_init,
             clock ? (int)clock->is_simulated(s->host) : -1);
    say(s, AVT_LOG_INFO, text);
  }
  s->updates = 0;
  s->steps = 0;
  s->have_state = false;
  s->rt_calls = s->rt_inside = 0;
  return true;
}

static void plugin_deactivate(const avt_plugin_t* p) {
  test_state_t* s = self_of(p);
  char text[160];
  snprintf(text, sizeof text, "rt scope: %llu of %llu real-time calls inside, init %s", (unsigned long long)s->rt_inside,
           (unsigned long long)s->rt_calls, s->init_inside ? "inside" : "outside");
  say(s, AVT_LOG_INFO, text);
}

static avt_status_t plugin_update(const avt_plugin_t* p, const avt_update_context_t* context) {
  test_state_t* s = self_of(p);
  rt_call(s);
  ++s->updates;
  memcpy(s->q, s->q_c, sizeof s->q);
  s->have_state = true;
  /* the faults are the robot's; the controller of a faulty file behaves */
  if (strcmp(p->desc->kind, AVT_PLUGIN_KIND_ROBOT) != 0) return AVT_OK;
#ifdef AVT_TEST_FAULT_OVERRUN
  /* busy for three periods once (tick 5: tolerated, counted), then for 1.5 periods three updates in
   * a row (ticks 20-22: stopped) */
  if (context->tick == 5 || (context->tick >= 20 && context->tick <= 22)) {
    busy_for((context->tick == 5 ? 3.0 : 1.5) * context->period_s); /* in simulated time the budget is CPU time */
  }
#endif
#ifdef AVT_TEST_FAULT_SLEEP_UPDATE
  /* asleep (no CPU) for 1.5 periods, three updates in a row: a driver blocking on I/O */
  if (context->tick >= 20 && context->tick <= 22) asleep_for(1.5 * context->period_s);
#endif
#ifdef AVT_TEST_FAULT_UPDATE_ERROR
  if (context->tick == 10) return AVT_ERROR_DEVICE;
#endif
#ifdef AVT_TEST_FAULT_NAN_STATE
  if (context->tick >= 20) s->q[0] = NAN;
#endif
#ifdef AVT_TEST_FAULT_STATE_FAULT
  if (context->tick >= 20) s->robot_fault = 1; /* the robot's controller stops (an E-stop, a drive fault) */
#endif
  (void)context;
  return AVT_OK;
}

/* robot */
static uint32_t robot_joint_count(const avt_plugin_t* p) { return self_of(p)->joints; }
static avt_status_t robot_read_state(const avt_plugin_t* p, avt_joint_state_t* state) {
  test_state_t* s = self_of(p);
  rt_call(s);
#ifdef AVT_TEST_FAULT_SLOW_READ
  /* read_state busy for 1.5 periods from update 20 on */
  if (s->updates >= 20) busy_for(1.5 * s->period_s);
#endif
  if (!s->have_state) return AVT_ERROR_NOT_READY;
  /* ABI 1.3: the reader's struct_size is its capacity (0: a reader before 1.3, the whole struct) */
  const size_t capacity = state->struct_size == 0 || state->struct_size > sizeof *state ? sizeof *state : state->struct_size;
  if (capacity < 2 * sizeof(uint32_t)) return AVT_ERROR_BAD_ARGUMENT;
  avt_joint_state_t mine;
  memset(&mine, 0, sizeof mine);
  mine.struct_size = (uint32_t)capacity;
  mine.joint_count = s->joints;
  memcpy(mine.q, s->q, sizeof s->q);
  mine.flags = AVT_ROBOT_STATE_VALID | (s->robot_fault ? AVT_ROBOT_STATE_FAULT : 0u);
  memcpy(state, &mine, capacity);
  return AVT_OK;
}
#ifndef AVT_TEST_FAULT_NULL_EXTENSION
static avt_status_t robot_write_command(const avt_plugin_t* p, const avt_joint_command_t* command) {
  test_state_t* s = self_of(p);
  rt_call(s);
#ifdef AVT_TEST_FAULT_ACCEPTS_ANY
  /* takes anything, NaN and beyond its limits included (what `plugins check` must catch) */
  memcpy(s->q_c, command->q_c, sizeof s->q_c);
  return AVT_OK;
#endif
  if (command->joint_count != s->joints) return AVT_ERROR_BAD_ARGUMENT;
  for (uint32_t i = 0; i < s->joints; ++i) {
    if (!isfinite(command->q_c[i])) return AVT_ERROR_NOT_FINITE;
  }
  for (uint32_t i = 0; i < s->joints; ++i) {
    if (fabs(command->q_c[i]) > 3.0) return AVT_ERROR_LIMIT;
  }
  memcpy(s->q_c, command->q_c, sizeof s->q_c);
  return AVT_OK;
}
#endif
static const avt_plugin_robot_t robot_ext = {robot_joint_count, robot_read_state,
#ifdef AVT_TEST_FAULT_NULL_EXTENSION
                                             NULL
#else
                                             robot_write_command
#endif
};


/* controller: walk each joint towards target at `speed` rad/s */
static avt_status_t controller_step(const avt_plugin_t* p, const avt_controller_input_t* in,
                                    avt_controller_output_t* out) {
  test_state_t* s = self_of(p);
  rt_call(s);
  ++s->steps;
#ifdef AVT_TEST_FAULT_STEP_NOT_READY
  if (s->steps <= 10) return AVT_ERROR_NOT_READY; /* "not yet": its first 10 periods */
#endif
#ifdef AVT_TEST_FAULT_STEP_ENDED
  if (s->steps > 20) return AVT_ENDED; /* done after 20 periods (a scripted job) */
#endif
#ifdef AVT_TEST_FAULT_SLOW_STEP
  if (s->steps >= 10) busy_for(1.5 * s->period_s); /* a step of 15 ms at 10 ms, from the 10th on */
#endif
  for (uint32_t i = 0; i < in->robot.joint_count && i < AVT_MAX_JOINTS; ++i) {
    if (!isfinite(in->robot.q[i])) return AVT_ERROR_NOT_FINITE; /* never passes NaN on */
  }
  const double max_step = s->speed * s->period_s;
  out->command.struct_size = sizeof out->command;
  out->command.joint_count = in->robot.joint_count;
  out->command.stamp_s = in->time_s;
  for (uint32_t i = 0; i < in->robot.joint_count && i < AVT_MAX_JOINTS; ++i) {
    double step = s->target[i] - in->robot.q[i];
    if (step > max_step) step = max_step;
    if (step < -max_step) step = -max_step;
    out->command.q_c[i] = in->robot.q[i] + step;
    out->command.q_dot_c[i] = step / s->period_s;
  }
  out->phi_d = 0.0;
  return AVT_OK;
}
static const avt_plugin_controller_t controller_ext = {controller_step};

static const void* robot_get_extension(const avt_plugin_t* p, const char* id) {
  (void)p;
  return strcmp(id, AVT_EXT_ROBOT) == 0 ? &robot_ext : NULL;
}
static const void* controller_get_extension(const avt_plugin_t* p, const char* id) {
  (void)p;
  return strcmp(id, AVT_EXT_CONTROLLER) == 0 ? &controller_ext : NULL;
}

#if defined(AVT_TEST_FAULT_WRONG_MAJOR)
#define TEST_ABI {AVT_ABI_VERSION_MAJOR + 1, 0, 0}
#elif defined(AVT_TEST_FAULT_MINOR_NEWER)
#define TEST_ABI {AVT_ABI_VERSION_MAJOR, AVT_ABI_VERSION_MINOR + 3, 0}
#else
#define TEST_ABI AVT_ABI_VERSION_INIT
#endif

static const avt_plugin_descriptor_t descriptors[] = {
    {TEST_ABI, "org.avteleop.test.robot", "Test robot", "avteleop tests", "1.0.0",
     "joints follow the command one period late", AVT_PLUGIN_KIND_ROBOT},
    {TEST_ABI, "org.avteleop.test.controller", "Test controller", "avteleop tests", "1.0.0",
     "walks the joints towards a target", AVT_PLUGIN_KIND_CONTROLLER},
};

static uint32_t factory_count(const avt_plugin_factory_t* f) {
  (void)f;
  return 2;
}
static const avt_plugin_descriptor_t* factory_descriptor(const avt_plugin_factory_t* f, uint32_t i) {
  (void)f;
  return i < 2 ? &descriptors[i] : NULL;
}
static const avt_plugin_t* factory_create(const avt_plugin_factory_t* f, const avt_host_t* host,
                                          const char* id) {
  (void)f;
  const avt_plugin_descriptor_t* desc = NULL;
  for (int i = 0; i < 2; ++i) {
    if (strcmp(id, descriptors[i].id) == 0) desc = &descriptors[i];
  }
  if (!desc) return NULL;
  test_state_t* s = (test_state_t*)calloc(1, sizeof *s);
  if (!s) return NULL;
  s->host = host;
  s->plugin.desc = desc;
  s->plugin.plugin_data = s;
  s->plugin.init = plugin_init;
  s->plugin.destroy = plugin_destroy;
  s->plugin.activate = plugin_activate;
  s->plugin.deactivate = plugin_deactivate;
  s->plugin.update = plugin_update;
#ifdef AVT_TEST_FAULT_NULL_UPDATE
  s->plugin.update = NULL;
#endif
  s->plugin.get_extension = desc == &descriptors[0] ? robot_get_extension : controller_get_extension;
  return &s->plugin;
}
static const avt_plugin_factory_t factory = {factory_count, factory_descriptor, factory_create};

static bool entry_init(const char* path) {
  (void)path;
#ifdef AVT_TEST_FAULT_ENTRY_INIT
  return false;
#else
  return true;
#endif
}
static void entry_deinit(void) {}
static const void* entry_get_factory(const char* id) {
  return strcmp(id, AVT_PLUGIN_FACTORY_ID) == 0 ? &factory : NULL;
}

#ifdef AVT_TEST_FAULT_NO_ENTRY
/* exports something, but not the entry */
AVT_EXPORT const avt_plugin_entry_t some_other_symbol = {TEST_ABI, entry_init, entry_deinit, entry_get_factory};
#else
const avt_plugin_entry_t avt_plugin_entry = {TEST_ABI, entry_init, entry_deinit, entry_get_factory};
#endif
