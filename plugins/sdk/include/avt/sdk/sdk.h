// avteleop plugin SDK: a thin C++17 layer over the C ABI (avt/abi.h). Header only.
//
// Derive from one of the kind helpers (RobotPlugin, ControllerPlugin, WrenchPlugin), override
// what your device does, and list your plugins with AVT_SDK_DEFINE_ENTRY in one source file.
// The helpers turn the C callbacks into virtual calls and catch every exception at the ABI
// boundary: an exception in Init or Activate refuses the call, one on the real-time path returns
// AVT_ERROR_GENERIC, and both are logged. See docs/PLUGINS.md for a worked example.
#ifndef AVT_SDK_SDK_H
#define AVT_SDK_SDK_H

#include <cstring>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "avt/abi.h"

namespace avt::sdk {

// The host's services for one instance. Queried once; every accessor tolerates a host that lacks
// an extension (an older host): logging is dropped, parameters fall back to their defaults.
class Host {
 public:
  explicit Host(const avt_host_t* host) : host_(host) {
    if (host_ && host_->get_extension) {
      log_ = static_cast<const avt_host_log_t*>(host_->get_extension(host_, AVT_EXT_LOG));
      clock_ = static_cast<const avt_host_clock_t*>(host_->get_extension(host_, AVT_EXT_CLOCK));
      params_ = static_cast<const avt_host_params_t*>(host_->get_extension(host_, AVT_EXT_PARAMS));
      robot_model_ = static_cast<const avt_host_robot_model_t*>(host_->get_extension(host_, AVT_EXT_ROBOT_MODEL));
    }
  }

  const avt_host_t* raw() const { return host_; }

  // Real-time safe: no allocation here; the host queues the text.
  void Log(avt_log_severity_t severity, const char* message) const {
    if (log_) log_->log(host_, severity, message);
  }
  void Log(avt_log_severity_t severity, const std::string& message) const { Log(severity, message.c_str()); }

  // s; 0 when the host has no clock extension.
  double Now() const { return clock_ ? clock_->now_s(host_) : 0.0; }
  // Whether the host's time is simulated (a headless run: results must not depend on the wall
  // clock). True when the host has no clock extension: the reproducible choice.
  bool Simulated() const { return clock_ ? clock_->is_simulated(host_) : true; }

  // Parameters from the instance's table in the cell config. [main-thread: Init]
  double Number(const char* key, double fallback) const {
    double value = fallback;
    return params_ && params_->get_number(host_, key, &value) ? value : fallback;
  }
  int64_t Integer(const char* key, int64_t fallback) const {
    int64_t value = fallback;
    return params_ && params_->get_integer(host_, key, &value) ? value : fallback;
  }
  bool Bool(const char* key, bool fallback) const {
    bool value = fallback;
    return params_ && params_->get_bool(host_, key, &value) ? value : fallback;
  }
  std::string String(const char* key, const std::string& fallback) const {
    if (!params_) return fallback;
    const int64_t n = params_->get_string(host_, key, nullptr, 0);
    if (n < 0) return fallback;
    std::string value(static_cast<size_t>(n) + 1, '\0');
    params_->get_string(host_, key, value.data(), value.size());
    value.resize(static_cast<size_t>(n));
    return value;
  }
  // A file path; relative paths are resolved against the folder of the cell config.
  std::string Path(const char* key, const std::string& fallback) const {
    if (!params_) return fallback;
    const int64_t n = params_->get_path(host_, key, nullptr, 0);
    if (n < 0) return fallback;
    std::string value(static_cast<size_t>(n) + 1, '\0');
    params_->get_path(host_, key, value.data(), value.size());
    value.resize(static_cast<size_t>(n));
    return value;
  }
  std::vector<double> Numbers(const char* key, const std::vector<double>& fallback) const {
    if (!params_) return fallback;
    const int64_t n = params_->get_numbers(host_, key, nullptr, 0);
    if (n < 0) return fallback;
    std::vector<double> values(static_cast<size_t>(n));
    params_->get_numbers(host_, key, values.data(), values.size());
    return values;
  }
  // The cell's robot (avt.robot-model/1, ABI 1.3): its URDF, chain, joint names, limits and
  // home, named once in the cell's [robot]. False when the host offers none (an older host, a
  // bare `plugins check`): then the plugin needs robot parameters of its own. [main-thread: Init]
  bool RobotModel(avt_robot_model_t* model) const {
    *model = {};
    model->struct_size = sizeof *model;
    return robot_model_ && robot_model_->get(host_, model) == AVT_OK;
  }
  // A plugin that loaded a chain from a URDF of its own parameters declares it: false when it is
  // not the cell's robot (the host's error then names both chains; return false from Init).
  // True when the host has no robot model to compare with. [main-thread: Init]
  bool DeclareChain(const avt_robot_model_t& chain) const {
    return !robot_model_ || robot_model_->declare_chain(host_, &chain);
  }

