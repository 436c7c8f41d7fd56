#include "avt/plugin_host/instance_host.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "avt/base/error.h"
#include "avt/base/version.h"

namespace avt::plugin_host {

namespace {

thread_local int t_rt_depth = 0;

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}


}  // namespace

void StderrLogSink(avt_log_severity_t severity, const std::string& source, const std::string& message) {
  static const char* kNames[] = {"debug", "info", "warning", "error"};
  FILE* out = severity >= AVT_LOG_WARNING ? stderr : stdout;
  std::fprintf(out, "[avteleop] %s: %s%s%s\n", source.c_str(),
               severity >= AVT_LOG_WARNING ? kNames[severity] : "", severity >= AVT_LOG_WARNING ? ": " : "",
               message.c_str());
}

HostClock::HostClock() : wall_start_s_(WallSeconds()) {}

double HostClock::now_s() const {
  return simulated_ ? simulated_time_s_.load(std::memory_order_relaxed) : WallSeconds() - wall_start_s_;
}

RealTimeScope::RealTimeScope() { ++t_rt_depth; }
RealTimeScope::~RealTimeScope() { --t_rt_depth; }
bool RealTimeScope::active() { return t_rt_depth > 0; }

InstanceHost::InstanceHost(std::string source, config::OpaqueTable params, const HostClock* clock,
                           LogSink sink)
    : source_(std::move(source)),
      params_(std::move(params)),
      clock_(clock),
      sink_(std::move(sink)),
      main_thread_(std::this_thread::get_id()) {
  if (!params_.table) params_.table = std::make_shared<const toml::table>();
  host_.abi_version = AVT_ABI_VERSION_INIT;
  host_.host_data = this;
  host_.name = "avteleop";
  host_.vendor = "avteleop";
  host_.version = AVT_VERSION_STRING;
  host_.get_extension = &InstanceHost::GetExtension;
}

InstanceHost* InstanceHost::Self(const avt_host_t* host) {
  return static_cast<InstanceHost*>(host->host_data);
}

const void* InstanceHost::GetExtension(const avt_host_t* host, const char* id) {
  static const avt_host_log_t log = {&InstanceHost::LogCallback};
  static const avt_host_clock_t clock = {&InstanceHost::NowCallback, &InstanceHost::IsSimulatedCallback};
  static const avt_host_params_t params = {&InstanceHost::GetNumber, &InstanceHost::GetInteger,
                                           &InstanceHost::GetBool,   &InstanceHost::GetString,
                                           &InstanceHost::GetNumbers, &InstanceHost::GetPath,
                                           &InstanceHost::Reject};
  static const avt_host_thread_check_t thread_check = {&InstanceHost::IsMainThread,
                                                       &InstanceHost::IsRtThread};
  if (!host || !id) return nullptr;
  if (std::strcmp(id, AVT_EXT_LOG) == 0) return &log;
  if (std::strcmp(id, AVT_EXT_CLOCK) == 0) return &clock;
  if (std::strcmp(id, AVT_EXT_PARAMS) == 0) return &params;
  if (std::strcmp(id, AVT_EXT_THREAD_CHECK) == 0) return &thread_check;
  static const avt_host_cell_state_t cell_state = {&InstanceHost::RobotStateCallback,
                                                   &InstanceHost::WorkpieceCallback};
  if (std::strcmp(id, AVT_EXT_CELL_STATE) == 0) return &cell_state;
  static const avt_host_sim_operator_t sim_operator = {&InstanceHost::SimHandCallback};
  if (std::strcmp(id, AVT_EXT_SIM_OPERATOR) == 0) return &sim_operator;
  static const avt_host_sim_scene_t sim_scene = {&InstanceHost::SimWorkpieceCallback,
                                                 &InstanceHost::SimObjectCountCallback,
                                                 &InstanceHost::SimObjectCallback};
  if (std::strcmp(id, AVT_EXT_SIM_SCENE) == 0) return Self(host)->sim_scene_ ? &sim_scene : nullptr;
  static const avt_host_robot_model_t robot_model = {&InstanceHost::RobotModelCallback,
                                                     &InstanceHost::DeclareChainCallback};
  if (std::strcmp(id, AVT_EXT_ROBOT_MODEL) == 0) return Self(host)->robot_model_ ? &robot_model : nullptr;
  return nullptr;
}

