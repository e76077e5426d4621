// parallel_for covers every index exactly once, in chunks no longer than the grain whose
// boundaries do not depend on the thread count.
#include "cgpipe/core/parallel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <vector>

namespace cgpipe {
namespace {

std::vector<std::pair<int64_t, int64_t>> chunks_of(int64_t n, int64_t grain, std::vector<int>& hits) {
  std::vector<std::pair<int64_t, int64_t>> chunks;
  std::mutex m;
  std::vector<std::atomic<int>> counts(size_t(std::max<int64_t>(n, 0)));
  parallel_for(n, grain, [&](int64_t b, int64_t e) {
    {
      std::lock_guard lock(m);
      chunks.emplace_back(b, e);
    }
    for (int64_t i = b; i < e; ++i) counts[size_t(i)].fetch_add(1, std::memory_order_relaxed);
  });
  hits.assign(counts.size(), 0);
  for (size_t i = 0; i < counts.size(); ++i) hits[i] = counts[i].load();
  std::sort(chunks.begin(), chunks.end());
  return chunks;
}

TEST(Parallel, EveryIndexExactlyOnceForAnyGrainAndThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    ThreadLimit limit(threads);
    for (int64_t n : {0, 1, 2, 7, 64, 1000, 4097}) {
      for (int64_t grain : {-3, 0, 1, 2, 3, 16, 1000, 5000}) {
        std::vector<int> hits;
        auto chunks = chunks_of(n, grain, hits);
        for (int64_t i = 0; i < n; ++i) ASSERT_EQ(hits[size_t(i)], 1) << n << " " << grain << " " << i;
        // Fixed chunks: [k g, min(n, (k+1) g)).
        int64_t g = std::max<int64_t>(grain, 1);
        ASSERT_EQ(int64_t(chunks.size()), n == 0 ? 0 : (n - 1) / g + 1);
        for (size_t k = 0; k < chunks.size(); ++k) {
          ASSERT_EQ(chunks[k].first, int64_t(k) * g);
          ASSERT_EQ(chunks[k].second, std::min(n, int64_t(k + 1) * g));
        }
      }
    }
  }
}

TEST(Parallel, ThreadLimitIsScoped) {
  int before = thread_count();
  {
    ThreadLimit one(1);
    EXPECT_EQ(thread_count(), 1);
  }
  EXPECT_EQ(thread_count(), before);
}

}  // namespace
}  // namespace cgpipe
