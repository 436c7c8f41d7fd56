// Loading plugin files: what is refused, with which message, and what loads.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

#include "avt/plugin_host/discovery.h"
#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/plugin_library.h"
#include "plugin_fixtures.h"

using avt::plugin_host::PluginInstance;
using avt::plugin_host::PluginLibrary;

namespace {

std::string OpenError(const std::filesystem::path& file) {
  try {
    PluginLibrary::Open(file);
  } catch (const avt::ConfigError& e) {
    CHECK(e.file() == file.string());
    return e.what();
  }
  FAIL("loaded " << file);
  return {};
}

std::string CreateError(const std::filesystem::path& file, const std::string& id,
                        avt::config::OpaqueTable params = {}) {
  std::shared_ptr<PluginLibrary> lib = PluginLibrary::Open(file);
  avt::plugin_host::HostClock clock;
  avt::test::CapturedLog log;
  try {
    PluginInstance::Create(lib, id, "dut", params, &clock, log.sink());
  } catch (const avt::ConfigError& e) {
    return std::string(e.what()) + "\n" + log.All();
  }
  FAIL("created " << id << " from " << file);
  return {};
}

}  // namespace

TEST_CASE("a good plugin file loads and lists its plugins") {
  const auto lib = PluginLibrary::Open(avt::test::TestPlugin("good"));
  CHECK(lib->abi_version().major == AVT_ABI_VERSION_MAJOR);
  REQUIRE(lib->descriptors().size() == 2);
  CHECK(std::string(lib->descriptors()[0]->id) == "org.avteleop.test.robot");
  CHECK(lib->Find("org.avteleop.test.controller") != nullptr);
  CHECK(lib->Find("org.avteleop.test.nothing") == nullptr);
}

TEST_CASE("a plugin of another major version is refused, naming both versions") {
  const std::string message = OpenError(avt::test::TestPlugin("wrong_major"));
  INFO(message);
  const std::string plugin_version = std::to_string(AVT_ABI_VERSION_MAJOR + 1) + ".0.0";
  const std::string host_version = std::to_string(AVT_ABI_VERSION_MAJOR) + "." +
                                   std::to_string(AVT_ABI_VERSION_MINOR) + "." +
                                   std::to_string(AVT_ABI_VERSION_REVISION);
  CHECK(message.find("plugin ABI " + plugin_version) != std::string::npos);
  CHECK(message.find("host implements " + host_version) != std::string::npos);
}

TEST_CASE("a minor-newer plugin loads on this host when it only uses what the host has") {
  const auto file = avt::test::TestPlugin("minor_newer");
  std::shared_ptr<PluginLibrary> lib = PluginLibrary::Open(file);
  CHECK(lib->abi_version().minor == AVT_ABI_VERSION_MINOR + 3);
  avt::plugin_host::HostClock clock;
  avt::test::CapturedLog log;
  auto robot = PluginInstance::Create(lib, "org.avteleop.test.robot", "robot", {}, &clock, log.sink());
  robot->Activate(0.01);
  CHECK(robot->Update({sizeof(avt_update_context_t), 0, 0, 0.0, 0.01}));
  CHECK(log.Contains("host has no avt.future-service/1"));
}

TEST_CASE("files that are not plugins, or break the entry contract, are refused with the reason") {
  CHECK(OpenError(avt::test::TestPlugin("no_entry")).find("does not export the symbol 'avt_plugin_entry'") !=
        std::string::npos);
  CHECK(OpenError(avt::test::TestPlugin("entry_init")).find("entry init failed") != std::string::npos);
  CHECK(OpenError("/nonexistent/plugin.so").find("cannot load the plugin file") != std::string::npos);
  // a file that is not a shared library at all
  const auto dir = avt::test::ScratchDir("not_a_plugin");
  std::ofstream(dir / "fake.so") << "not an ELF file";
  CHECK(OpenError(dir / "fake.so").find("cannot load the plugin file") != std::string::npos);
}

TEST_CASE("instances with a null function, a failing init or an incomplete extension are refused") {
  std::string message = CreateError(avt::test::TestPlugin("null_update"), "org.avteleop.test.robot");
  CHECK(message.find("null function: update") != std::string::npos);
  CHECK(message.find("test_plugin_null_update.so") != std::string::npos);
  message = CreateError(avt::test::TestPlugin("plugin_init"), "org.avteleop.test.robot");
  CHECK(message.find("init failed") != std::string::npos);
  CHECK(message.find("init refused on purpose") != std::string::npos);  // the plugin's own message
  message = CreateError(avt::test::TestPlugin("null_extension"), "org.avteleop.test.robot");
  CHECK(message.find("extension 'avt.robot/1' has a null function: write_command") != std::string::npos);
  message = CreateError(avt::test::TestPlugin("good"), "org.avteleop.test.missing");
  CHECK(message.find("no plugin 'org.avteleop.test.missing'") != std::string::npos);
}

