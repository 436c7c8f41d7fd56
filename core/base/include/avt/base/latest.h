// The latest value of something one thread produces and others read, exchanged without locks: a
// sequence lock over atomic words. The writer never waits; a reader copies the words and retries
// when a write overlapped the copy (a write is a few hundred nanoseconds; the writer runs at most
// at 1 kHz, so a retry is rare and a reader never spins for long). Every access is a std::atomic
// operation: no data race, clean under ThreadSanitizer. T must be trivially copyable.
//
// One writer only. Any number of readers. Allocates nothing.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace avt {

template <typename T>
class Latest {
  static_assert(std::is_trivially_copyable_v<T>, "Latest<T> copies T word by word");
  static constexpr size_t kWords = (sizeof(T) + sizeof(uint64_t) - 1) / sizeof(uint64_t);

 public:
  Latest() {
    for (auto& w : words_) w.store(0, std::memory_order_relaxed);
  }

  // [one writer thread]
  void Write(const T& value) {
    std::array<uint64_t, kWords> buffer{};
    std::memcpy(buffer.data(), static_cast<const void*>(&value), sizeof(T));
    const uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);  // odd: a write is in progress
    std::atomic_thread_fence(std::memory_order_release);
    for (size_t i = 0; i < kWords; ++i) words_[i].store(buffer[i], std::memory_order_relaxed);
    sequence_.store(s + 2, std::memory_order_release);
  }

  // The latest value written; false (and *out untouched) before the first write, or when
  // max_tries reads in a row overlapped a write. [any thread]
  bool Read(T* out, int max_tries = 64) const {
    std::array<uint64_t, kWords> buffer;
    for (int attempt = 0; attempt < max_tries; ++attempt) {
      const uint64_t before = sequence_.load(std::memory_order_acquire);
      if (before == 0) return false;
      if (before & 1u) continue;
      for (size_t i = 0; i < kWords; ++i) buffer[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == before) {
        std::memcpy(static_cast<void*>(out), buffer.data(), sizeof(T));
        return true;
      }
    }
    return false;
  }

  // How many writes so far. [any thread]
  uint64_t writes() const { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  std::atomic<uint64_t> sequence_{0};
  std::array<std::atomic<uint64_t>, kWords> words_;
};

}  // namespace avt
