// Large-array storage.
//
// allocate_array: blocks of 1 MiB or more are whole 2 MiB pages advised for transparent huge
// pages (Linux), which cuts the page faults of first touch ~500-fold. On a virtual machine a
// 4 KiB fault can cost ~10 us (measured on the CI-class VM: touching 400 MB took 1.1-1.3 s in
// 4 KiB pages, 26-31 ms advised), so for arrays that are filled once and read a few times the
// faults were most of the time.
//
// ArrayAllocator: std::allocator's behaviour on allocate_array's storage. DefaultInitAllocator:
// the same, except that a value-less construct default-initializes, so a vector of trivial
// elements grown by resize() is left uninitialized instead of zero-filled (for arrays that
// parallel loops fill: no serial memset, and their pages are first touched by the threads that
// fill them).
#pragma once

#include <cstddef>
#include <iterator>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace cgpipe {

// At least `bytes` (0 allowed) aligned to `align` (a power of two, at most 2 MiB), released
// with free_array. Throws std::bad_alloc.
void* allocate_array(size_t bytes, size_t align);
void free_array(void* p) noexcept;
// The smallest block advise_huge_pages advises (and reserve_huge grows into): 4 MiB, so that
// whole 2 MiB pages lie inside it wherever it starts.
inline constexpr size_t kAdviseHugeFrom = size_t(4) << 20;
// Advises the whole 2 MiB pages inside [p, p + bytes) for transparent huge pages, when bytes
// is at least kAdviseHugeFrom (a no-op below, and off Linux).
void advise_huge_pages(const void* p, size_t bytes) noexcept;

// Before a resize or assign to n elements of a vector with the standard allocator: when that
// needs a block of 4 MiB or more, grows the capacity as libstdc++'s resize would (to n, or
// twice the size) into a block advised before the elements move in (moved when that cannot
// throw, else copied, as the vector's own reallocation does), so the moves and the fill touch
// its whole huge pages. A throw leaves v as it was.
template <class V>
void reserve_huge(V& v, size_t n) {
  using T = typename V::value_type;
  if (v.capacity() >= n || n < kAdviseHugeFrom / sizeof(T)) return;
  const size_t twice = v.size() <= v.max_size() / 2 ? 2 * v.size() : v.max_size();
  V grown(v.get_allocator());
  grown.reserve(twice > n ? twice : n);
  advise_huge_pages(grown.data(), grown.capacity() * sizeof(T));
  if constexpr (std::is_nothrow_move_constructible_v<T> || !std::is_copy_constructible_v<T>)
    grown.insert(grown.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
  else
    grown.insert(grown.end(), v.begin(), v.end());
  v.swap(grown);
}

// std::allocator's behaviour with allocate_array's storage.
template <typename T>
struct ArrayAllocator {
  using value_type = T;
  ArrayAllocator() = default;
  template <typename U>
  ArrayAllocator(const ArrayAllocator<U>&) noexcept {}
  T* allocate(size_t n) {
    if (n > size_t(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocate_array(n * sizeof(T), alignof(T)));
  }
  void deallocate(T* p, size_t) noexcept { free_array(p); }
  // (no rebind member: DefaultInitAllocator<T> rebinds to DefaultInitAllocator<U>)
};

// Any two free each other's blocks (DefaultInitAllocators compare through their base).
template <typename T, typename U>
bool operator==(const ArrayAllocator<T>&, const ArrayAllocator<U>&) {
  return true;
}

template <typename T>
struct DefaultInitAllocator : ArrayAllocator<T> {
  DefaultInitAllocator() = default;
  template <typename U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
};

// A vector on allocate_array's storage (large ones on huge pages), values initialized as usual.
template <typename T>
using ArrayVector = std::vector<T, ArrayAllocator<T>>;

// A vector whose resize(n) leaves trivial elements uninitialized (to be filled whole).
template <typename T>
using DefaultInitVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace cgpipe
