// Large-array storage: allocate_array's alignment and usable size, the allocators' overflow
// checks, and reserve_huge's growth (contents kept, capacity at least asked, amortized like
// push_back's own).
#include "cgpipe/core/default_init.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <new>
#include <numeric>
#include <vector>

namespace cgpipe {
namespace {

constexpr size_t kMiB = size_t(1) << 20;

TEST(AllocateArray, AlignedAndWholeForAllSizes) {
  for (size_t bytes : {size_t(0), size_t(1), size_t(100), kMiB - 1, kMiB, 5 * kMiB + 3}) {
    for (size_t align : {size_t(1), size_t(16), size_t(64), size_t(4096)}) {
      auto* p = static_cast<unsigned char*>(allocate_array(bytes, align));
      ASSERT_NE(p, nullptr);
      const uintptr_t at = reinterpret_cast<uintptr_t>(p);
      EXPECT_EQ(at % std::max<size_t>(align, alignof(std::max_align_t)), 0u) << bytes << " " << align;
      if (bytes >= kMiB) {
        EXPECT_EQ(at % (2 * kMiB), 0u) << bytes;  // whole huge pages
      }
      for (size_t i = 0; i < bytes; ++i) p[i] = static_cast<unsigned char>(i * 7 + 1);
      bool same = true;
      for (size_t i = 0; i < bytes; ++i) same &= p[i] == static_cast<unsigned char>(i * 7 + 1);
      EXPECT_TRUE(same) << bytes;
      free_array(p);
    }
  }
  free_array(nullptr);  // like free
}

// A type whose move may throw: counts its moves.
struct MayThrowOnMove {
  inline static int moves = 0;
  int x = 0;
  MayThrowOnMove() = default;
  explicit MayThrowOnMove(int v) : x(v) {}
  MayThrowOnMove(const MayThrowOnMove&) = default;
  MayThrowOnMove(MayThrowOnMove&& o) noexcept(false) : x(o.x) { ++moves; }
  MayThrowOnMove& operator=(const MayThrowOnMove&) = default;
  MayThrowOnMove& operator=(MayThrowOnMove&& o) noexcept(false) {
    x = o.x;
    ++moves;
    return *this;
  }
};

TEST(ReserveHuge, CopiesWhatMayThrowOnMove) {
  // Copied into the grown block, as std::vector's own reallocation does (a throw mid-way then
  // leaves the source whole), with the same values.
  std::vector<MayThrowOnMove> v;
  v.reserve(100);
  for (int i = 0; i < 100; ++i) v.emplace_back(i);
  MayThrowOnMove::moves = 0;
  reserve_huge(v, 2 * kMiB);
  EXPECT_EQ(MayThrowOnMove::moves, 0);
  ASSERT_GE(v.capacity(), 2 * kMiB);
  ASSERT_EQ(v.size(), 100u);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(v[size_t(i)].x, i);
}

TEST(AllocateArray, OverflowsAreBadAlloc) {
  EXPECT_THROW(allocate_array(size_t(-1) - 10, 64), std::bad_alloc);
  ArrayAllocator<uint64_t> a;
  EXPECT_THROW(a.allocate(size_t(-1) / 4), std::bad_array_new_length);
  DefaultInitAllocator<uint64_t> d;
  EXPECT_THROW(d.allocate(size_t(-1) / 4), std::bad_array_new_length);
}

TEST(AllocateArray, VectorsInitializeAsStdVector) {
  ArrayVector<int> v(3 * kMiB / sizeof(int), 7);
  EXPECT_EQ(std::count(v.begin(), v.end(), 7), std::ptrdiff_t(v.size()));
  // Shrunk and grown again within its capacity: the 7s left in the block must be overwritten
  // (fresh pages would read 0 even without initialization).
  v.resize(v.size() - 5);
  v.resize(v.size() + 5);
  EXPECT_EQ(std::count(v.end() - 5, v.end(), 0), 5);
  EXPECT_TRUE(ArrayAllocator<int>() == ArrayAllocator<double>());
  EXPECT_TRUE(DefaultInitAllocator<int>() == DefaultInitAllocator<char>());
  DefaultInitVector<int> d(10, 3);  // an explicit value still initializes
  EXPECT_EQ(std::count(d.begin(), d.end(), 3), 10);
}

TEST(ReserveHuge, KeepsContentsAndGrowsGeometrically) {
  // Below 4 MiB nothing changes.
  std::vector<uint64_t> small(10, 5);
  const size_t small_cap = small.capacity();
  reserve_huge(small, 1000);
  EXPECT_EQ(small.capacity(), small_cap);
  EXPECT_EQ(small, std::vector<uint64_t>(10, 5));

  std::vector<uint64_t> v(1000);
  std::iota(v.begin(), v.end(), uint64_t(0));
  const size_t n = 3 * kMiB;  // 24 MiB of elements
  reserve_huge(v, n);
  EXPECT_GE(v.capacity(), n);
  ASSERT_EQ(v.size(), 1000u);
  for (size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], i);

  // One element at a time (as a pusher that calls it before each push_back): amortized.
  std::vector<uint32_t> w;
  int reallocations = 0;
  const uint32_t* data = nullptr;
  for (uint32_t i = 0; i < 4 * kMiB; ++i) {
    reserve_huge(w, w.size() + 1);
    w.push_back(i);
    if (w.data() != data) ++reallocations, data = w.data();
  }
  EXPECT_LE(reallocations, 40);
  bool in_order = true;
  for (uint32_t i = 0; i < w.size(); ++i) in_order &= w[i] == i;
  EXPECT_TRUE(in_order);
}

}  // namespace
}  // namespace cgpipe