  // Refuses a parameter; the host reports it with the file, line and key. Return false from Init
  // after calling it.
  void Reject(const char* key, const char* reason) const {
    if (params_) params_->reject(host_, key, reason);
    Log(AVT_LOG_ERROR, std::string("parameter '") + key + "': " + reason);
  }

 private:
  const avt_host_t* host_;
  const avt_host_log_t* log_ = nullptr;
  const avt_host_clock_t* clock_ = nullptr;
  const avt_host_params_t* params_ = nullptr;
  const avt_host_robot_model_t* robot_model_ = nullptr;
};

// The base of every plugin instance.
class Plugin {
 public:
  Plugin(const avt_host_t* host, const avt_plugin_descriptor_t* descriptor) : host_(host) {
    plugin_.desc = descriptor;
    plugin_.plugin_data = this;
    plugin_.init = &Plugin::InitCallback;
    plugin_.destroy = &Plugin::DestroyCallback;
    plugin_.activate = &Plugin::ActivateCallback;
    plugin_.deactivate = &Plugin::DeactivateCallback;
    plugin_.update = &Plugin::UpdateCallback;
    plugin_.get_extension = &Plugin::GetExtensionCallback;
  }
  virtual ~Plugin() = default;
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;

  virtual bool Init() { return true; }                                      // [main-thread]
  virtual bool Activate(double /*period_s*/) { return true; }              // [main-thread & !active]
  virtual void Deactivate() {}                                              // [main-thread & active]
  virtual avt_status_t Update(const avt_update_context_t&) { return AVT_OK; }  // [rt-thread]
  virtual const void* GetExtension(std::string_view /*id*/) { return nullptr; }  // [thread-safe]

  const avt_plugin_t* c_plugin() const { return &plugin_; }
  const Host& host() const { return host_; }

  template <typename T>
  static T* Self(const avt_plugin_t* plugin) {
    return static_cast<T*>(static_cast<Plugin*>(plugin->plugin_data));
  }

 private:
  static bool InitCallback(const avt_plugin_t* p) {
    try {
      return Self<Plugin>(p)->Init();
    } catch (const std::exception& e) {
      Self<Plugin>(p)->host_.Log(AVT_LOG_ERROR, std::string("init: ") + e.what());
    } catch (...) {
      Self<Plugin>(p)->host_.Log(AVT_LOG_ERROR, "init: unknown exception");
    }
    return false;
  }
  static void DestroyCallback(const avt_plugin_t* p) { delete Self<Plugin>(p); }
  static bool ActivateCallback(const avt_plugin_t* p, double period_s) {
    try {
      return Self<Plugin>(p)->Activate(period_s);
    } catch (const std::exception& e) {
      Self<Plugin>(p)->host_.Log(AVT_LOG_ERROR, std::string("activate: ") + e.what());
    } catch (...) {
      Self<Plugin>(p)->host_.Log(AVT_LOG_ERROR, "activate: unknown exception");
    }
    return false;
  }
  static void DeactivateCallback(const avt_plugin_t* p) {
    try {
      Self<Plugin>(p)->Deactivate();
    } catch (...) {
      Self<Plugin>(p)->host_.Log(AVT_LOG_ERROR, "deactivate: exception");
    }
  }
  static avt_status_t UpdateCallback(const avt_plugin_t* p, const avt_update_context_t* context) {
    try {
      return Self<Plugin>(p)->Update(*context);
    } catch (...) {
      Self<Plugin>(p)->host_.Log(AVT_LOG_ERROR, "update: exception");
      return AVT_ERROR_GENERIC;
    }
  }
  static const void* GetExtensionCallback(const avt_plugin_t* p, const char* id) {
    return id ? Self<Plugin>(p)->GetExtension(id) : nullptr;
  }

