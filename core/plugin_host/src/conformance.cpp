#include "avt/plugin_host/conformance.h"

#include <algorithm>
#include <chrono>
#include <thread>
#include <cmath>
#include <cstdio>
#include <cstddef>
#include <cstring>
#include <limits>
#include <memory>

#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/robot_model.h"

namespace avt::plugin_host {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Ms(double seconds) {
  char text[32];
  if (seconds < 1e-3) {
    std::snprintf(text, sizeof text, "%.1f us", seconds * 1e6);
  } else {
    std::snprintf(text, sizeof text, "%.3f ms", seconds * 1e3);
  }
  return text;
}

std::string Status(avt_status_t s) { return std::string(StatusName(s)) + " (" + std::to_string(s) + ")"; }

bool Finite(const double* v, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// The findings of one plugin: "ok: id: item" / "FAIL: id: item".
struct Findings {
  std::string id;
  std::vector<std::string>* lines;
  bool passed = true;
  void Ok(const std::string& item) { lines->push_back("ok: " + id + ": " + item); }
  void Fail(const std::string& item) {
    lines->push_back("FAIL: " + id + ": " + item);
    passed = false;
  }
  bool Check(bool good, const std::string& ok_text, const std::string& fail_text) {
    good ? Ok(ok_text) : Fail(fail_text);
    return good;
  }
};

// ABI 1.3: a reader's struct_size is its capacity. `read` is given an older, smaller reader
// (`capacity` bytes of T) in front of bytes marked 0x5A that the plugin must not touch: it passes
// when nothing beyond was written and the size it wrote back is within the capacity.
template <typename T, typename Read>
void CheckCapacity(Findings& f, const char* call, size_t capacity, Read&& read) {
  T reader;
  std::memset(static_cast<void*>(&reader), 0x5A, sizeof reader);
  reader.struct_size = static_cast<uint32_t>(capacity);
  read(&reader);
  const auto* bytes = reinterpret_cast<const unsigned char*>(&reader);
  bool kept = reader.struct_size <= capacity;
  for (size_t i = capacity; i < sizeof reader; ++i) kept = kept && bytes[i] == 0x5A;
  f.Check(kept,
          std::string(call) + " writes within the reader's struct_size (an older reader's " + std::to_string(capacity) +
              " of " + std::to_string(sizeof(T)) + " bytes)",
          std::string(call) + " wrote beyond the reader's struct_size of " + std::to_string(capacity) +
              " bytes (ABI 1.3: copy min(struct_size, sizeof) and write back the size: docs/PLUGINS.md)");
}

// What the checks step a controller from: the [check] robot state, far from the workpiece.
avt_controller_input_t ControllerInput(const std::vector<double>& robot_q) {
  avt_controller_input_t input{};
  input.struct_size = sizeof input;
  input.robot.struct_size = sizeof input.robot;
  input.robot.flags = AVT_ROBOT_STATE_VALID;
  input.robot.joint_count = static_cast<uint32_t>(robot_q.size());
  for (size_t j = 0; j < robot_q.size(); ++j) input.robot.q[j] = robot_q[j];
  input.flags = AVT_CONTROLLER_INPUT_VISION_VALID;
  input.d = 1.0;  // m: far from the workpiece
  input.n[2] = -1.0;
  return input;
}

// A robot: its state, its own position taken back, NaN and out-of-limit commands refused, and a
// robot that still holds a finite state after them.
void CheckRobot(PluginInstance& instance, Findings& f) {
  avt_joint_state_t state{};
  state.struct_size = sizeof state;
  const uint32_t joints = instance.robot()->joint_count(instance.plugin());
  const avt_status_t read = instance.ReadRobotState(&state);
  if (!f.Check(read == AVT_OK, "read_state gives a state", "read_state returned " + Status(read) + " after the updates")) return;
  if (!f.Check(state.joint_count == joints, "read_state gives joint_count() = " + std::to_string(joints) + " joints",
               "read_state gave " + std::to_string(state.joint_count) + " joints, joint_count() says " +
                   std::to_string(joints))) {
    return;
  }
  if (!f.Check(Finite(state.q, joints) && Finite(state.q_dot, joints) && std::isfinite(state.stamp_s),
               "the state is finite", "read_state gave non-finite joint values or stamp")) {
    return;
  }
  f.Check(state.flags & AVT_ROBOT_STATE_VALID, "the state is flagged AVT_ROBOT_STATE_VALID",
          "the state is not flagged AVT_ROBOT_STATE_VALID after the updates");
  CheckCapacity<avt_joint_state_t>(f, "read_state", offsetof(avt_joint_state_t, q_dot),
                                   [&](avt_joint_state_t* r) { return instance.ReadRobotState(r); });
  avt_joint_command_t command{};
  command.struct_size = sizeof command;
  command.joint_count = joints;
  command.stamp_s = state.stamp_s;
  for (uint32_t j = 0; j < joints; ++j) command.q_c[j] = state.q[j];
  const avt_status_t hold = instance.WriteCommand(&command);
  f.Check(hold == AVT_OK, "write_command takes its own position", "write_command refused its own current position: " + Status(hold));
  avt_joint_command_t nan = command;
  nan.q_c[joints - 1] = kNaN;
  const avt_status_t refused_nan = instance.WriteCommand(&nan);
  f.Check(refused_nan < 0, "write_command refuses a NaN command (" + Status(refused_nan) + ")",
          "write_command accepted a command with NaN (it must refuse it, AVT_ERROR_NOT_FINITE, and hold)");
  avt_joint_command_t far = command;
  far.q_c[0] = state.q[0] + 100.0;  // rad: outside any revolute joint's limits
  const avt_status_t refused_far = instance.WriteCommand(&far);
  f.Check(refused_far < 0, "write_command refuses a command outside the joint limits (" + Status(refused_far) + ")",
          "write_command accepted joint 1 at q + 100 rad (it must refuse it, AVT_ERROR_LIMIT, and hold)");
  // after the refusals the robot holds: a few more periods, the state still finite and near
  for (int k = 0; k < 5 && instance.running(); ++k) {
    avt_update_context_t context{sizeof(avt_update_context_t), 0, 0, 0.0, instance.period_s()};
    instance.Update(context);
  }
  avt_joint_state_t after{};
  after.struct_size = sizeof after;
  const avt_status_t again = instance.ReadRobotState(&after);
  bool held = again == AVT_OK && Finite(after.q, joints);
  for (uint32_t j = 0; held && j < joints; ++j) held = std::abs(after.q[j] - state.q[j]) < 1.0;
  f.Check(held, "after the refused commands the state is finite and the joints where they were",
          "after the refused commands the state is not finite, or a joint moved by a radian or more");
}

// A controller, stepped from the robot state the check is given ([check] robot_q): a finite
// command of that joint count, and no NaN passed on from a NaN joint state or a NaN distance.
void CheckController(PluginInstance& instance, const std::vector<double>& robot_q, Findings& f) {
  if (!f.Check(!robot_q.empty() && robot_q.size() <= AVT_MAX_JOINTS, "stepped from the [check] robot_q state",
               "a controller is checked from a joint state of the robot it controls: give [check] robot_q = [...] "
               "in the --params file (docs/PLUGINS.md)")) {
    return;
  }
  const auto joints = static_cast<uint32_t>(robot_q.size());
  const avt_controller_input_t input = ControllerInput(robot_q);
  avt_controller_output_t output{};
  output.struct_size = sizeof output;
  avt_status_t status = instance.Step(&input, &output);
  if (!f.Check(status == AVT_OK || status == AVT_ERROR_NOT_READY, "step takes the state (" + Status(status) + ")",
               "step refused a valid joint state of " + std::to_string(joints) + " joints: " + Status(status))) {
    return;
  }
  if (status == AVT_OK) {
    const auto& c = output.command;
    f.Check(c.joint_count == joints && Finite(c.q_c, joints) && Finite(c.q_dot_c, joints),
            "step gives a finite command of " + std::to_string(joints) + " joints",
            "step's command has " + std::to_string(c.joint_count) + " joints or values that are not finite");
  }
  auto safe = [&](avt_status_t s, const avt_controller_output_t& out) {
    if (s < 0) return true;  // refused
    if (out.flags & AVT_CONTROLLER_OUTPUT_HOLDING) return Finite(out.command.q_c, out.command.joint_count);
    return out.command.joint_count == joints && Finite(out.command.q_c, joints) && Finite(out.command.q_dot_c, joints);
  };
  // NaN inputs last: a controller may refuse them with an error, which stops it (safe: the host
  // then holds the robot)
  avt_controller_input_t bad = input;
  bad.d = kNaN;
  output = {};
  output.struct_size = sizeof output;
  status = instance.Step(&bad, &output);
  f.Check(safe(status, output), "a NaN distance d gives no NaN command (" + Status(status) + ")",
          "a NaN distance d gave a command with NaN and no error");
  if (instance.stop_pending()) {
    instance.FinishStop();
    f.Ok("it refused the NaN distance with an error and was stopped (the robot would hold): " + instance.stop_reason());
    return;
  }
  bad = input;
  bad.robot.q[0] = kNaN;
  output = {};
  output.struct_size = sizeof output;
  status = instance.Step(&bad, &output);
  f.Check(safe(status, output), "a NaN joint state gives no NaN command (" + Status(status) + ")",
          "a NaN joint state gave a command with NaN and no error");
  if (instance.stop_pending()) {
    instance.FinishStop();
    f.Ok("it refused the NaN joint state with an error and was stopped (the robot would hold)");
  }
}

// An F/T sensor: a valid, finite sample, and samples that advance.
void CheckWrench(PluginInstance& instance, Findings& f) {
  avt_wrench_sample_t sample{};
  sample.struct_size = sizeof sample;
  const avt_status_t read = instance.ReadWrench(&sample);
  if (!f.Check(read == AVT_OK, "read gives a sample",
               "read returned " + Status(read) + " after the updates (a sensor streams once active; a simulated "
               "one may need [check] robot_q: see docs/PLUGINS.md)")) {
    return;
  }
  f.Check((sample.flags & AVT_WRENCH_VALID) && Finite(sample.force, 3) && Finite(sample.torque, 3) &&
              std::isfinite(sample.stamp_s),
          "the sample is valid and finite", "the sample is not flagged AVT_WRENCH_VALID or not finite");
  CheckCapacity<avt_wrench_sample_t>(f, "read", offsetof(avt_wrench_sample_t, torque),
                                     [&](avt_wrench_sample_t* r) { return instance.ReadWrench(r); });
  for (int k = 0; k < 3 && instance.running(); ++k) {
    avt_update_context_t context{sizeof(avt_update_context_t), 0, 0, 0.0, instance.period_s()};
    instance.Update(context);
  }
  avt_wrench_sample_t next{};
  next.struct_size = sizeof next;
  const avt_status_t again = instance.ReadWrench(&next);
  f.Check(again == AVT_OK && next.sequence > sample.sequence, "samples advance (sequence " +
          std::to_string(sample.sequence) + " -> " + std::to_string(next.sequence) + " over 3 updates)",
          "the sample's sequence did not advance over 3 updates (" + Status(again) + ")");
}

// A depth camera: a sane calibration, then a frame of that size, released.
void CheckDepth(PluginInstance& instance, bool paced, Findings& f) {
  avt_depth_intrinsics_t k{};
  k.struct_size = sizeof k;
  instance.depth()->get_intrinsics(instance.plugin(), &k);
  avt_pose_t X_BC{};
  instance.depth()->get_extrinsics(instance.plugin(), &X_BC);
  const bool sane = k.width > 0 && k.height > 0 && k.width <= 8192 && k.height <= 8192 && k.fx > 0.0 && k.fy > 0.0 &&
                    std::isfinite(k.cx) && std::isfinite(k.cy) && k.max_depth_m > k.min_depth_m &&
                    Finite(X_BC.position, 3) && Finite(X_BC.orientation, 4);
  if (!f.Check(sane, "calibration " + std::to_string(k.width) + "x" + std::to_string(k.height) + ", finite pose",
               "get_intrinsics/get_extrinsics gave an unusable calibration (size, focal lengths, depth range or pose)")) {
    return;
  }
  // a frame within a few more periods (a camera's rate may be lower than the update's)
  avt_depth_frame_t frame{};
  avt_status_t acquired = AVT_ERROR_NOT_READY;
  for (int k2 = 0; k2 < 100 && instance.running(); ++k2) {
    frame = {};
    frame.struct_size = sizeof frame;
    acquired = instance.AcquireFrame(&frame);
    if (acquired != AVT_ERROR_NOT_READY) break;
    avt_update_context_t context{sizeof(avt_update_context_t), 0, 0, 0.0, instance.period_s()};
    if (paced) std::this_thread::sleep_for(std::chrono::duration<double>(instance.period_s()));
    instance.Update(context);
  }
  if (!f.Check(acquired == AVT_OK, "acquire_frame gives a frame", "acquire_frame returned " + Status(acquired))) return;
  bool finite = frame.depth_m != nullptr;
  f.Check(frame.width == k.width && frame.height == k.height && finite && std::isfinite(frame.stamp_s),
          "the frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) + " with data",
          "the frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
              ", not the calibration's size, or has no data or a non-finite stamp");
  instance.ReleaseFrame(&frame);
}

// A stylus: sane limits, a finite state, a zero force taken and a NaN one refused.
void CheckHaptic(PluginInstance& instance, Findings& f) {
  avt_haptic_limits_t limits{};
  limits.struct_size = sizeof limits;
  instance.haptic()->get_limits(instance.plugin(), &limits);
  bool limits_ok = std::isfinite(limits.max_stiffness_n_per_m) && limits.max_stiffness_n_per_m > 0.0;
  for (int i = 0; i < 3; ++i) {
    limits_ok = limits_ok && std::isfinite(limits.max_force_n[i]) && limits.max_force_n[i] > 0.0 &&
                limits.workspace_min[i] < limits.workspace_max[i];
  }
  if (!f.Check(limits_ok, "get_limits: positive force limits and stiffness, a workspace",
               "get_limits gave a force limit or stiffness that is not positive, or an empty workspace")) {
    return;
  }
  avt_haptic_state_t state{};
  state.struct_size = sizeof state;
  const avt_status_t read = instance.ReadHapticState(&state);
  if (!f.Check(read == AVT_OK, "read_state gives a state", "read_state returned " + Status(read) + " after the updates")) return;
  bool finite = std::isfinite(state.stamp_s);
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(state.stylus.position[i]) && std::isfinite(state.velocity[i]);
  f.Check(finite, "the state is finite", "read_state gave a non-finite stylus state");
  CheckCapacity<avt_haptic_state_t>(f, "read_state", offsetof(avt_haptic_state_t, velocity),
                                    [&](avt_haptic_state_t* r) { return instance.ReadHapticState(r); });
  const double zero[3] = {0.0, 0.0, 0.0};
  const double nan[3] = {kNaN, 0.0, 0.0};
  const avt_status_t z = instance.WriteForce(zero);
  f.Check(z == AVT_OK, "write_force takes a zero force", "write_force refused a zero force: " + Status(z));
  const avt_status_t n = instance.WriteForce(nan);
  f.Check(n != AVT_OK, "write_force refuses a NaN force (" + Status(n) + ")",
          "write_force accepted a NaN force (it must refuse it and render zero)");
  instance.WriteForce(zero);
}

// What a cell does after each update: read the device (and release a frame), step a controller
// from the check's robot state; each call timed like the update.
void Poll(PluginInstance& instance, const std::vector<double>& robot_q) {
  if (instance.robot()) {
    avt_joint_state_t state{};
    state.struct_size = sizeof state;
    instance.ReadRobotState(&state);
  }
  if (instance.wrench()) {
    avt_wrench_sample_t sample{};
    sample.struct_size = sizeof sample;
    instance.ReadWrench(&sample);
  }
  if (instance.haptic()) {
    avt_haptic_state_t state{};
    state.struct_size = sizeof state;
    instance.ReadHapticState(&state);
  }
  if (instance.depth()) {
    avt_depth_frame_t frame{};
    frame.struct_size = sizeof frame;
    if (instance.AcquireFrame(&frame) == AVT_OK) instance.ReleaseFrame(&frame);
  }
  if (instance.controller() && !robot_q.empty() && robot_q.size() <= AVT_MAX_JOINTS) {
    const avt_controller_input_t input = ControllerInput(robot_q);
    avt_controller_output_t output{};
    output.struct_size = sizeof output;
    instance.Step(&input, &output);
  }
}

}  // namespace

ConformanceReport CheckPluginFile(const std::filesystem::path& file, const ConformanceOptions& options) {
  ConformanceReport report;
  auto ok = [&](const std::string& line) { report.lines.push_back("ok: " + line); };
  auto bad = [&](const std::string& line) { report.lines.push_back("FAIL: " + line); };
  std::vector<std::string> messages;
  LogSink sink = [&](avt_log_severity_t severity, const std::string& source, const std::string& message) {
    if (severity >= AVT_LOG_WARNING) messages.push_back(source + ": " + message);
  };

  std::shared_ptr<PluginLibrary> library;
  try {
    library = PluginLibrary::Open(file);
  } catch (const ConfigError& e) {
    bad(e.reason());
    return report;
  }
  ok("loads; plugin ABI " + VersionString(library->abi_version()) + " (host " +
     std::to_string(AVT_ABI_VERSION_MAJOR) + "." + std::to_string(AVT_ABI_VERSION_MINOR) + ")");
  ok("entry, factory and " + std::to_string(library->descriptors().size()) + " descriptor(s) complete");

  // what the check's host offers through avt.cell-state/1
  avt_joint_state_t cell_state{};
  cell_state.struct_size = sizeof cell_state;
  const bool cell_state_valid = !options.robot_q.empty() && options.robot_q.size() <= AVT_MAX_JOINTS;
  if (cell_state_valid) {
    cell_state.joint_count = static_cast<uint32_t>(options.robot_q.size());
    cell_state.flags = AVT_ROBOT_STATE_VALID;
    for (size_t j = 0; j < options.robot_q.size(); ++j) cell_state.q[j] = options.robot_q[j];
  }

  std::unique_ptr<RobotModel> robot_model;
  if (!options.robot_urdf.empty()) {
    try {
      robot_model = std::make_unique<RobotModel>(options.robot_urdf, options.robot_base_link, options.robot_tip_link, 0,
                                                 options.robot_q, "");
    } catch (const std::exception& e) {
      bad(std::string("the [check] robot: ") + e.what());
      return report;
    }
    ok("offers avt.robot-model/1: " + options.robot_base_link + " -> " + options.robot_tip_link + ", " +
       std::to_string(robot_model->model().joint_count) + " joints");
  }

  bool all_passed = true;
  HostClock clock;
  if (options.paced) clock.SetPaced(true);  // plugins see the wall clock (is_simulated false)
  for (const auto* desc : library->descriptors()) {
    Findings f{desc->id, &report.lines};
    std::vector<double> times;
    std::array<EntryTiming, kEntryCount> timing{};
    bool ended = false;
    for (int cycle = 0; cycle < options.cycles && f.passed && !ended; ++cycle) {
      try {
        auto instance = PluginInstance::Create(library, f.id, "check", options.params, &clock, sink,
                                               [&](InstanceHost& host) {
                                                 host.SetCellState(&cell_state, &cell_state_valid);
                                                 host.SetWorkpiece(options.workpiece_pose, options.workpiece_mesh);
                                                 if (robot_model) host.SetRobotModel(&robot_model->model(), "[check] of the parameters");
                                               });
        instance->Activate(options.period_s);
        for (int k = 0; k < options.updates; ++k) {
          avt_update_context_t context{sizeof(avt_update_context_t), 0, static_cast<uint64_t>(k),
                                       k * options.period_s, options.period_s};
          clock.Set(context.time_s);
          if (options.paced) std::this_thread::sleep_for(std::chrono::duration<double>(options.period_s));
          if (!instance->Update(context)) {
            instance->FinishStop();
            if (!instance->ended()) {
              f.Fail(instance->stop_reason());
              break;
            }
            // a stream's normal end is no failure, but the rest cannot be checked on it
            f.Ok("its stream ended normally after " + std::to_string(k + 1) + " updates (" + instance->stop_reason() +
                 "); not checked past that: give it a longer stream (a replay: loop = true)");
            ended = true;
            break;
          }
          times.push_back(instance->last_update_s());
          Poll(*instance, options.robot_q);
          if (instance->stop_pending()) {
            instance->FinishStop();
            f.Fail(instance->stop_reason());
            break;
          }
          bool late = false;
          for (size_t e = 1; e < kEntryCount; ++e) {
            const auto& t = instance->timing(static_cast<Entry>(e));
            if (t.in_a_row < PluginInstance::kOverrunsInARow) continue;
            f.Fail(std::string(EntryName(static_cast<Entry>(e))) + " over its period of " + Ms(options.period_s) + " " +
                   std::to_string(t.in_a_row) + " times in a row (the last " + Ms(t.last_s) + ")");
            late = true;
          }
          if (late) break;
          // the check holds a plugin to the wall clock's rule, whatever the clock: late three
          // updates in a row is a failure (a real cell would stop it)
          if (instance->overruns_in_a_row() >= PluginInstance::kOverrunsInARow) {
            char text[160];
            std::snprintf(text, sizeof text, "update over its period of %.3f ms %d times in a row (the last %.3f ms)",
                          options.period_s * 1e3, instance->overruns_in_a_row(), instance->last_update_s() * 1e3);
            f.Fail(text);
            break;
          }
        }
        // the kind's whole surface, once (the first cycle), each item reported
        if (f.passed && !ended && cycle == 0) {
          if (instance->robot()) CheckRobot(*instance, f);
          if (instance->controller()) CheckController(*instance, options.robot_q, f);
          if (instance->wrench()) CheckWrench(*instance, f);
          if (instance->depth()) CheckDepth(*instance, options.paced, f);
          if (instance->haptic()) CheckHaptic(*instance, f);
          if (instance->stop_pending()) {
            instance->FinishStop();
            f.Fail("it stopped during the checks: " + instance->stop_reason());
          }
        }
        for (size_t e = 0; e < kEntryCount; ++e) {
          const auto& t = instance->timing(static_cast<Entry>(e));
          auto& sum = timing[e];
          sum.calls += t.calls;
          sum.overruns += t.overruns;
          sum.total_s += t.total_s;
          sum.max_s = std::max(sum.max_s, t.max_s);
        }
        instance->Deactivate();
      } catch (const ConfigError& e) {
        f.Fail(e.reason());
      }
    }
    if (f.passed && !times.empty()) {
      std::sort(times.begin(), times.end());
      ok(f.id + " (" + desc->kind + "): " + std::to_string(options.cycles) + " life cycles, update median " +
         Ms(times[times.size() / 2]) + ", max " + Ms(times.back()) + " against a period of " + Ms(options.period_s));
      for (size_t e = 1; e < kEntryCount; ++e) {  // the other entry points the checks called
        const auto& t = timing[e];
        if (t.calls == 0) continue;
        ok(f.id + ": " + EntryName(static_cast<Entry>(e)) + " timed: " + std::to_string(t.calls) + " calls, mean " +
           Ms(t.total_s / static_cast<double>(t.calls)) + ", max " + Ms(t.max_s) +
           (t.overruns ? ", " + std::to_string(t.overruns) + " over the period" : ""));
      }
    }
    all_passed = all_passed && f.passed;
  }
  for (const auto& m : messages) report.lines.push_back("note: " + m);

  library.reset();
  try {
    PluginLibrary::Open(file);
    ok("unloads and loads again");
  } catch (const ConfigError& e) {
    bad("loading a second time: " + e.reason());
    all_passed = false;
  }
  report.passed = all_passed;
  return report;
}

}  // namespace avt::plugin_host
