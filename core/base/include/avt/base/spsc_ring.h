// A bounded queue from one producer thread to one consumer thread, lock-free and allocation-free
// once constructed: the producer never waits (a full ring drops the item and counts it), the
// consumer pops what has arrived. Items are copied in and out (keep them fixed-size).
//
// One producer, one consumer. Head and tail are monotonically increasing counters (release/acquire):
// clean under ThreadSanitizer.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace avt {

template <typename T>
class SpscRing {
 public:
  explicit SpscRing(size_t capacity) : items_(capacity > 0 ? capacity : 1) {}

  // [producer] false (and counted) when full
  bool Push(const T& item) {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= items_.size()) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    items_[head % items_.size()] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // [producer] the slot the next Push would fill, to write in place; Commit() publishes it. Null
  // when full (counted as a drop).
  T* Claim() {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= items_.size()) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return nullptr;
    }
    return &items_[head % items_.size()];
  }
  void Commit() { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  // [consumer] false when empty
  bool Pop(T* item) {
    const uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *item = items_[tail % items_.size()];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  // [consumer] the oldest item without copying it (valid until Release), or null when empty
  const T* Peek() const {
    const uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return nullptr;
    return &items_[tail % items_.size()];
  }
  void Release() { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  size_t capacity() const { return items_.size(); }
  // items refused because the ring was full, since the start [any thread]
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<T> items_;
  alignas(64) std::atomic<uint64_t> head_{0};
  alignas(64) std::atomic<uint64_t> tail_{0};
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace avt
