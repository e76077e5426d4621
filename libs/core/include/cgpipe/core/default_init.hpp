// DefaultInitAllocator: std::allocator, except that a value-less construct default-
// initializes, so a vector of trivial elements grown by resize() is left uninitialized instead
// of zero-filled (for arrays that parallel loops fill: no serial memset, and their pages are
// first touched by the threads that fill them).
#pragma once

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

namespace cgpipe {

template <typename T>
struct DefaultInitAllocator {
  using value_type = T;
  DefaultInitAllocator() = default;
  template <typename U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
  T* allocate(size_t n) { return std::allocator<T>{}.allocate(n); }
  void deallocate(T* p, size_t n) noexcept { std::allocator<T>{}.deallocate(p, n); }
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  friend bool operator==(const DefaultInitAllocator&, const DefaultInitAllocator&) { return true; }
};

// A vector whose resize(n) leaves trivial elements uninitialized (to be filled whole).
template <typename T>
using DefaultInitVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace cgpipe
