/* Three plugins in C against the plugin ABI alone (avt/abi.h), as an integrator writes them from
 * docs/PLUGINS.md: a robot, an F/T sensor and a controller. None names the robot: each takes the
 * cell's from the host (avt.robot-model/1).
 *
 *   com.example.c.robot       joints follow the command with a first-order lag; limits and home
 *                             from the cell's robot; refuses NaN and out-of-limit commands.
 *                             `tau` (s, 0.02); `accept_anything` (false: a broken driver).
 *   com.example.c.wrench      a sensor at rest: `bias` (N, 3 numbers) times `gain` (1).
 *   com.example.c.controller  moves the joints to the cell's home at `speed` (rad/s, 0.5) and
 *                             holds; `tip_link` (the cell's): the tool frame it was written for,
 *                             declared to the host; `end_after` (periods, 0: never): its job
 *                             ends (AVT_ENDED) after that many steps. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avt/abi.h"

typedef struct c_plugin {
  avt_plugin_t plugin;
  const avt_host_t* host;
  const avt_host_log_t* log;
  const avt_host_params_t* params;
  avt_robot_model_t model;
  double period_s;
  /* robot */
  double q[AVT_MAX_JOINTS], q_dot[AVT_MAX_JOINTS], q_c[AVT_MAX_JOINTS];
  double tau;
  bool accept_anything, have_state;
  /* wrench */
  double bias[3], gain;
  uint64_t sequence;
  double stamp_s;
  /* controller */
  double speed;
  int64_t end_after, steps;
} c_plugin_t;

static c_plugin_t* self_of(const avt_plugin_t* p) { return (c_plugin_t*)p->plugin_data; }

static void say(const c_plugin_t* s, avt_log_severity_t severity, const char* text) {
  if (s->log) s->log->log(s->host, severity, text);
}

static bool is(const avt_plugin_t* p, const char* kind) { return strcmp(p->desc->kind, kind) == 0; }

/* ABI 1.3: a struct to fill carries the reader's capacity in struct_size (0: a reader before 1.3,
 * the whole struct): copy what fits of ours, and say how much. */
static avt_status_t copy_out(void* reader, const void* mine, size_t size) {
  uint32_t capacity;
  memcpy(&capacity, reader, sizeof capacity);
  if (capacity == 0) capacity = (uint32_t)size;
  if (capacity < 2 * sizeof(uint32_t)) return AVT_ERROR_BAD_ARGUMENT;
  const size_t n = capacity < size ? capacity : size;
  memcpy(reader, mine, n);
  const uint32_t written = (uint32_t)n;
  memcpy(reader, &written, sizeof written);
  return AVT_OK;
}

static bool plugin_init(const avt_plugin_t* p) {
  c_plugin_t* s = self_of(p);
  s->log = (const avt_host_log_t*)s->host->get_extension(s->host, AVT_EXT_LOG);
  s->params = (const avt_host_params_t*)s->host->get_extension(s->host, AVT_EXT_PARAMS);
  const avt_host_robot_model_t* robot =
      (const avt_host_robot_model_t*)s->host->get_extension(s->host, AVT_EXT_ROBOT_MODEL);
  s->model.struct_size = sizeof s->model;
  if (!robot || robot->get(s->host, &s->model) != AVT_OK) {
    say(s, AVT_LOG_ERROR, "needs the cell's robot: a host with avt.robot-model/1 (ABI 1.3)");
    return false;
  }
  if (!s->params) return true;
  if (is(p, AVT_PLUGIN_KIND_ROBOT)) {
    s->tau = 0.02;
    s->params->get_number(s->host, "tau", &s->tau);
    if (!(s->tau > 0.0)) {
      s->params->reject(s->host, "tau", "must be positive (s)");
      return false;
    }
    s->params->get_bool(s->host, "accept_anything", &s->accept_anything);
  } else if (is(p, AVT_PLUGIN_KIND_WRENCH)) {
    s->gain = 1.0;
    s->params->get_number(s->host, "gain", &s->gain);
    const int64_t n = s->params->get_numbers(s->host, "bias", s->bias, 3);
    if (n >= 0 && n != 3) {
      s->params->reject(s->host, "bias", "needs 3 numbers (N)");
      return false;
    }
  } else {
    s->speed = 0.5;
    s->params->get_number(s->host, "speed", &s->speed);
    s->params->get_integer(s->host, "end_after", &s->end_after);
    char tip[128];
    const int64_t n = s->params->get_string(s->host, "tip_link", tip, sizeof tip);
    if (n >= (int64_t)sizeof tip) {
      s->params->reject(s->host, "tip_link", "is too long");
      return false;
    }
    if (n >= 0) {  /* written for another tool frame? the host compares it with the cell's robot */
      avt_robot_model_t mine = s->model;
      mine.tip_link = tip;
      if (!robot->declare_chain(s->host, &mine)) return false;
    }
  }
  return true;
}

