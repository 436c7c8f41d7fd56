#include "avt/plugin_host/discovery.h"

#include <algorithm>
#include <cstdlib>
#include <set>
#include <sstream>

namespace avt::plugin_host {

std::vector<std::filesystem::path> PluginSearchPath() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("AVT_PLUGIN_PATH"); env && *env) {
    std::stringstream stream(env);
    std::string entry;
    while (std::getline(stream, entry, ':')) {
      if (!entry.empty()) dirs.emplace_back(entry);
    }
  }
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  // next to the program's bin/: an installed avteleop's prefix, or for the programs of a build
  // tree (all in build/bin) that build's plugin folder. Nothing else: an installed avteleop must
  // not load what the build folder it was once made in holds now.
  if (!ec) dirs.push_back((exe.parent_path() / ".." / "lib" / "avteleop" / "plugins").lexically_normal());
  std::vector<std::filesystem::path> unique;
  for (const auto& dir : dirs) {
    if (std::find(unique.begin(), unique.end(), dir) == unique.end()) unique.push_back(dir);
  }
  return unique;
}

std::vector<std::filesystem::path> FindPluginFiles() {
  std::vector<std::filesystem::path> files;
  std::set<std::filesystem::path> seen;
  for (const auto& dir : PluginSearchPath()) {
    std::error_code ec;
    std::vector<std::filesystem::path> here;
    for (const auto& item : std::filesystem::directory_iterator(dir, ec)) {
      if (item.is_regular_file() && item.path().extension() == ".so") here.push_back(item.path());
    }
    std::sort(here.begin(), here.end());
    for (const auto& file : here) {
      const auto canonical = std::filesystem::weakly_canonical(file, ec);
      if (seen.insert(ec ? file : canonical).second) files.push_back(file);
    }
  }
  return files;
}

std::vector<PluginListing> ListPlugins() {
  std::vector<PluginListing> out;
  for (const auto& file : FindPluginFiles()) {
    PluginListing listing;
    listing.file = file;
    try {
      const auto lib = PluginLibrary::Open(file);
      listing.abi_version = lib->abi_version();
      for (const auto* d : lib->descriptors()) {
        listing.plugins.push_back({d->id, d->name, d->kind, d->vendor, d->version});
      }
    } catch (const ConfigError& e) {
      listing.error = e.reason();
    }
    out.push_back(std::move(listing));
  }
  return out;
}

PluginRegistry::PluginRegistry() { Load(FindPluginFiles()); }
PluginRegistry::PluginRegistry(const std::vector<std::filesystem::path>& files) { Load(files); }

void PluginRegistry::Load(const std::vector<std::filesystem::path>& files) {
  for (const auto& file : files) {
    try {
      std::shared_ptr<PluginLibrary> lib = PluginLibrary::Open(file);
      for (const auto* d : lib->descriptors()) by_id_.emplace(d->id, lib);
    } catch (const ConfigError& e) {
      failures_.emplace_back(file, e.reason());
    }
  }
}

std::shared_ptr<PluginLibrary> PluginRegistry::LibraryFor(const std::string& plugin_id) const {
  const auto it = by_id_.find(plugin_id);
  if (it != by_id_.end()) return it->second;
  std::string reason = "no plugin with id '" + plugin_id + "' in the plugin search path (" +
                       std::to_string(by_id_.size()) + " plugins found; `avteleop plugins` lists them)";
  for (const auto& [file, why] : failures_) reason += "; " + file.string() + " did not load: " + why;
  throw ConfigError("", plugin_id, reason);
}

}  // namespace avt::plugin_host
