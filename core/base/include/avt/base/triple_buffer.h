// Hands whole buffers (a point cloud, a depth frame) from one producer thread to one consumer
// thread without locks or copies: three T's; the producer fills its own, then swaps it with the
// middle one; the consumer swaps the middle one with its own when a new one is there. Neither
// ever waits for the other; the consumer always gets the newest finished T (older unread ones are
// dropped). The swaps are single atomic exchanges (acquire/release): clean under ThreadSanitizer.
//
// One producer, one consumer. Allocates nothing itself (T may, in the producer's hands).
#pragma once

#include <array>
#include <atomic>

namespace avt {

template <typename T>
class TripleBuffer {
 public:
  // [producer] the T to fill (what it held before is stale: overwrite it)
  T& WriteBuffer() { return buffers_[static_cast<size_t>(write_)]; }
  // [producer] publishes the filled T
  void Publish() { write_ = middle_.exchange(write_ | kNew, std::memory_order_acq_rel) & kIndex; }

  // [consumer] takes the newest published T, if one came since the last call; then Read() is it
  bool Take() {
    if (!(middle_.load(std::memory_order_acquire) & kNew)) return false;
    read_ = middle_.exchange(read_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  // [consumer] the last T taken (a default T before the first)
  const T& Read() const { return buffers_[static_cast<size_t>(read_)]; }

 private:
  static constexpr int kNew = 4, kIndex = 3;
  std::array<T, 3> buffers_{};
  int write_ = 0, read_ = 2;
  std::atomic<int> middle_{1};
};

}  // namespace avt
