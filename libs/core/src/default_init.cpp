#include "cgpipe/core/default_init.hpp"

#include "cgpipe/core/check.hpp"

#include <cstdint>
#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace cgpipe {
namespace {
constexpr size_t kHugePage = size_t(2) << 20;
static_assert(kAdviseHugeFrom == 2 * kHugePage);  // (a vector's block: its whole pages inside)
constexpr size_t kHugeFrom = size_t(1) << 20;  // (allocate_array's own blocks)
}  // namespace

void* allocate_array(size_t bytes, size_t align) {
  CGPIPE_CHECK(align != 0 && (align & (align - 1)) == 0 && align <= kHugePage);
  if (align < alignof(std::max_align_t)) align = alignof(std::max_align_t);
  // A block of 1 MiB or more is made of whole huge pages, all advised: the part of the last
  // one past the array is zeroed with it (at most 2 MiB, once), which costs far less than the
  // 4 KiB faults it replaces.
  const bool huge = bytes >= kHugeFrom;
  if (huge) align = kHugePage;
  const size_t rounded = (bytes + align - 1) / align * align;  // (aligned_alloc's rule)
  if (rounded < bytes) throw std::bad_alloc();
  void* p = std::aligned_alloc(align, rounded ? rounded : align);
  if (!p) throw std::bad_alloc();
#if defined(__linux__)
  if (huge) madvise(p, rounded, MADV_HUGEPAGE);
#endif
  return p;
}

void free_array(void* p) noexcept { std::free(p); }

void advise_huge_pages(const void* p, size_t bytes) noexcept {
#if defined(__linux__)
  if (bytes < kAdviseHugeFrom) return;
  const uintptr_t lo = (reinterpret_cast<uintptr_t>(p) + kHugePage - 1) / kHugePage * kHugePage;
  const uintptr_t hi = (reinterpret_cast<uintptr_t>(p) + bytes) / kHugePage * kHugePage;
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace cgpipe
