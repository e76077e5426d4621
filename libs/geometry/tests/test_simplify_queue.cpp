// The QEM edge queue (src/simplify_edge_queue.hpp) against an ordered std::set of the same
// (cost, edge) keys under random queue / re-queue / erase / pop sequences, and its key order
// against the order of the costs themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "../src/simplify_edge_queue.hpp"
#include "cgpipe/core/rng.hpp"

namespace cgpipe::geometry::detail {
namespace {

TEST(EdgeQueue, KeysOrderByCostThenEdge) {
  Pcg32 rng(3);
  const double special[] = {0.0, -0.0, -1e-20, std::numeric_limits<double>::denorm_min(), 1e-30,
                            1.0, 3.5e38, std::numeric_limits<double>::infinity()};
  std::vector<double> costs(std::begin(special), std::end(special));
  for (int i = 0; i < 200; ++i)
    costs.push_back(std::ldexp(rng.uniform_double(), int(rng.uniform_int(-40, 40))));
  for (double a : costs)
    for (double b : costs) {
      float fa = float(a) > 0 ? float(a) : 0.0f, fb = float(b) > 0 ? float(b) : 0.0f;
      uint32_t ea = rng.next_u32() >> 1, eb = rng.next_u32() >> 1;
      bool expect = fa < fb || (fa == fb && ea < eb);
      ASSERT_EQ(EdgeQueue::key(a, ea) < EdgeQueue::key(b, eb), expect) << a << " " << b;
      ASSERT_EQ(uint32_t(EdgeQueue::key(a, ea)), ea);
    }
  // NaN costs sort as 0 rather than poisoning the order.
  EXPECT_EQ(EdgeQueue::key(std::numeric_limits<double>::quiet_NaN(), 5), EdgeQueue::key(0.0, 5));
}

TEST(EdgeQueue, PopsTheSmallestCurrentKeyLikeAnOrderedSet) {
  Pcg32 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    const uint32_t edges = 1 + rng.next_u32() % 3000;
    EdgeQueue q;
    q.resize(edges);
    std::set<uint64_t> ref;
    constexpr uint64_t kNone = ~uint64_t(0);
    std::vector<uint64_t> current(edges, kNone);  // key of each queued edge in ref
    auto random_key = [&](uint32_t e) {
      // Few distinct costs, so ties (broken by the edge index) are common.
      double cost = trial % 2 ? double(rng.next_u32() % 50) : rng.uniform_double();
      return EdgeQueue::key(cost, e);
    };
    // Bulk load of a random subset.
    for (uint32_t e = 0; e < edges; ++e)
      if (rng.next_u32() % 3 != 0) {
        uint64_t k = random_key(e);
        q.append(k);
        ref.insert(k);
        current[e] = k;
      }
    q.heapify();
    for (int op = 0; op < 20000; ++op) {
      ASSERT_EQ(q.size(), ref.size());
      uint32_t e = rng.next_u32() % edges;
      uint32_t what = rng.next_u32() % 10;
      if (what < 5) {  // queue or re-queue
        uint64_t k = random_key(e);
        q.set(k);
        if (current[e] != kNone) ref.erase(current[e]);
        ref.insert(k);
        current[e] = k;
      } else if (what < 7) {
        q.erase(e);
        if (current[e] != kNone) ref.erase(current[e]);
        current[e] = kNone;
      } else if (!ref.empty()) {
        uint32_t got = q.pop();
        uint64_t expect = *ref.begin();
        ASSERT_EQ(got, uint32_t(expect)) << "trial " << trial << " op " << op;
        ref.erase(ref.begin());
        current[got] = kNone;
      }
      ASSERT_EQ(q.contains(e), current[e] != kNone);
    }
    while (!ref.empty()) {
      ASSERT_EQ(q.pop(), uint32_t(*ref.begin()));
      ref.erase(ref.begin());
    }
    EXPECT_TRUE(q.empty());
  }
}

}  // namespace
}  // namespace cgpipe::geometry::detail
