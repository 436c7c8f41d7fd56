#include <cstddef>
#include <cstdlib>
#include "avt/alloc_counter.h"

#if defined(__SANITIZE_ADDRESS__)
#define AVT_ALLOC_COUNTER_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define AVT_ALLOC_COUNTER_HOOKS 1
#endif
#endif

namespace {
thread_local size_t t_allocations = 0;
thread_local int t_active = 0;
inline void Note() {
  if (t_active > 0) ++t_allocations;
}
}  // namespace

#ifdef AVT_ALLOC_COUNTER_HOOKS
// Under AddressSanitizer the allocator is ASan's: replacing malloc and not free broke every test
// at start-up. ASan calls these hooks on every allocation instead (GCC's and clang's runtimes).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void OnMalloc(const volatile void*, size_t) { Note(); }
void OnFree(const volatile void*) {}
[[maybe_unused]] const int g_hooks = __sanitizer_install_malloc_and_free_hooks(&OnMalloc, &OnFree);
}  // namespace
#else
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* pointer, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
}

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

#endif

namespace avt::test {

AllocationCounter::AllocationCounter() : start_(t_allocations) { ++t_active; }
AllocationCounter::~AllocationCounter() { --t_active; }
size_t AllocationCounter::count() const { return t_allocations - start_; }

}  // namespace avt::test
