// TripleBuffer<T>: the consumer gets whole buffers, the newest finished one, never one the
// producer is still filling, while both run as fast as they can.
#include <atomic>
#include <thread>
#include <vector>

#include <doctest/doctest.h>

#include "avt/base/triple_buffer.h"

TEST_CASE("TripleBuffer: nothing before the first publish, then the newest buffer") {
  avt::TripleBuffer<std::vector<int>> b;
  CHECK_FALSE(b.Take());
  CHECK(b.Read().empty());
  b.WriteBuffer().assign(3, 1);
  b.Publish();
  b.WriteBuffer().assign(4, 2);
  b.Publish();  // the first is dropped unread: the consumer wants the newest
  REQUIRE(b.Take());
  CHECK(b.Read() == std::vector<int>(4, 2));
  CHECK_FALSE(b.Take());  // nothing new
  CHECK(b.Read() == std::vector<int>(4, 2));
}

TEST_CASE("TripleBuffer: a consumer never sees a half-written buffer") {
  avt::TripleBuffer<std::vector<uint64_t>> b;
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    for (uint64_t n = 1; !stop.load(); ++n) {
      auto& w = b.WriteBuffer();
      w.assign(1000 + n % 7, 0);
      for (auto& x : w) x = n;  // every element the same number: a torn buffer would mix two
      b.Publish();
    }
  });
  int taken = 0, torn = 0;
  uint64_t last = 0;
  bool backwards = false;
  while (taken < 20000) {
    if (!b.Take()) continue;
    ++taken;
    const auto& r = b.Read();
    for (auto x : r) torn += x != r.front();
    backwards = backwards || r.front() <= last;
    last = r.front();
  }
  stop.store(true);
  producer.join();
  MESSAGE(taken << " buffers taken, the last from publish " << last);
  CHECK(torn == 0);
  CHECK_FALSE(backwards);  // always newer than the one before
}
