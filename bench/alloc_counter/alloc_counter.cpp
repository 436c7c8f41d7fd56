#include <cstddef>
#include <cstdlib>
#include "avt/alloc_counter.h"

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* pointer, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
}

namespace {
thread_local size_t t_allocations = 0;
thread_local int t_active = 0;
inline void Note() {
  if (t_active > 0) ++t_allocations;
}
}  // namespace

extern "C" {
void* malloc(size_t size) {
  Note();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  Note();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, size_t size) {
  Note();
  return __libc_realloc(pointer, size);
}
void* memalign(size_t alignment, size_t size) {
  Note();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  Note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  Note();
  void* p = __libc_memalign(alignment, size);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}

namespace avt::test {

AllocationCounter::AllocationCounter() : start_(t_allocations) { ++t_active; }
AllocationCounter::~AllocationCounter() { --t_active; }
size_t AllocationCounter::count() const { return t_allocations - start_; }

}  // namespace avt::test
