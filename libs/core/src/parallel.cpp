#include "cgpipe/core/parallel.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>

#include <optional>

namespace cgpipe {

struct ThreadLimitImpl {
  std::optional<tbb::global_control> control;
};

ThreadLimit::ThreadLimit(int threads) : impl_(std::make_unique<ThreadLimitImpl>()) {
  if (threads > 0)
    impl_->control.emplace(tbb::global_control::max_allowed_parallelism, size_t(threads));
}
ThreadLimit::~ThreadLimit() = default;

int thread_count() {
  return int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

void parallel_for(int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& body) {
  if (n <= 0) return;
  if (grain < 1) grain = 1;
  // Fixed chunks [k·grain, (k+1)·grain): the same boundaries for any thread count, and no
  // chunk longer than grain even when running serially.
  int64_t chunks = (n - 1) / grain + 1;
  auto chunk = [&](int64_t k) { body(k * grain, k + 1 == chunks ? n : (k + 1) * grain); };
  if (chunks == 1 || thread_count() <= 1) {
    for (int64_t k = 0; k < chunks; ++k) chunk(k);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, chunks, 1),
                    [&](const tbb::blocked_range<int64_t>& r) {
                      for (int64_t k = r.begin(); k < r.end(); ++k) chunk(k);
                    },
                    tbb::simple_partitioner());
}

}  // namespace cgpipe