avt_status_t InstanceHost::RobotModelCallback(const avt_host_t* host, avt_robot_model_t* model) {
  const InstanceHost* self = Self(host);
  if (!model || model->struct_size < offsetof(avt_robot_model_t, joint_names)) return AVT_ERROR_BAD_ARGUMENT;
  if (!self->robot_model_) return AVT_ERROR_NOT_READY;
  // the reader's struct_size is its capacity: a smaller (older) struct gets the fields that fit
  const uint32_t capacity = model->struct_size;
  std::memcpy(model, self->robot_model_, std::min<size_t>(capacity, sizeof *model));
  model->struct_size = static_cast<uint32_t>(std::min<size_t>(capacity, sizeof *model));
  return AVT_OK;
}

namespace {

// "base_link -> polisher_tcp, 6 joints (joint_a1 [-2.967, 2.967], ...) from kr6r900sixx.urdf"
std::string DescribeChain(const avt_robot_model_t& m) {
  std::string text = std::string(m.base_link ? m.base_link : "?") + " -> " + (m.tip_link ? m.tip_link : "?") + ", " +
                     std::to_string(m.joint_count) + " joints (";
  for (uint32_t i = 0; i < m.joint_count && i < AVT_MAX_JOINTS; ++i) {
    char limits[64];
    std::snprintf(limits, sizeof limits, " [%.3f, %.3f]", m.lower[i], m.upper[i]);
    text += (i ? ", " : "") + std::string(m.joint_names[i] ? m.joint_names[i] : "?") + limits;
  }
  return text + ") from " + (m.urdf ? std::filesystem::path(m.urdf).filename().string() : std::string("?"));
}

bool SameText(const char* a, const char* b) { return a && b && std::strcmp(a, b) == 0; }

bool SameLimit(double a, double b) { return a == b || std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(a)); }

}  // namespace

bool InstanceHost::DeclareChainCallback(const avt_host_t* host, const avt_robot_model_t* chain) {
  InstanceHost* self = Self(host);
  if (!self->robot_model_ || !chain) return true;  // nothing to compare with
  const avt_robot_model_t& cell = *self->robot_model_;
  bool same = chain->joint_count == cell.joint_count && SameText(chain->base_link, cell.base_link) &&
              SameText(chain->tip_link, cell.tip_link);
  for (uint32_t i = 0; same && i < cell.joint_count; ++i) {
    same = SameText(chain->joint_names[i], cell.joint_names[i]) && SameLimit(chain->lower[i], cell.lower[i]) &&
           SameLimit(chain->upper[i], cell.upper[i]);
  }
  if (same) return true;
  if (self->rejected_key_.empty()) {
    // the parameter that named the other chain: its URDF, else its tool or base link
    self->rejected_key_ = "urdf";
    for (const char* key : {"urdf", "tip_link", "base_link"}) {
      if (self->params_.table->contains(key)) {
        self->rejected_key_ = key;
        break;
      }
    }
    self->rejected_reason_ = "names the chain " + DescribeChain(*chain) + ", but the cell's robot (" +
                             self->robot_model_named_in_ + ") is " + DescribeChain(cell) +
                             ": name the robot once, in [robot] (leave urdf, base_link and tip_link out of the "
                             "plugin's parameters: it gets the cell's robot from the host)";
  }
  return false;
}

avt_status_t InstanceHost::SimWorkpieceCallback(const avt_host_t* host, avt_pose_t* X_BW) {
  InstanceHost* self = Self(host);
  if (!X_BW) return AVT_ERROR_BAD_ARGUMENT;
  if (!self->sim_scene_ || !self->sim_scene_->WorkpiecePose(X_BW)) return AVT_ERROR_NOT_READY;
  return AVT_OK;
}

