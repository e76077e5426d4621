// stable_counting_sort against std::stable_sort of the indices by key, for thread counts
// and sizes that give one part and several.
#include "cgpipe/core/counting_sort.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "cgpipe/core/rng.hpp"

namespace cgpipe {
namespace {

TEST(CountingSort, SameOrderAsStableSortForAnyThreadCount) {
  Pcg32 rng(7);
  for (uint32_t n : {0u, 1u, 5u, 1000u, 70000u, 300001u}) {
    for (uint32_t buckets : {1u, 3u, 1000u, 50000u}) {
      std::vector<uint32_t> key(n);
      // runs of equal keys and a skew, as vertex numbers along faces have
      for (uint32_t i = 0; i < n; ++i)
        key[i] = rng.uniform_double() < 0.5 ? uint32_t(uint64_t(i) * buckets / std::max(n, 1u)) : uint32_t(rng.uniform_int(0, buckets - 1));
      std::vector<uint32_t> want(n);
      std::iota(want.begin(), want.end(), 0u);
      std::stable_sort(want.begin(), want.end(), [&](uint32_t a, uint32_t b) { return key[a] < key[b]; });
      std::vector<uint32_t> want_offsets(buckets + 1, 0);
      for (uint32_t k : key) ++want_offsets[k + 1];
      for (uint32_t k = 0; k < buckets; ++k) want_offsets[k + 1] += want_offsets[k];
      for (int threads : {1, 2, 3, 8}) {
        ThreadLimit limit(threads);
        std::vector<uint32_t> got(n, ~0u), offsets;
        std::vector<int> emitted(n, 0);
        stable_counting_sort(n, buckets, offsets, [&](uint32_t i) { return key[i]; },
                             [&](uint32_t i, uint32_t at) {
                               got[at] = i;
                               ++emitted[i];  // each i once (distinct i never race)
                             });
        ASSERT_EQ(got, want) << n << " " << buckets << " " << threads;
        ASSERT_EQ(offsets, want_offsets) << n << " " << buckets << " " << threads;
        ASSERT_TRUE(std::all_of(emitted.begin(), emitted.end(), [](int c) { return c == 1; }));
      }
    }
  }
}

}  // namespace
}  // namespace cgpipe
