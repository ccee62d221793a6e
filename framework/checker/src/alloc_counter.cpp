// The allocation counter of `attitude check-plugin` (see attitude/checker/plugin_check.hpp).
//
// glibc supports replacing malloc by ELF symbol interposition ("Replacing malloc" in its manual): an
// executable that defines malloc, free, calloc and realloc (and, optionally, the aligned variants) is used
// by every allocation in the process, the C library's own included. These definitions forward to glibc's
// exported __libc_* entry points, so the allocator itself is unchanged; they only count calls while the
// counter is armed (a relaxed atomic flag, set by the checking child around update() calls). Each one
// calls the matching __libc_* function directly, never another interposed name (a compiler could turn
// malloc + memset into calloc and recurse).
//
// Under AddressSanitizer, which owns malloc, the same counts come from the sanitizer's allocation hooks
// (__sanitizer_install_malloc_and_free_hooks of the sanitizer runtime's allocator interface: called on every allocation
// and deallocation it serves, realloc being one of each). Under ThreadSanitizer / MemorySanitizer and on
// non-glibc systems the counter is compiled out: alloc_counter::available() is then false.
#include <atomic>
#include <attitude/checker/plugin_check.hpp>
#include <cerrno>
#include <cstddef>
#include <cstdint>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ATTITUDE_ALLOC_HOOKS 1
#endif
#if __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define ATTITUDE_NO_ALLOC_COUNTER 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define ATTITUDE_ALLOC_HOOKS 1
#endif
#if defined(__SANITIZE_THREAD__)
#define ATTITUDE_NO_ALLOC_COUNTER 1
#endif
#if !defined(__GLIBC__)  // <cerrno> above brings glibc's <features.h>
#define ATTITUDE_NO_ALLOC_COUNTER 1
#endif
#if defined(ATTITUDE_ALLOC_HOOKS) || defined(ATTITUDE_NO_ALLOC_COUNTER)
#define ATTITUDE_NO_MALLOC_INTERPOSE 1
#endif
#if defined(ATTITUDE_ALLOC_HOOKS) && !defined(ATTITUDE_NO_ALLOC_COUNTER)
// The sanitizer runtimes' interface (clang ships it as <sanitizer/allocator_interface.h>, gcc does not).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void *, std::size_t),
                                                         void (*free_hook)(const volatile void *));
#endif

namespace attitude::alloc_counter {
namespace {
std::atomic<bool> g_armed{false};
std::atomic<uint64_t> g_allocs{0};
std::atomic<uint64_t> g_frees{0};
}  // namespace

inline void count_alloc() {
  if (g_armed.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
inline void count_free(const void *p) {
  if (p && g_armed.load(std::memory_order_relaxed)) g_frees.fetch_add(1, std::memory_order_relaxed);
}

#if defined(ATTITUDE_NO_ALLOC_COUNTER)
bool available() {
  return false;
}
void arm(bool on) {
  g_armed.store(on, std::memory_order_seq_cst);
}
#elif defined(ATTITUDE_ALLOC_HOOKS)
namespace {
void malloc_hook(const volatile void *, std::size_t) {
  count_alloc();
}
void free_hook(const volatile void *p) {
  count_free(const_cast<const void *>(p));
}
// The hooks are installed once per process, the first time the counter is asked for.
bool install_hooks() {
  static const bool installed = __sanitizer_install_malloc_and_free_hooks(malloc_hook, free_hook) != 0;
  return installed;
}
}  // namespace
bool available() {
  return install_hooks();
}
void arm(bool on) {
  install_hooks();
  g_armed.store(on, std::memory_order_seq_cst);
}
#else
bool available() {
  return true;
}
void arm(bool on) {
  g_armed.store(on, std::memory_order_seq_cst);
}
#endif
uint64_t allocations() {
  return g_allocs.load(std::memory_order_relaxed);
}
uint64_t frees() {
  return g_frees.load(std::memory_order_relaxed);
}

}  // namespace attitude::alloc_counter

#ifndef ATTITUDE_NO_MALLOC_INTERPOSE

extern "C" {
// glibc's own entry points (exported by libc.so.6 since GLIBC_2.0 / 2.2.5; not declared in its headers).
void *__libc_malloc(std::size_t size);
void __libc_free(void *p);
void *__libc_calloc(std::size_t n, std::size_t size);
void *__libc_realloc(void *p, std::size_t size);
void *__libc_memalign(std::size_t alignment, std::size_t size);
void *__libc_valloc(std::size_t size);
void *__libc_pvalloc(std::size_t size);

// The replacements (default visibility: they must interpose for every shared object in the process).
__attribute__((visibility("default"))) void *malloc(std::size_t size) noexcept {
  attitude::alloc_counter::count_alloc();
  return __libc_malloc(size);
}
__attribute__((visibility("default"))) void free(void *p) noexcept {
  attitude::alloc_counter::count_free(p);
  __libc_free(p);
}
__attribute__((visibility("default"))) void *calloc(std::size_t n, std::size_t size) noexcept {
  attitude::alloc_counter::count_alloc();
  return __libc_calloc(n, size);
}
__attribute__((visibility("default"))) void *realloc(void *p, std::size_t size) noexcept {
  if (size != 0 || !p) attitude::alloc_counter::count_alloc();
  if (size == 0) attitude::alloc_counter::count_free(p);
  return __libc_realloc(p, size);
}
__attribute__((visibility("default"))) void *reallocarray(void *p, std::size_t n, std::size_t size) noexcept {
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(n, size, &bytes)) {
    errno = ENOMEM;
    return nullptr;
  }
  attitude::alloc_counter::count_alloc();
  return __libc_realloc(p, bytes);
}
__attribute__((visibility("default"))) void *memalign(std::size_t alignment, std::size_t size) noexcept {
  attitude::alloc_counter::count_alloc();
  return __libc_memalign(alignment, size);
}
__attribute__((visibility("default"))) void *aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  attitude::alloc_counter::count_alloc();
  return __libc_memalign(alignment, size);
}
__attribute__((visibility("default"))) int posix_memalign(void **out, std::size_t alignment,
                                                          std::size_t size) noexcept {
  attitude::alloc_counter::count_alloc();
  if (alignment < sizeof(void *) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void *p = __libc_memalign(alignment, size);
  if (!p && size != 0) return ENOMEM;
  *out = p;
  return 0;
}
__attribute__((visibility("default"))) void *valloc(std::size_t size) noexcept {
  attitude::alloc_counter::count_alloc();
  return __libc_valloc(size);
}
__attribute__((visibility("default"))) void *pvalloc(std::size_t size) noexcept {
  attitude::alloc_counter::count_alloc();
  return __libc_pvalloc(size);
}
}  // extern "C"

#endif  // ATTITUDE_NO_MALLOC_INTERPOSE
