// Helpers shared by the tests.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace avt::test {

// The seed for any random generator in a test (AVT_TEST_SEED, default 1).
unsigned Seed();

inline std::filesystem::path SourceDir() { return AVT_SOURCE_DIR; }
inline std::filesystem::path TestDataDir() { return AVT_TEST_DATA_DIR; }
inline std::filesystem::path BinaryDir() { return AVT_BINARY_DIR; }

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

// A fresh empty folder under the build tree for one test.
std::filesystem::path ScratchDir(const std::string& name);

}  // namespace avt::test
