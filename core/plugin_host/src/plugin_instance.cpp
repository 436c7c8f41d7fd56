#include "avt/plugin_host/plugin_instance.h"

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <ctime>
#include <cstdio>
#include <cstring>

namespace avt::plugin_host {

namespace {

// A plugin's init or activate that does not return blocks the host for good: no call into a
// plugin can be interrupted. This watch, started around each such call, names the plugin and ends
// the process when the call has not returned within the limit (AVT_PLUGIN_TIMEOUT_S, default
// 10 s): a clear failure instead of a silent hang. Nothing has run yet at that point (no robot
// moved; the log holds its header).
class LifecycleWatch {
 public:
  LifecycleWatch(const char* call, const std::string& plugin, const std::string& file) {
    const char* env = std::getenv("AVT_PLUGIN_TIMEOUT_S");
    const double limit = env && std::strtod(env, nullptr) > 0.0 ? std::strtod(env, nullptr) : 10.0;
    std::snprintf(message_, sizeof message_,
                  "[avteleop] %s: %s did not return within %.1f s (the plugin hangs): stopping [%s]\n", plugin.c_str(),
                  call, limit, file.c_str());
    thread_ = std::thread([this, limit] {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!done_cv_.wait_for(lock, std::chrono::duration<double>(limit), [this] { return done_; })) {
        std::fputs(message_, stderr);
        std::fflush(stderr);
        std::_Exit(1);
      }
    });
  }
  ~LifecycleWatch() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_one();
    thread_.join();
  }