TEST_CASE("parameters: an unknown key or a rejected value names the file, line and key") {
  auto doc = avt::config::Document::ParseString(
      "[p]\njoints = 3\nspeeed = 2.0\n", "cell.toml");
  const auto params = doc->root().TakeOpaqueTable("p");
  std::string message = CreateError(avt::test::TestPlugin("good"), "org.avteleop.test.controller", params);
  INFO(message);
  CHECK(message.find("cell.toml:3: p.speeed: unknown parameter") != std::string::npos);
  auto doc2 = avt::config::Document::ParseString("[p]\njoints = 12\n", "cell.toml");
  message = CreateError(avt::test::TestPlugin("good"), "org.avteleop.test.robot", doc2->root().TakeOpaqueTable("p"));
  CHECK(message.find("cell.toml:2: p.joints: must be between 1 and 8") != std::string::npos);
}

TEST_CASE("parameters of the wrong type are errors naming the key and both types, never the default (issue 20)") {
  // the plugin reads joints (integer), speed (number), target (numbers): each given wrongly
  struct Case {
    const char* toml;
    const char* expected;
  };
  const Case cases[] = {
      {"[p]\njoints = 3\nspeed = \"fast\"\n", "cell.toml:3: p.speed: expected a finite number, found a string (\"fast\")"},
      {"[p]\njoints = 3\nspeed = nan\n", "cell.toml:3: p.speed: expected a finite number, found nan"},
      {"[p]\njoints = 2.0\n", "cell.toml:2: p.joints: expected an integer, found the floating-point number 2.0"},
      {"[p]\njoints = 2\ntarget = [0.1, \"x\"]\n",
       "cell.toml:3: p.target: expected an array of finite numbers, found an array whose element 1 is a string (\"x\")"},
      {"[p]\njoints = 2\ntarget = 0.5\n", "cell.toml:3: p.target: expected an array of finite numbers, found the floating-point number 0.5"},
  };
  for (const Case& c : cases) {
    auto doc = avt::config::Document::ParseString(c.toml, "cell.toml");
    const std::string message = CreateError(avt::test::TestPlugin("good"), "org.avteleop.test.robot", doc->root().TakeOpaqueTable("p"));
    INFO(c.toml << " -> " << message);
    CHECK(message.find(c.expected) != std::string::npos);
    CHECK(message.find("not its default") != std::string::npos);
  }
}

TEST_CASE("discovery: AVT_PLUGIN_PATH comes first, then the build's plugin folder") {
  setenv("AVT_PLUGIN_PATH", AVT_TEST_PLUGIN_DIR, 1);
  const auto dirs = avt::plugin_host::PluginSearchPath();
  REQUIRE(dirs.size() >= 2);
  CHECK(dirs.front() == std::filesystem::path(AVT_TEST_PLUGIN_DIR));
  CHECK(std::find(dirs.begin(), dirs.end(), std::filesystem::path(AVT_PRODUCT_PLUGIN_DIR)) != dirs.end());
  const auto listings = avt::plugin_host::ListPlugins();
  int broken = 0, good = 0;
  for (const auto& listing : listings) {
    if (listing.file.filename() == "test_plugin_good.so") {
      ++good;
      CHECK(listing.plugins.size() == 2);
    }
    if (listing.file.filename() == "test_plugin_wrong_major.so") {
      ++broken;
      CHECK(listing.error.find("major versions differ") != std::string::npos);
    }
  }
  CHECK(good == 1);
  CHECK(broken == 1);
  // the registry finds plugins by id and explains what it could not load
  const avt::plugin_host::PluginRegistry registry;
  CHECK(registry.LibraryFor("org.avteleop.template.robot") != nullptr);
  try {
    registry.LibraryFor("org.example.nothing");
    FAIL("found a plugin that does not exist");
  } catch (const avt::ConfigError& e) {
    CHECK(std::string(e.what()).find("test_plugin_wrong_major.so did not load") != std::string::npos);
  }
  unsetenv("AVT_PLUGIN_PATH");
}