  avt_plugin_t plugin_{};
  Host host_;
};

// A struct the host passes to be filled, its struct_size the reader's capacity (ABI 1.3): the
// plugin fills a whole struct of its own, and the SDK copies what fits into the reader's and
// writes back the size copied. 0 is a reader before 1.3, which had the whole 1.0 struct. A
// capacity smaller than the header (struct_size and the field after it) is refused.
template <typename T, typename Fill>
avt_status_t FillForReader(T* reader, Fill&& fill) {
  if (!reader) return AVT_ERROR_BAD_ARGUMENT;
  const uint32_t capacity = reader->struct_size == 0 ? static_cast<uint32_t>(sizeof(T)) : reader->struct_size;
  if (capacity < 2 * sizeof(uint32_t)) return AVT_ERROR_BAD_ARGUMENT;
  T mine{};
  mine.struct_size = sizeof(T);
  const avt_status_t status = fill(&mine);
  const size_t n = capacity < sizeof(T) ? capacity : sizeof(T);
  std::memcpy(static_cast<void*>(reader), &mine, n);
  reader->struct_size = static_cast<uint32_t>(n);
  return status;
}

// A robot: implement JointCount, ReadState and WriteCommand ("avt.robot/1").
class RobotPlugin : public Plugin {
 public:
  using Plugin::Plugin;
  virtual uint32_t JointCount() const = 0;                              // [thread-safe]
  virtual avt_status_t ReadState(avt_joint_state_t* state) = 0;         // [rt-thread]
  virtual avt_status_t WriteCommand(const avt_joint_command_t& command) = 0;  // [rt-thread]

  const void* GetExtension(std::string_view id) override {
    static const avt_plugin_robot_t table = {
        [](const avt_plugin_t* p) { return Self<RobotPlugin>(p)->JointCount(); },
        [](const avt_plugin_t* p, avt_joint_state_t* s) {
          try {
            return FillForReader(s, [p](avt_joint_state_t* mine) { return Self<RobotPlugin>(p)->ReadState(mine); });
          } catch (...) {
            return AVT_ERROR_GENERIC;
          }
        },
        [](const avt_plugin_t* p, const avt_joint_command_t* c) {
          try {
            return c ? Self<RobotPlugin>(p)->WriteCommand(*c) : AVT_ERROR_BAD_ARGUMENT;
          } catch (...) {
            return AVT_ERROR_GENERIC;
          }
        }};
    return id == AVT_EXT_ROBOT ? &table : nullptr;
  }
};

// A high-level controller: implement Step ("avt.controller/1").
class ControllerPlugin : public Plugin {
 public:
  using Plugin::Plugin;
  virtual avt_status_t Step(const avt_controller_input_t& input, avt_controller_output_t* output) = 0;  // [rt-thread]

  const void* GetExtension(std::string_view id) override {
    static const avt_plugin_controller_t table = {
        [](const avt_plugin_t* p, const avt_controller_input_t* in, avt_controller_output_t* out) {
          try {
            if (!in) return AVT_ERROR_BAD_ARGUMENT;
            return FillForReader(out, [p, in](avt_controller_output_t* mine) {
              return Self<ControllerPlugin>(p)->Step(*in, mine);
            });
          } catch (...) {
            return AVT_ERROR_GENERIC;
          }
        }};
    return id == AVT_EXT_CONTROLLER ? &table : nullptr;
  }
};

// A force/torque sensor: implement Read ("avt.wrench/1").
class WrenchPlugin : public Plugin {
 public:
  using Plugin::Plugin;
  virtual avt_status_t Read(avt_wrench_sample_t* sample) = 0;  // [rt-thread]

  const void* GetExtension(std::string_view id) override {
    static const avt_plugin_wrench_t table = {[](const avt_plugin_t* p, avt_wrench_sample_t* s) {
      try {
        return FillForReader(s, [p](avt_wrench_sample_t* mine) { return Self<WrenchPlugin>(p)->Read(mine); });
      } catch (...) {
        return AVT_ERROR_GENERIC;
      }
    }};
    return id == AVT_EXT_WRENCH ? &table : nullptr;
  }
};

// A haptic stylus (avt.haptic/1).
class HapticPlugin : public Plugin {
 public:
  using Plugin::Plugin;
  virtual void Limits(avt_haptic_limits_t* limits) = 0;               // [main-thread]
  virtual avt_status_t ReadState(avt_haptic_state_t* state) = 0;      // [rt-thread]
  virtual avt_status_t WriteForce(const double force[3]) = 0;         // [rt-thread]