uint32_t InstanceHost::SimObjectCountCallback(const avt_host_t* host) {
  InstanceHost* self = Self(host);
  return self->sim_scene_ ? self->sim_scene_->ObjectCount() : 0u;
}

avt_status_t InstanceHost::SimObjectCallback(const avt_host_t* host, uint32_t index, avt_sim_object_t* object) {
  InstanceHost* self = Self(host);
  if (!object || object->struct_size < sizeof(avt_sim_object_t) || !self->sim_scene_ ||
      index >= self->sim_scene_->ObjectCount()) {
    return AVT_ERROR_BAD_ARGUMENT;
  }
  return self->sim_scene_->Object(index, object) ? AVT_OK : AVT_ERROR_BAD_ARGUMENT;
}

avt_status_t InstanceHost::SimHandCallback(const avt_host_t* host, avt_sim_hand_t* hand) {
  InstanceHost* self = Self(host);
  if (!hand || hand->struct_size < sizeof(avt_sim_hand_t)) return AVT_ERROR_BAD_ARGUMENT;
  if (!self->sim_hand_fn_) return AVT_ERROR_NOT_READY;
  return self->sim_hand_fn_(self->sim_hand_user_, hand);
}

void InstanceHost::Log(avt_log_severity_t severity, const std::string& message) const {
  if (sink_) sink_(severity, source_, message);
}

void InstanceHost::LogText(avt_log_severity_t severity, const char* message) const {
  if (rt_log_) {
    rt_log_(rt_log_user_, severity, source_.c_str(), nullptr, message);
  } else {
    Log(severity, message);
  }
}