static void plugin_destroy(const avt_plugin_t* p) { free(self_of(p)); }

static bool plugin_activate(const avt_plugin_t* p, double period_s) {
  c_plugin_t* s = self_of(p);
  s->period_s = period_s;
  s->steps = 0;
  s->sequence = 0;
  s->have_state = false;
  for (uint32_t i = 0; i < s->model.joint_count; ++i) {
    s->q[i] = s->q_c[i] = s->model.home[i];
    s->q_dot[i] = 0.0;
  }
  return true;
}

static void plugin_deactivate(const avt_plugin_t* p) { (void)p; }

static avt_status_t plugin_update(const avt_plugin_t* p, const avt_update_context_t* context) {
  c_plugin_t* s = self_of(p);
  if (is(p, AVT_PLUGIN_KIND_ROBOT)) {
    const double a = context->period_s / (s->tau + context->period_s);
    for (uint32_t i = 0; i < s->model.joint_count; ++i) {
      const double next = s->q[i] + a * (s->q_c[i] - s->q[i]);
      s->q_dot[i] = (next - s->q[i]) / context->period_s;
      s->q[i] = next;
    }
    s->have_state = true;
  } else if (is(p, AVT_PLUGIN_KIND_WRENCH)) {
    ++s->sequence;
  }
  s->stamp_s = context->time_s;
  return AVT_OK;
}

/* robot */
static uint32_t robot_joint_count(const avt_plugin_t* p) { return self_of(p)->model.joint_count; }
static avt_status_t robot_read_state(const avt_plugin_t* p, avt_joint_state_t* reader) {
  const c_plugin_t* s = self_of(p);
  if (!s->have_state) return AVT_ERROR_NOT_READY;
  avt_joint_state_t state;
  memset(&state, 0, sizeof state);
  state.struct_size = sizeof state;
  state.joint_count = s->model.joint_count;
  state.stamp_s = s->stamp_s;
  for (uint32_t i = 0; i < s->model.joint_count; ++i) {
    state.q[i] = s->q[i];
    state.q_dot[i] = s->q_dot[i];
  }
  state.flags = AVT_ROBOT_STATE_VALID;
  return copy_out(reader, &state, sizeof state);
}
static avt_status_t robot_write_command(const avt_plugin_t* p, const avt_joint_command_t* command) {
  c_plugin_t* s = self_of(p);
  if (command->joint_count != s->model.joint_count) return AVT_ERROR_BAD_ARGUMENT;
  if (!s->accept_anything) {
    for (uint32_t i = 0; i < command->joint_count; ++i) {
      if (!isfinite(command->q_c[i])) return AVT_ERROR_NOT_FINITE;
      if (command->q_c[i] < s->model.lower[i] || command->q_c[i] > s->model.upper[i]) return AVT_ERROR_LIMIT;
    }
  }
  for (uint32_t i = 0; i < command->joint_count; ++i) s->q_c[i] = command->q_c[i];
  return AVT_OK;
}
static const avt_plugin_robot_t robot_ext = {robot_joint_count, robot_read_state, robot_write_command};

/* F/T sensor */
static avt_status_t wrench_read(const avt_plugin_t* p, avt_wrench_sample_t* reader) {
  const c_plugin_t* s = self_of(p);
  if (s->sequence == 0) return AVT_ERROR_NOT_READY;
  avt_wrench_sample_t sample;
  memset(&sample, 0, sizeof sample);
  sample.struct_size = sizeof sample;
  sample.flags = AVT_WRENCH_VALID;
  sample.stamp_s = s->stamp_s;
  sample.sequence = s->sequence;
  for (int i = 0; i < 3; ++i) sample.force[i] = s->gain * s->bias[i];
  return copy_out(reader, &sample, sizeof sample);
}
static const avt_plugin_wrench_t wrench_ext = {wrench_read};