  const void* GetExtension(std::string_view id) override {
    static const avt_plugin_haptic_t table = {
        [](const avt_plugin_t* p, avt_haptic_limits_t* l) {
          try {
            if (l) Self<HapticPlugin>(p)->Limits(l);
          } catch (...) {
          }
        },
        [](const avt_plugin_t* p, avt_haptic_state_t* s) {
          try {
            return FillForReader(s, [p](avt_haptic_state_t* mine) { return Self<HapticPlugin>(p)->ReadState(mine); });
          } catch (...) {
            return AVT_ERROR_GENERIC;
          }
        },
        [](const avt_plugin_t* p, const double* f) {
          try {
            return f ? Self<HapticPlugin>(p)->WriteForce(f) : AVT_ERROR_BAD_ARGUMENT;
          } catch (...) {
            return AVT_ERROR_GENERIC;
          }
        }};
    return id == AVT_EXT_HAPTIC ? &table : nullptr;
  }
};

// A depth camera (avt.depth/1).
class DepthPlugin : public Plugin {
 public:
  using Plugin::Plugin;
  virtual void Intrinsics(avt_depth_intrinsics_t* intrinsics) = 0;  // [main-thread]
  virtual void Extrinsics(avt_pose_t* X_BC) = 0;                     // [main-thread]
  virtual avt_status_t AcquireFrame(avt_depth_frame_t* frame) = 0;   // [rt-thread]
  virtual void ReleaseFrame(const avt_depth_frame_t* /*frame*/) {}   // [rt-thread]

  const void* GetExtension(std::string_view id) override {
    static const avt_plugin_depth_t table = {
        [](const avt_plugin_t* p, avt_depth_intrinsics_t* k) {
          try {
            if (k) Self<DepthPlugin>(p)->Intrinsics(k);
          } catch (...) {
          }
        },
        [](const avt_plugin_t* p, avt_pose_t* X) {
          try {
            if (X) Self<DepthPlugin>(p)->Extrinsics(X);
          } catch (...) {
          }
        },
        [](const avt_plugin_t* p, avt_depth_frame_t* f) {
          try {
            return f ? Self<DepthPlugin>(p)->AcquireFrame(f) : AVT_ERROR_BAD_ARGUMENT;
          } catch (...) {
            return AVT_ERROR_GENERIC;
          }
        },
        [](const avt_plugin_t* p, const avt_depth_frame_t* f) {
          try {
            Self<DepthPlugin>(p)->ReleaseFrame(f);
          } catch (...) {
          }
        }};
    return id == AVT_EXT_DEPTH ? &table : nullptr;
  }
};

// One row of AVT_SDK_DEFINE_ENTRY.
struct PluginEntry {
  const avt_plugin_descriptor_t* descriptor;
  const avt_plugin_t* (*create)(const avt_host_t* host, const avt_plugin_descriptor_t* descriptor);
};

// The `create` of a PluginEntry for class T (constructible from host and descriptor).
template <typename T>
const avt_plugin_t* Create(const avt_host_t* host, const avt_plugin_descriptor_t* descriptor) {
  try {
    return (new T(host, descriptor))->c_plugin();
  } catch (...) {
    return nullptr;
  }
}

}  // namespace avt::sdk

// Defines the plugin file's entry and factory over the listed avt::sdk::PluginEntry rows. Use
// once per plugin file, at namespace scope.
#define AVT_SDK_DEFINE_ENTRY(...)                                                                    \
  namespace {                                                                                        \
  const ::avt::sdk::PluginEntry avt_sdk_plugins[] = {__VA_ARGS__};                                   \
  constexpr uint32_t avt_sdk_count = sizeof(avt_sdk_plugins) / sizeof(avt_sdk_plugins[0]);          \
  const avt_plugin_factory_t avt_sdk_factory = {                                                     \
      [](const avt_plugin_factory_t*) { return avt_sdk_count; },                                     \
      [](const avt_plugin_factory_t*, uint32_t i) -> const avt_plugin_descriptor_t* {                \
        return i < avt_sdk_count ? avt_sdk_plugins[i].descriptor : nullptr;                          \
      },                                                                                             \
      [](const avt_plugin_factory_t*, const avt_host_t* host, const char* id) -> const avt_plugin_t* { \
        for (const auto& row : avt_sdk_plugins) {                                                    \
          if (id && std::strcmp(id, row.descriptor->id) == 0) return row.create(host, row.descriptor); \
        }                                                                                            \
        return nullptr;                                                                              \
      }};                                                                                            \
  }                                                                                                  \
  extern "C" AVT_EXPORT const avt_plugin_entry_t avt_plugin_entry = {                                \
      AVT_ABI_VERSION_INIT, [](const char*) { return true; }, []() {},                               \
      [](const char* id) -> const void* {                                                            \
        return id && std::strcmp(id, AVT_PLUGIN_FACTORY_ID) == 0 ? &avt_sdk_factory : nullptr;       \
      }}

#endif  // AVT_SDK_SDK_H