void InstanceHost::LogCallback(const avt_host_t* host, avt_log_severity_t severity, const char* message) {
  InstanceHost* self = Self(host);
  if (severity < AVT_LOG_DEBUG || severity > AVT_LOG_ERROR) severity = AVT_LOG_ERROR;
  if (!message) message = "(null message)";
  if (!RealTimeScope::active() && std::this_thread::get_id() == self->main_thread_) {
    // on the owning thread: through the real-time hook when there is one (a plugin stopped
    // mid-run logs from its deactivate on the loop's thread: no allocation), else the sink
    self->LogText(severity, message);
    return;
  }
  // real-time: copy into the ring without allocating; drop when full
  const size_t head = self->rt_head_.load(std::memory_order_relaxed);
  const size_t tail = self->rt_tail_.load(std::memory_order_acquire);
  if (head - tail >= kRtQueue) {
    self->rt_dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  RtMessage& slot = self->rt_queue_[head % kRtQueue];
  slot.severity = severity;
  std::strncpy(slot.text.data(), message, slot.text.size() - 1);
  slot.text.back() = '\0';
  self->rt_head_.store(head + 1, std::memory_order_release);
}

void InstanceHost::DrainLog() {
  size_t tail = rt_tail_.load(std::memory_order_relaxed);
  const size_t head = rt_head_.load(std::memory_order_acquire);
  for (; tail != head; ++tail) {
    const RtMessage& m = rt_queue_[tail % kRtQueue];
    if (rt_log_) {
      rt_log_(rt_log_user_, m.severity, source_.c_str(), nullptr, m.text.data());
    } else {
      Log(m.severity, m.text.data());
    }
  }
  rt_tail_.store(tail, std::memory_order_release);
  if (const size_t dropped = rt_dropped_.exchange(0)) {
    char text[96];
    std::snprintf(text, sizeof text, "%zu real-time log messages dropped (queue full)", dropped);
    if (rt_log_) {
      rt_log_(rt_log_user_, AVT_LOG_WARNING, source_.c_str(), nullptr, text);
    } else {
      Log(AVT_LOG_WARNING, text);
    }
  }
}

double InstanceHost::NowCallback(const avt_host_t* host) { return Self(host)->clock_->now_s(); }
bool InstanceHost::IsSimulatedCallback(const avt_host_t* host) {
  const HostClock* clock = Self(host)->clock_;
  return clock->simulated() && !clock->paced();
}


const toml::node* InstanceHost::Param(const char* key) {
  if (!key) return nullptr;
  const toml::node* node = params_.table->get(key);
  if (node) read_params_.insert(key);
  return node;
}

namespace {

// What a parameter is, for the error that says it is not what the plugin asked for.
std::string Describe(const toml::node& node) {
  if (node.is_string()) return "a string (\"" + std::string(*node.value<std::string_view>()) + "\")";
  if (node.is_floating_point()) {
    const double v = *node.value<double>();
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return "the floating-point number " + std::to_string(v);
  }
  if (node.is_integer()) return "the integer " + std::to_string(*node.value<int64_t>());
  if (node.is_boolean()) return *node.value<bool>() ? "the boolean true" : "the boolean false";
  if (node.is_array()) return "an array";
  if (node.is_table()) return "a table";
  return "a date or time";
}

// A string parameter into the plugin's buffer, NUL-terminated, truncated to fit; its full length.
int64_t CopyOut(std::string_view text, char* buffer, size_t capacity) {
  if (buffer && capacity > 0) {
    const size_t n = std::min(capacity - 1, text.size());
    std::memcpy(buffer, text.data(), n);
    buffer[n] = '\0';
  }
  return static_cast<int64_t>(text.size());
}

}  // namespace

// A parameter the config gives with a type other than the one the plugin reads it as: an error
// of the configuration (the first one is reported, as a rejection is), not the plugin's default —
// the ABI's getters answer false / -1 for "absent" and "wrong type" alike, the host tells them apart.
void InstanceHost::WrongType(const char* key, const std::string& expected, const std::string& found) {
  if (!rejected_key_.empty() || !key) return;
  rejected_key_ = key;
  rejected_reason_ = "expected " + expected + ", found " + found + " (a parameter of the wrong type is an error, not its default)";
}

bool InstanceHost::GetNumber(const avt_host_t* host, const char* key, double* value) {
  InstanceHost* self = Self(host);
  const toml::node* node = self->Param(key);
  if (!node) return false;
  double v = 0.0;  // non-finite and inexact numbers are not usable parameters
  if (!config::ExactNumber(*node, &v) || !std::isfinite(v)) {
    self->WrongType(key, "a finite number", node->is_integer() ? Describe(*node) + ", not exactly a double" : Describe(*node));
    return false;
  }
  if (!value) return false;
  *value = v;
  return true;
}

bool InstanceHost::GetInteger(const avt_host_t* host, const char* key, int64_t* value) {
  InstanceHost* self = Self(host);
  const toml::node* node = self->Param(key);
  if (!node) return false;
  if (!node->is_integer()) {
    self->WrongType(key, "an integer", Describe(*node));
    return false;
  }
  if (!value) return false;
  *value = *node->value<int64_t>();
  return true;
}

bool InstanceHost::GetBool(const avt_host_t* host, const char* key, bool* value) {
  InstanceHost* self = Self(host);
  const toml::node* node = self->Param(key);
  if (!node) return false;
  if (!node->is_boolean()) {
    self->WrongType(key, "a boolean (true or false)", Describe(*node));
    return false;
  }
  if (!value) return false;
  *value = *node->value<bool>();
  return true;
}

int64_t InstanceHost::GetString(const avt_host_t* host, const char* key, char* buffer, size_t capacity) {
  InstanceHost* self = Self(host);
  const toml::node* node = self->Param(key);
  if (!node) return -1;
  if (!node->is_string()) {
    self->WrongType(key, "a string", Describe(*node));
    return -1;
  }
  const std::string_view text = *node->value<std::string_view>();
  return CopyOut(text, buffer, capacity);
}

int64_t InstanceHost::GetPath(const avt_host_t* host, const char* key, char* buffer, size_t capacity) {
  InstanceHost* self = Self(host);
  const toml::node* node = self->Param(key);
  if (!node) return -1;
  if (!node->is_string()) {
    self->WrongType(key, "a path (a string)", Describe(*node));
    return -1;
  }
  std::filesystem::path path(std::string(*node->value<std::string_view>()));
  if (path.is_relative() && !self->params_.file.empty()) {
    path = std::filesystem::path(self->params_.file).parent_path() / path;
  }
  const std::string text = path.lexically_normal().string();
  return CopyOut(text, buffer, capacity);
}

int64_t InstanceHost::GetNumbers(const avt_host_t* host, const char* key, double* values, size_t capacity) {
  InstanceHost* self = Self(host);
  const toml::node* node = self->Param(key);
  if (!node) return -1;
  const toml::array* array = node->as_array();
  if (!array) {
    self->WrongType(key, "an array of finite numbers", Describe(*node));
    return -1;
  }
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    double v = 0.0;
    if (!config::ExactNumber(element, &v) || !std::isfinite(v)) {
      self->WrongType(key, "an array of finite numbers", "an array whose element " + std::to_string(i) + " is " + Describe(element));
      return -1;
    }
    if (values && i < capacity) values[i] = v;
  }
  return static_cast<int64_t>(array->size());
}