/* controller: to the cell's home at `speed`, then hold */
static avt_status_t controller_step(const avt_plugin_t* p, const avt_controller_input_t* in,
                                    avt_controller_output_t* reader) {
  c_plugin_t* s = self_of(p);
  if (s->end_after > 0 && s->steps >= s->end_after) return AVT_ENDED;
  ++s->steps;
  const uint32_t n = in->robot.joint_count;
  if (n != s->model.joint_count) return AVT_ERROR_BAD_ARGUMENT;
  for (uint32_t i = 0; i < n; ++i) {
    if (!isfinite(in->robot.q[i])) return AVT_ERROR_NOT_FINITE;
  }
  const double max_step = s->speed * s->period_s;
  avt_controller_output_t output;
  avt_controller_output_t* out = &output;
  memset(out, 0, sizeof *out);
  out->struct_size = sizeof *out;
  out->command.struct_size = sizeof out->command;
  out->command.joint_count = n;
  out->command.stamp_s = in->time_s;
  for (uint32_t i = 0; i < n; ++i) {
    double step = s->model.home[i] - in->robot.q[i];
    if (step > max_step) step = max_step;
    if (step < -max_step) step = -max_step;
    out->command.q_c[i] = in->robot.q[i] + step;
    out->command.q_dot_c[i] = step / s->period_s;
  }
  return copy_out(reader, out, sizeof *out);
}
static const avt_plugin_controller_t controller_ext = {controller_step};

static const void* get_extension(const avt_plugin_t* p, const char* id) {
  if (is(p, AVT_PLUGIN_KIND_ROBOT) && strcmp(id, AVT_EXT_ROBOT) == 0) return &robot_ext;
  if (is(p, AVT_PLUGIN_KIND_WRENCH) && strcmp(id, AVT_EXT_WRENCH) == 0) return &wrench_ext;
  if (is(p, AVT_PLUGIN_KIND_CONTROLLER) && strcmp(id, AVT_EXT_CONTROLLER) == 0) return &controller_ext;
  return NULL;
}

static const avt_plugin_descriptor_t descriptors[] = {
    {AVT_ABI_VERSION_INIT, "com.example.c.robot", "C robot", "example", "1.0.0",
     "joints follow the command with a first-order lag", AVT_PLUGIN_KIND_ROBOT},
    {AVT_ABI_VERSION_INIT, "com.example.c.wrench", "C F/T sensor", "example", "1.0.0", "a sensor at rest",
     AVT_PLUGIN_KIND_WRENCH},
    {AVT_ABI_VERSION_INIT, "com.example.c.controller", "C controller", "example", "1.0.0",
     "to the cell's home, and holds", AVT_PLUGIN_KIND_CONTROLLER},
};
#define COUNT (sizeof descriptors / sizeof descriptors[0])

static uint32_t factory_count(const avt_plugin_factory_t* f) {
  (void)f;
  return COUNT;
}
static const avt_plugin_descriptor_t* factory_descriptor(const avt_plugin_factory_t* f, uint32_t i) {
  (void)f;
  return i < COUNT ? &descriptors[i] : NULL;
}
static const avt_plugin_t* factory_create(const avt_plugin_factory_t* f, const avt_host_t* host, const char* id) {
  (void)f;
  const avt_plugin_descriptor_t* desc = NULL;
  for (size_t i = 0; i < COUNT; ++i) {
    if (strcmp(id, descriptors[i].id) == 0) desc = &descriptors[i];
  }
  if (!desc) return NULL;
  c_plugin_t* s = (c_plugin_t*)calloc(1, sizeof *s);
  if (!s) return NULL;
  s->host = host;
  s->plugin.desc = desc;
  s->plugin.plugin_data = s;
  s->plugin.init = plugin_init;
  s->plugin.destroy = plugin_destroy;
  s->plugin.activate = plugin_activate;
  s->plugin.deactivate = plugin_deactivate;
  s->plugin.update = plugin_update;
  s->plugin.get_extension = get_extension;
  return &s->plugin;
}
static const avt_plugin_factory_t factory = {factory_count, factory_descriptor, factory_create};

static bool entry_init(const char* path) {
  (void)path;
  return true;
}
static void entry_deinit(void) {}
static const void* entry_get_factory(const char* id) { return strcmp(id, AVT_PLUGIN_FACTORY_ID) == 0 ? &factory : NULL; }

const avt_plugin_entry_t avt_plugin_entry = {AVT_ABI_VERSION_INIT, entry_init, entry_deinit, entry_get_factory};
