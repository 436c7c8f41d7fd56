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
  stop_pending_ = false;
}

void PluginInstance::Deactivate() {
  if (state_ != InstanceState::kActive) return;
  plugin_->deactivate(plugin_);
  host_->DrainLog();
  state_ = InstanceState::kInitialized;
}

bool PluginInstance::Update(const avt_update_context_t& context) {
  if (!running()) return false;
  const bool simulated = clock_ && clock_->simulated();
  timespec cpu0{}, cpu1{};
  if (simulated) clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu0);
  const auto t0 = std::chrono::steady_clock::now();
  avt_status_t status;
  {
    RealTimeScope rt;
    status = plugin_->update(plugin_, &context);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double elapsed = wall;
  if (simulated) {
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu1);
    elapsed = static_cast<double>(cpu1.tv_sec - cpu0.tv_sec) + 1e-9 * static_cast<double>(cpu1.tv_nsec - cpu0.tv_nsec);
  }
  last_update_s_ = wall;
  if (wall > max_update_s_) max_update_s_ = wall;
  if (status < 0) {
    std::snprintf(pending_reason_.data(), pending_reason_.size(), "update returned error %d at t = %.3f s",
                  static_cast<int>(status), context.time_s);
    stop_pending_ = true;
  } else if (elapsed > context.period_s) {
    ++overruns_;
    ++overruns_in_a_row_;
    // In simulated time a late update changes nothing the cell computes: counted and reported,
    // never acted on (acting on it made a run's outcome depend on the machine's load). On the
    // wall clock (paced runs included) a late plugin is late for real and is stopped.
    const bool wall_clock = !simulated || clock_->paced();
    if (wall_clock && (overruns_in_a_row_ >= kOverrunsInARow || elapsed > kOverrunFactor * context.period_s)) {
      std::snprintf(pending_reason_.data(), pending_reason_.size(),
                    "update took %.3f ms, over its period of %.3f ms (%d in a row; t = %.3f s)", elapsed * 1e3,
                    context.period_s * 1e3, overruns_in_a_row_, context.time_s);
      stop_pending_ = true;
    }
  } else {
    overruns_in_a_row_ = 0;
  }
  return !stop_pending_;
}

void PluginInstance::FinishStop() {
  if (!stop_pending_) return;
  Stop(pending_reason_.data());
}

void PluginInstance::Stop(std::string_view reason) {
  stop_pending_ = false;
  if (state_ == InstanceState::kActive) plugin_->deactivate(plugin_);
  host_->DrainLog();
  state_ = InstanceState::kStopped;
  stop_reason_.assign(reason.substr(0, 255));
  char text[512];
  std::snprintf(text, sizeof text, "stopped: %s [%s]", stop_reason_.c_str(), library_->file().c_str());
  host_->LogText(AVT_LOG_ERROR, text);
}

}  // namespace avt::plugin_host
