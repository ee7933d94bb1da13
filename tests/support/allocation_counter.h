// Counts heap allocations, for the tests and benchmarks that promise none.
//
// Counting operator new alone would miss most of them: Eigen's dynamic matrices call malloc
// directly (Eigen/src/Core/util/Memory.h), and so do parts of the dependencies. Every allocator of
// the process ends in malloc, calloc, realloc or an aligned variant, so this header replaces those
// for the whole executable (a program's own definitions take precedence over the C library's for
// every shared library it loads), forwards to glibc's implementations (__libc_malloc & co., the
// same heap, so free() needs no bookkeeping) and counts the calls made while a scope is open.
//
// Defines the C allocation functions: include it in exactly one translation unit of an executable,
// and only in executables built for this (a sanitizer brings its own allocator: then the counter is
// off and `AllocationCounter::kAvailable` is false).
#pragma once

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define COUNTERPOISE_ALLOCATION_COUNTER 0
#else
#define COUNTERPOISE_ALLOCATION_COUNTER 1
#endif

namespace counterpoise::testing {

class AllocationCounter {
 public:
  static constexpr bool kAvailable = COUNTERPOISE_ALLOCATION_COUNTER != 0;
  static constexpr int kSizesKept = 32;

  /// Counts the allocations of every thread from construction to destruction.
  AllocationCounter() {
    for (auto& s : Sizes()) s.store(0, std::memory_order_relaxed);
    Count().store(0, std::memory_order_relaxed);
    Active().store(true, std::memory_order_seq_cst);
  }
  ~AllocationCounter() { Stop(); }
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  void Stop() { Active().store(false, std::memory_order_seq_cst); }
  long count() const { return Count().load(std::memory_order_relaxed); }
  /// The sizes of the first kSizesKept allocations counted, in bytes.
  std::size_t size(int i) const { return Sizes()[i].load(std::memory_order_relaxed); }

  // Called by the replaced allocation functions.
  static void Record(std::size_t bytes) {
    if (!Active().load(std::memory_order_relaxed)) return;
    const long n = Count().fetch_add(1, std::memory_order_relaxed);
    if (n < kSizesKept) Sizes()[n].store(bytes, std::memory_order_relaxed);
  }

 private:
  // Function-local statics of trivial types: constant-initialized, so usable by malloc calls made
  // before main and during static initialization.
  static std::atomic<bool>& Active() {
    static std::atomic<bool> active{false};
    return active;
  }
  static std::atomic<long>& Count() {
    static std::atomic<long> count{0};
    return count;
  }
  static std::atomic<std::size_t> (&Sizes())[kSizesKept] {
    static std::atomic<std::size_t> sizes[kSizesKept];
    return sizes;
  }
};

}  // namespace counterpoise::testing

#if COUNTERPOISE_ALLOCATION_COUNTER
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);

void* malloc(std::size_t size) noexcept {
  counterpoise::testing::AllocationCounter::Record(size);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  counterpoise::testing::AllocationCounter::Record(count * size);
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  counterpoise::testing::AllocationCounter::Record(size);
  return __libc_realloc(pointer, size);
}
void free(void* pointer) noexcept { __libc_free(pointer); }
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  counterpoise::testing::AllocationCounter::Record(size);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  counterpoise::testing::AllocationCounter::Record(size);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  counterpoise::testing::AllocationCounter::Record(size);
  void* pointer = __libc_memalign(alignment, size);
  if (pointer == nullptr) return ENOMEM;
  *out = pointer;
  return 0;
}
}
#endif
