// The haptic loop's thread and its lock-free exchange (functional checks; timing is in
// `avteleop-bench haptics`).
#include <atomic>
#include <chrono>
#include <thread>

#include <doctest/doctest.h>

#include "avt/base/latest.h"
#include "avt/haptics/haptic_loop.h"

using namespace avt;

namespace {

struct Block {
  uint64_t words[9];  // a torn read would mix two writes
};

}  // namespace

TEST_CASE("Latest<T>: a reader never sees a torn value while a writer writes as fast as it can") {
  Latest<Block> latest;
  Block b{};
  CHECK_FALSE(latest.Read(&b));
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    Block w{};
    for (uint64_t k = 1; !stop.load(); ++k) {
      for (auto& x : w.words) x = k;
      latest.Write(w);
    }
  });
  int reads = 0, torn = 0;
  uint64_t last = 0;
  bool monotonic = true;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  while (std::chrono::steady_clock::now() < until) {
    if (!latest.Read(&b, 1000)) continue;
    ++reads;
    for (auto x : b.words) torn += x != b.words[0];
    monotonic &= b.words[0] >= last;
    last = b.words[0];
  }
  stop.store(true);
  writer.join();
  MESSAGE(reads << " reads against " << latest.writes() << " writes");
  CHECK(reads > 100);
  CHECK(torn == 0);
  CHECK(monotonic);
}

TEST_CASE("the haptic loop runs on its own thread, renders Eq. (10) towards the tool, and stops cleanly") {
  haptics::WorkspaceMapping mapping(Eigen::Matrix3d::Identity(), 1.0);
  haptics::HapticRenderer renderer({}, mapping, nullptr);
  haptics::SimulatedStylusDevice device;  // the hand holds it at the origin, the deadman held
  haptics::HapticLoop loop(&renderer, &device, 0.001);
  loop.Start(false, 1000);
  // the tool 5 mm along +x: with feedback on the stylus is pulled that way (2.25 N saturates at 1 N)
  loop.SetTool({Eigen::Vector3d(0.005, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0, true});
  loop.SetCommand({true, 1.0});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  haptics::StylusSample s;
  REQUIRE(loop.Stylus(&s));
  CHECK(s.valid);
  CHECK(s.force.x() > 0.5);
  CHECK(s.buttons == 1u);
  loop.SetCommand({false, 1.0});
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  REQUIRE(loop.Stylus(&s));
  CHECK(s.force.norm() < 1e-9);  // no feedback when not engaged
  loop.Stop();
  CHECK_FALSE(loop.running());
  CHECK(loop.ticks() > 100);  // ~350 on an idle machine; this is not a timing check
  CHECK(loop.periods().size() > 100);
  CHECK(loop.device_failures() == 0);
}