void InstanceHost::Reject(const avt_host_t* host, const char* key, const char* reason) {
  InstanceHost* self = Self(host);
  if (!self->rejected_key_.empty()) return;  // the first one is reported
  self->rejected_key_ = key ? key : "";
  self->rejected_reason_ = reason ? reason : "rejected by the plugin";
  if (key) self->read_params_.insert(key);
}

void InstanceHost::CheckParams(const std::string& plugin_id, bool rejections_only) const {
  auto line_of = [&](const std::string& key) {
    const auto it = params_.lines.find(key);
    return it == params_.lines.end() ? 0 : it->second;
  };
  const std::string prefix = params_.path.empty() ? "" : params_.path + ".";
  if (!rejected_key_.empty()) {
    throw ConfigError(params_.file, prefix + rejected_key_, rejected_reason_, line_of(rejected_key_));
  }
  if (rejections_only) return;
  for (const auto& [key, node] : *params_.table) {
    const std::string name(key.str());
    if (!read_params_.count(name)) {
      throw ConfigError(params_.file, prefix + name,
                        "unknown parameter (plugin '" + plugin_id + "' did not read it)", line_of(name));
    }
  }
}

bool InstanceHost::IsMainThread(const avt_host_t* host) {
  return !RealTimeScope::active() && std::this_thread::get_id() == Self(host)->main_thread_;
}
bool InstanceHost::IsRtThread(const avt_host_t*) { return RealTimeScope::active(); }

int64_t InstanceHost::WorkpieceCallback(const avt_host_t* host, avt_pose_t* X_BW, char* mesh_path, size_t capacity) {
  const InstanceHost* self = Self(host);
  if (self->workpiece_mesh_.empty()) return -1;
  if (X_BW) *X_BW = self->workpiece_pose_;
  if (mesh_path && capacity > 0) {
    const size_t n = std::min(capacity - 1, self->workpiece_mesh_.size());
    std::memcpy(mesh_path, self->workpiece_mesh_.data(), n);
    mesh_path[n] = '\0';
  }
  return static_cast<int64_t>(self->workpiece_mesh_.size());
}

avt_status_t InstanceHost::RobotStateCallback(const avt_host_t* host, avt_joint_state_t* state) {
  const InstanceHost* self = Self(host);
  if (!state) return AVT_ERROR_BAD_ARGUMENT;
  if (!self->cell_robot_state_ || !self->cell_robot_state_valid_ || !*self->cell_robot_state_valid_) {
    return AVT_ERROR_NOT_READY;
  }
  *state = *self->cell_robot_state_;
  return AVT_OK;
}

}  // namespace avt::plugin_host
