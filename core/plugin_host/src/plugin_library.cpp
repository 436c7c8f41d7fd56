#include "avt/plugin_host/plugin_library.h"

#include <dlfcn.h>

#include <cstring>

namespace avt::plugin_host {

std::string VersionString(const avt_version_t& v) {
  return std::to_string(v.major) + "." + std::to_string(v.minor) + "." + std::to_string(v.revision);
}

bool IsKnownKind(const char* kind) {
  if (!kind) return false;
  for (const char* k : {AVT_PLUGIN_KIND_ROBOT, AVT_PLUGIN_KIND_HAPTIC, AVT_PLUGIN_KIND_WRENCH,
                        AVT_PLUGIN_KIND_DEPTH, AVT_PLUGIN_KIND_CONTROLLER}) {
    if (std::strcmp(kind, k) == 0) return true;
  }
  return false;
}

const char* RequiredExtension(const std::string& kind) {
  if (kind == AVT_PLUGIN_KIND_ROBOT) return AVT_EXT_ROBOT;
  if (kind == AVT_PLUGIN_KIND_HAPTIC) return AVT_EXT_HAPTIC;
  if (kind == AVT_PLUGIN_KIND_WRENCH) return AVT_EXT_WRENCH;
  if (kind == AVT_PLUGIN_KIND_DEPTH) return AVT_EXT_DEPTH;
  if (kind == AVT_PLUGIN_KIND_CONTROLLER) return AVT_EXT_CONTROLLER;
  return nullptr;
}

std::string NullMemberOfExtension(const std::string& id, const void* table) {
#define AVT_CHECK_MEMBER(type, member) \
  if (!static_cast<const type*>(table)->member) return #member;
  if (id == AVT_EXT_ROBOT) {
    AVT_CHECK_MEMBER(avt_plugin_robot_t, joint_count)
    AVT_CHECK_MEMBER(avt_plugin_robot_t, read_state)
    AVT_CHECK_MEMBER(avt_plugin_robot_t, write_command)
  } else if (id == AVT_EXT_WRENCH) {
    AVT_CHECK_MEMBER(avt_plugin_wrench_t, read)
  } else if (id == AVT_EXT_HAPTIC) {
    AVT_CHECK_MEMBER(avt_plugin_haptic_t, get_limits)
    AVT_CHECK_MEMBER(avt_plugin_haptic_t, read_state)
    AVT_CHECK_MEMBER(avt_plugin_haptic_t, write_force)
  } else if (id == AVT_EXT_DEPTH) {
    AVT_CHECK_MEMBER(avt_plugin_depth_t, get_intrinsics)
    AVT_CHECK_MEMBER(avt_plugin_depth_t, get_extrinsics)
    AVT_CHECK_MEMBER(avt_plugin_depth_t, acquire_frame)
    AVT_CHECK_MEMBER(avt_plugin_depth_t, release_frame)
  } else if (id == AVT_EXT_CONTROLLER) {
    AVT_CHECK_MEMBER(avt_plugin_controller_t, step)
  }
#undef AVT_CHECK_MEMBER
  return "";
}

std::unique_ptr<PluginLibrary> PluginLibrary::Open(const std::filesystem::path& file) {
  const std::string name = file.string();
  auto fail = [&](const std::string& reason) { return ConfigError(name, "", reason); };

  std::unique_ptr<PluginLibrary> lib(new PluginLibrary());
  lib->file_ = file;
  // RTLD_LOCAL: two plugins may use the same symbol names; RTLD_NOW: a missing dependency shows
  // here, not in the middle of a control period
  lib->handle_ = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib->handle_) {
    const char* why = dlerror();
    throw fail(std::string("cannot load the plugin file: ") + (why ? why : "unknown reason"));
  }
  lib->entry_ = static_cast<const avt_plugin_entry_t*>(dlsym(lib->handle_, AVT_PLUGIN_ENTRY_SYMBOL));
  if (!lib->entry_) {
    throw fail("not an avteleop plugin: it does not export the symbol '" AVT_PLUGIN_ENTRY_SYMBOL "'");
  }
  // the version is the only thing read before it is known to be compatible
  const avt_version_t version = lib->entry_->abi_version;
  if (!avt_version_is_compatible(version)) {
    const avt_version_t host = AVT_ABI_VERSION_INIT;
    throw fail("the plugin was built for plugin ABI " + VersionString(version) + ", this host implements " +
               VersionString(host) + ": major versions differ, so it cannot be loaded (rebuild it against "
               "this host's SDK)");
  }
  if (!lib->entry_->init || !lib->entry_->deinit || !lib->entry_->get_factory) {
    throw fail(std::string("the entry has a null function: ") +
               (!lib->entry_->init ? "init" : !lib->entry_->deinit ? "deinit" : "get_factory"));
  }
  if (!lib->entry_->init(name.c_str())) throw fail("the plugin's entry init failed");
  lib->initialized_ = true;

  lib->factory_ = static_cast<const avt_plugin_factory_t*>(lib->entry_->get_factory(AVT_PLUGIN_FACTORY_ID));
  if (!lib->factory_) throw fail("the plugin has no factory '" AVT_PLUGIN_FACTORY_ID "'");
  if (!lib->factory_->get_plugin_count || !lib->factory_->get_plugin_descriptor ||
      !lib->factory_->create_plugin) {
    throw fail("the plugin factory has a null function");
  }
  const uint32_t count = lib->factory_->get_plugin_count(lib->factory_);
  if (count == 0 || count > 1024) throw fail("the factory lists " + std::to_string(count) + " plugins");
  for (uint32_t i = 0; i < count; ++i) {
    const avt_plugin_descriptor_t* d = lib->factory_->get_plugin_descriptor(lib->factory_, i);
    if (!d) throw fail("descriptor " + std::to_string(i) + " is null");
    if (!d->id || !*d->id || !d->name || !d->vendor || !d->version || !d->description) {
      throw fail("descriptor " + std::to_string(i) + " has a null or empty string");
    }
    if (!avt_version_is_compatible(d->abi_version)) {
      throw fail("plugin '" + std::string(d->id) + "' declares plugin ABI " + VersionString(d->abi_version) +
                 ", incompatible with this host's " + std::to_string(AVT_ABI_VERSION_MAJOR) + ".x");
    }
    if (!IsKnownKind(d->kind)) {
      throw fail("plugin '" + std::string(d->id) + "' has an unknown kind '" + (d->kind ? d->kind : "(null)") + "'");
    }
    for (const auto* other : lib->descriptors_) {
      if (std::strcmp(other->id, d->id) == 0) throw fail("plugin id '" + std::string(d->id) + "' appears twice");
    }
    lib->descriptors_.push_back(d);
  }
  return lib;
}

PluginLibrary::~PluginLibrary() {
  if (initialized_) entry_->deinit();
  if (handle_) dlclose(handle_);
}

const avt_plugin_descriptor_t* PluginLibrary::Find(const std::string& plugin_id) const {
  for (const auto* d : descriptors_) {
    if (plugin_id == d->id) return d;
  }
  return nullptr;
}

}  // namespace avt::plugin_host
