// Counting heap allocations, to prove that a real-time path makes none.
//
// Linking this library interposes malloc, calloc, realloc and the aligned allocators of the C
// library for the whole executable (glibc lets the executable's definitions win and exposes its own
// as __libc_*); operator new ends in malloc, so it is counted too. Link it into test and benchmark
// binaries only, never into the product.
#pragma once

#include <cstddef>

namespace avt::test {

// Counts heap allocations (malloc, calloc, realloc, operator new) made by this thread while an
// AllocationCounter is alive. Used to prove that a real-time path allocates nothing.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  size_t count() const;

 private:
  size_t start_;
};

}  // namespace avt::test
