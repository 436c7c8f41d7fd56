// One plugin file, loaded: the validated entry, its factory and descriptors.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "avt/abi.h"
#include "avt/base/error.h"

namespace avt::plugin_host {

// "1.2.0"
std::string VersionString(const avt_version_t& version);

class PluginLibrary {
 public:
  // Loads `file`, checks its ABI version before calling anything, calls entry init, and checks
  // the factory and every descriptor. Throws avt::ConfigError (file = the plugin file) naming the
  // reason: not loadable, no entry symbol, another major version (both versions named), a null
  // function, init failed, no factory, a bad descriptor.
  static std::unique_ptr<PluginLibrary> Open(const std::filesystem::path& file);
  ~PluginLibrary();  // entry deinit, then dlclose

  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  const std::filesystem::path& file() const { return file_; }
  const avt_version_t& abi_version() const { return entry_->abi_version; }
  const std::vector<const avt_plugin_descriptor_t*>& descriptors() const { return descriptors_; }
  const avt_plugin_descriptor_t* Find(const std::string& plugin_id) const;
  const avt_plugin_factory_t* factory() const { return factory_; }

 private:
  PluginLibrary() = default;
  std::filesystem::path file_;
  void* handle_ = nullptr;
  const avt_plugin_entry_t* entry_ = nullptr;
  bool initialized_ = false;
  const avt_plugin_factory_t* factory_ = nullptr;
  std::vector<const avt_plugin_descriptor_t*> descriptors_;
};

// True when `kind` is one of AVT_PLUGIN_KIND_*.
bool IsKnownKind(const char* kind);

// The extension every plugin of `kind` must provide ("avt.robot/1" for a robot, ...).
const char* RequiredExtension(const std::string& kind);

// Checks that the extension table `table` of id `extension_id` has no null function; returns the
// name of the first null member, or "" when complete (or when the id is not one the host knows).
std::string NullMemberOfExtension(const std::string& extension_id, const void* table);

}  // namespace avt::plugin_host
