// Finding plugin files and the plugins in them.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "avt/plugin_host/plugin_library.h"

namespace avt::plugin_host {

// The folders searched, in order: each entry of AVT_PLUGIN_PATH (colon-separated), then
// <executable>/../lib/avteleop/plugins, then the build tree's plugin folder.
std::vector<std::filesystem::path> PluginSearchPath();

// Every *.so directly in the search folders, in search order, without duplicates.
std::vector<std::filesystem::path> FindPluginFiles();

struct PluginListing {
  std::filesystem::path file;
  std::string error;  // empty when the file loaded
  avt_version_t abi_version{};
  struct Entry {
    std::string id, name, kind, vendor, version;
  };
  std::vector<Entry> plugins;
};

// Loads each file found (entry init only: no device I/O), lists what it holds, unloads it.
std::vector<PluginListing> ListPlugins();

// Loaded plugin files, indexed by plugin id; the first file in search order wins.
class PluginRegistry {
 public:
  // Scans the search path now. Files that fail to load are remembered with their error.
  PluginRegistry();
  // An explicit list of files instead of the search path (tests, `plugins check`).
  explicit PluginRegistry(const std::vector<std::filesystem::path>& files);

  // The library that provides `plugin_id`. Throws avt::ConfigError naming the id and, when
  // files failed to load, those files and why.
  std::shared_ptr<PluginLibrary> LibraryFor(const std::string& plugin_id) const;
  const std::vector<std::pair<std::filesystem::path, std::string>>& failures() const { return failures_; }

 private:
  void Load(const std::vector<std::filesystem::path>& files);
  std::map<std::string, std::shared_ptr<PluginLibrary>> by_id_;
  std::vector<std::pair<std::filesystem::path, std::string>> failures_;
};

}  // namespace avt::plugin_host
