// Loading, running and unloading plugins 1000 times leaks nothing: this binary is built with
// LeakSanitizer (-fsanitize=leak), which fails the run at exit if any allocation is left.
// `--leaky` runs the same loop on a plugin whose destroy forgets to free, to show that the
// detector is live (CTest expects that run to fail).
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include "avt/plugin_host/plugin_instance.h"

int main(int argc, char** argv) {
  const bool leaky = argc > 1 && std::strcmp(argv[1], "--leaky") == 0;
  const std::filesystem::path dir = AVT_TEST_PLUGIN_DIR;
  const std::filesystem::path files[] = {
      leaky ? dir / "test_plugin_leaky.so" : dir / "test_plugin_good.so",
      std::filesystem::path(AVT_PRODUCT_PLUGIN_DIR) / "avt_template_robot.so"};
  const int rounds = leaky ? 10 : 1000;
  avt::plugin_host::HostClock clock;
  auto quiet = [](avt_log_severity_t, const std::string&, const std::string&) {};
  for (int round = 0; round < rounds; ++round) {
    for (const auto& file : files) {
      std::shared_ptr<avt::plugin_host::PluginLibrary> lib = avt::plugin_host::PluginLibrary::Open(file);
      for (const auto* desc : lib->descriptors()) {
        auto instance = avt::plugin_host::PluginInstance::Create(lib, desc->id, "leak", {}, &clock, quiet);
        instance->Activate(0.01);
        for (int k = 0; k < 10; ++k) {
          if (!instance->Update({sizeof(avt_update_context_t), 0, static_cast<uint64_t>(k), k * 0.01, 0.01})) {
            std::fprintf(stderr, "update failed: %s\n", instance->stop_reason().c_str());
            return 1;
          }
        }
        instance->Deactivate();
      }
    }
  }
  std::printf("%d rounds of load, create, init, activate, 10 updates, deactivate, destroy, unload\n", rounds);
  return 0;
}
