// Parallel loops over TBB. The thread count is set once by the caller (the CLI's
// --threads) through ThreadLimit, an RAII scope; work is split into fixed chunks so that
// results written per index are the same for any thread count (ARCHITECTURE.md).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

namespace cgpipe {

// Limits TBB to `threads` workers while alive (0 = all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  std::unique_ptr<struct ThreadLimitImpl> impl_;
};

// Number of worker threads currently available.
int thread_count();

// Calls body(begin, end) once for each chunk [k·grain, min(n, (k+1)·grain)) of [0, n), in
// parallel; the chunks are the same for any thread count (grain < 1 counts as 1).
void parallel_for(int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& body);

}  // namespace cgpipe