 private:
  char message_[512];
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

std::string PluginInstance::Describe() const {
  return "instance '" + name_ + "' (" + desc_->id + ")";
}

std::unique_ptr<PluginInstance> PluginInstance::Create(std::shared_ptr<PluginLibrary> library,
                                                       const std::string& plugin_id, const std::string& name,
                                                       config::OpaqueTable params, const HostClock* clock,
                                                       LogSink sink,
                                                       const std::function<void(InstanceHost&)>& prepare_host) {
  const std::string file = library->file().string();
  const avt_plugin_descriptor_t* desc = library->Find(plugin_id);
  if (!desc) throw ConfigError(file, name, "the file has no plugin '" + plugin_id + "'");

  std::unique_ptr<PluginInstance> self(new PluginInstance());
  self->library_ = std::move(library);
  self->desc_ = desc;
  self->name_ = name;
  self->kind_ = desc->kind;
  self->clock_ = clock;
  self->stop_reason_.reserve(256);  // a stop later needs no allocation for its reason
  self->host_ = std::make_unique<InstanceHost>(name + " (" + plugin_id + ")", std::move(params), clock,
                                               std::move(sink));
  auto fail = [&](const std::string& reason) { return ConfigError(file, name, plugin_id + ": " + reason); };
  if (prepare_host) prepare_host(*self->host_);

  const auto* factory = self->library_->factory();
  self->plugin_ = factory->create_plugin(factory, self->host_->host(), plugin_id.c_str());
  if (!self->plugin_) throw fail("create_plugin returned null");
  const avt_plugin_t* p = self->plugin_;
  if (!p->init || !p->destroy || !p->activate || !p->deactivate || !p->update || !p->get_extension) {
    const char* missing = !p->init ? "init" : !p->destroy ? "destroy" : !p->activate ? "activate"
                          : !p->deactivate ? "deactivate" : !p->update ? "update" : "get_extension";
    // without destroy there is no safe way to free it: leak it rather than call null
    if (!p->destroy) self->plugin_ = nullptr;
    throw fail(std::string("the plugin table has a null function: ") + missing);
  }
  if (p->desc != desc) throw fail("the instance's descriptor is not the one the factory listed");
  bool initialized = false;
  {
    LifecycleWatch watch("init", name + " (" + plugin_id + ")", file);
    initialized = p->init(p);
  }
  if (!initialized) {
    self->host_->DrainLog();
    self->host_->CheckParams(plugin_id, /*rejections_only=*/true);
    throw fail("init failed (see the plugin's messages above)");
  }
  self->host_->DrainLog();
  self->host_->CheckParams(plugin_id);

  const char* required = RequiredExtension(self->kind_);
  const void* table = p->get_extension(p, required);
  if (!table) throw fail(std::string("a ") + self->kind_ + " plugin must provide the extension '" + required + "'");
  const std::string null_member = NullMemberOfExtension(required, table);
  if (!null_member.empty()) throw fail(std::string("extension '") + required + "' has a null function: " + null_member);
  if (self->kind_ == AVT_PLUGIN_KIND_ROBOT) {
    self->robot_ = static_cast<const avt_plugin_robot_t*>(table);
    const uint32_t joints = self->robot_->joint_count(p);
    if (joints == 0 || joints > AVT_MAX_JOINTS) {
      throw fail("reports " + std::to_string(joints) + " joints (1 to " + std::to_string(AVT_MAX_JOINTS) + " allowed)");
    }
  }
  if (self->kind_ == AVT_PLUGIN_KIND_CONTROLLER) self->controller_ = static_cast<const avt_plugin_controller_t*>(table);
  if (self->kind_ == AVT_PLUGIN_KIND_WRENCH) self->wrench_ = static_cast<const avt_plugin_wrench_t*>(table);
  if (self->kind_ == AVT_PLUGIN_KIND_HAPTIC) self->haptic_ = static_cast<const avt_plugin_haptic_t*>(table);
  if (self->kind_ == AVT_PLUGIN_KIND_DEPTH) self->depth_ = static_cast<const avt_plugin_depth_t*>(table);
  return self;
}

PluginInstance::~PluginInstance() {
  if (!plugin_) return;
  if (state_ == InstanceState::kActive) plugin_->deactivate(plugin_);
  plugin_->destroy(plugin_);
  if (host_) host_->DrainLog();
}

void PluginInstance::Activate(double period_s) {
  if (state_ == InstanceState::kActive) return;
  bool activated = false;
  {
    LifecycleWatch watch("activate", name_ + " (" + desc_->id + ")", library_->file().string());
    activated = plugin_->activate(plugin_, period_s);
  }
  if (!activated) {
    host_->DrainLog();
    throw ConfigError(library_->file().string(), name_, std::string(desc_->id) + ": activate failed");
  }
  host_->DrainLog();
  period_s_ = period_s;
  state_ = InstanceState::kActive;
  stop_pending_ = end_pending_ = false;
  timing_ = {};
}

void PluginInstance::Deactivate() {
  if (state_ != InstanceState::kActive) return;
  plugin_->deactivate(plugin_);
  host_->DrainLog();
  state_ = InstanceState::kInitialized;
}

const char* EntryName(Entry entry) {
  switch (entry) {
    case Entry::kUpdate: return "update";
    case Entry::kStep: return "step";
    case Entry::kReadState: return "read_state";
    case Entry::kWriteCommand: return "write_command";
    case Entry::kRead: return "read";
    case Entry::kWriteForce: return "write_force";
    case Entry::kAcquireFrame: return "acquire_frame";
    case Entry::kReleaseFrame: return "release_frame";
  }
  return "?";
}

const char* StatusName(avt_status_t status) {
  switch (status) {
    case AVT_OK: return "AVT_OK";
    case AVT_ENDED: return "AVT_ENDED";
    case AVT_ERROR_GENERIC: return "AVT_ERROR_GENERIC";
    case AVT_ERROR_NOT_READY: return "AVT_ERROR_NOT_READY";
    case AVT_ERROR_STALE: return "AVT_ERROR_STALE";
    case AVT_ERROR_NOT_FINITE: return "AVT_ERROR_NOT_FINITE";
    case AVT_ERROR_BAD_ARGUMENT: return "AVT_ERROR_BAD_ARGUMENT";
    case AVT_ERROR_DEVICE: return "AVT_ERROR_DEVICE";
    case AVT_ERROR_LIMIT: return "AVT_ERROR_LIMIT";
    default: return status < 0 ? "an undefined error" : "an undefined positive status";
  }
}

uint64_t PluginInstance::overruns() const {
  uint64_t n = 0;
  for (const auto& t : timing_) n += t.overruns;
  return n;
}

PluginInstance::CallStart PluginInstance::Begin() const {
  CallStart start;
  // simulated time, not paced: the budget is the call's CPU time; otherwise wall time
  start.cpu_clock = clock_ && clock_->simulated() && !clock_->paced();
  if (start.cpu_clock) {
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &start.cpu);
  } else {
    start.wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  return start;
}

void PluginInstance::End(Entry entry, const CallStart& start, avt_status_t status) {
  double elapsed = 0.0;
  if (start.cpu_clock) {
    timespec now{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    elapsed = static_cast<double>(now.tv_sec - start.cpu.tv_sec) +
              1e-9 * static_cast<double>(now.tv_nsec - start.cpu.tv_nsec);
  } else {
    const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::steady_clock::now().time_since_epoch()).count();
    elapsed = 1e-9 * static_cast<double>(now - start.wall_ns);
  }
  EntryTiming& t = timing_[static_cast<size_t>(entry)];
  ++t.calls;
  t.last_s = elapsed;
  t.total_s += elapsed;
  if (elapsed > t.max_s) t.max_s = elapsed;
  if (status == AVT_ERROR_NOT_READY) ++t.not_ready;
  // the host's time, for a stop's reason only (on the wall clock a clock read: not on every call)
  auto now_s = [this] { return clock_ ? clock_->now_s() : 0.0; };
  if (stop_pending_) return;  // the first reason stands
  if (status == AVT_ENDED) {
    std::snprintf(pending_reason_.data(), pending_reason_.size(), "%s reported the end of its stream (AVT_ENDED) at t = %.3f s",
                  EntryName(entry), now_s());
    stop_pending_ = end_pending_ = true;
    return;
  }
  // an error status stops the instance from update and step; reads and writes have their own
  // meaning (no data; a refused command) that the cell acts on
  if (status < 0 && status != AVT_ERROR_NOT_READY && (entry == Entry::kUpdate || entry == Entry::kStep)) {
    std::snprintf(pending_reason_.data(), pending_reason_.size(), "%s returned error %d (%s) at t = %.3f s",
                  EntryName(entry), static_cast<int>(status), StatusName(status), now_s());
    stop_pending_ = true;
    return;
  }
  const double budget = period_s_;
  if (budget > 0.0 && elapsed > budget) {
    ++t.overruns;
    ++t.in_a_row;
    if (!start.cpu_clock && (t.in_a_row >= kOverrunsInARow || elapsed > kOverrunFactor * budget)) {
      std::snprintf(pending_reason_.data(), pending_reason_.size(),
                    "%s took %.3f ms of wall time, over its period of %.3f ms (%d in a row; t = %.3f s)",
                    EntryName(entry), elapsed * 1e3, budget * 1e3, t.in_a_row, now_s());
      stop_pending_ = true;
    }
  } else {
    t.in_a_row = 0;
  }
}

bool PluginInstance::Update(const avt_update_context_t& context) {
  if (!running()) return false;
  const CallStart start = Begin();
  avt_status_t status;
  {
    RealTimeScope rt;
    status = plugin_->update(plugin_, &context);
  }
  End(Entry::kUpdate, start, status);
  return !stop_pending_;
}

// One timed real-time call of an extension's function.
#define AVT_TIMED_CALL(entry, call)  \
  const CallStart start = Begin();   \
  avt_status_t status;               \
  {                                  \
    RealTimeScope rt;                \
    status = (call);                 \
  }                                  \
  End(entry, start, status);         \
  return status

avt_status_t PluginInstance::Step(const avt_controller_input_t* input, avt_controller_output_t* output) {
  if (!running() || !controller_) return AVT_ERROR_NOT_READY;
  AVT_TIMED_CALL(Entry::kStep, controller_->step(plugin_, input, output));
}

avt_status_t PluginInstance::ReadRobotState(avt_joint_state_t* state) {
  if (!running() || !robot_) return AVT_ERROR_NOT_READY;
  AVT_TIMED_CALL(Entry::kReadState, robot_->read_state(plugin_, state));
}

avt_status_t PluginInstance::WriteCommand(const avt_joint_command_t* command) {
  if (!running() || !robot_) return AVT_ERROR_NOT_READY;
  AVT_TIMED_CALL(Entry::kWriteCommand, robot_->write_command(plugin_, command));
}

avt_status_t PluginInstance::ReadWrench(avt_wrench_sample_t* sample) {
  if (!running() || !wrench_) return AVT_ERROR_NOT_READY;
  AVT_TIMED_CALL(Entry::kRead, wrench_->read(plugin_, sample));
}

avt_status_t PluginInstance::ReadHapticState(avt_haptic_state_t* state) {
  if (!running() || !haptic_) return AVT_ERROR_NOT_READY;
  AVT_TIMED_CALL(Entry::kReadState, haptic_->read_state(plugin_, state));
}

avt_status_t PluginInstance::WriteForce(const double force[3]) {
  if (!running() || !haptic_) return AVT_ERROR_NOT_READY;
  AVT_TIMED_CALL(Entry::kWriteForce, haptic_->write_force(plugin_, force));
}

avt_status_t PluginInstance::AcquireFrame(avt_depth_frame_t* frame) {
  if (!running() || !depth_) return AVT_ERROR_NOT_READY;
  AVT_TIMED_CALL(Entry::kAcquireFrame, depth_->acquire_frame(plugin_, frame));
}

#undef AVT_TIMED_CALL

void PluginInstance::ReleaseFrame(const avt_depth_frame_t* frame) {
  // a frame acquired is released even when the instance is to stop: the plugin owns its buffers
  if (state_ != InstanceState::kActive || !depth_ || !depth_->release_frame) return;
  const CallStart start = Begin();
  {
    RealTimeScope rt;
    depth_->release_frame(plugin_, frame);
  }
  End(Entry::kReleaseFrame, start, AVT_OK);
}

void PluginInstance::FinishStop() {
  if (!stop_pending_) return;
  if (!end_pending_) return Stop(pending_reason_.data());
  // a normal end: deactivated, said as information, not a fault
  stop_pending_ = end_pending_ = false;
  if (state_ == InstanceState::kActive) plugin_->deactivate(plugin_);
  host_->DrainLog();
  state_ = InstanceState::kEnded;
  stop_reason_.assign(pending_reason_.data());
  char text[512];
  std::snprintf(text, sizeof text, "ended: %s", stop_reason_.c_str());
  host_->LogText(AVT_LOG_INFO, text);
}

void PluginInstance::Stop(std::string_view reason) {
  stop_pending_ = end_pending_ = false;
  if (state_ == InstanceState::kActive) plugin_->deactivate(plugin_);
  host_->DrainLog();
  state_ = InstanceState::kStopped;
  stop_reason_.assign(reason.substr(0, 255));
  char text[512];
  std::snprintf(text, sizeof text, "stopped: %s [%s]", stop_reason_.c_str(), library_->file().c_str());
  host_->LogText(AVT_LOG_ERROR, text);
}

}  // namespace avt::plugin_host
