// PCG32 against O'Neill's reference output, determinism, jump-ahead against stepping, and
// chi-square uniformity of floats, doubles, bounded integers and split streams.
#include "cgpipe/core/rng.hpp"

#include <gtest/gtest.h>

#include <array>
#include <set>
#include <vector>

#include "test_util.hpp"

namespace cgpipe {
namespace {

TEST(Rng, MatchesTheReferenceImplementation) {
  // pcg32-demo from pcg-c-basic: pcg32_srandom_r(&rng, 42, 54), first six outputs.
  Pcg32 rng(42, 54);
  const uint32_t want[] = {0xa15c02b7, 0x7b47f409, 0xba1d3330,
                           0x83d2f293, 0xbfa4784b, 0xcbed606e};
  for (uint32_t w : want) EXPECT_EQ(rng.next_u32(), w);
}

TEST(Rng, DeterministicAndSeedDependent) {
  Pcg32 a(123, 4), b(123, 4), c(124, 4), d(123, 5);
  int same_c = 0, same_d = 0;
  for (int i = 0; i < 1000; ++i) {
    uint32_t x = a.next_u32();
    ASSERT_EQ(x, b.next_u32());
    same_c += x == c.next_u32();
    same_d += x == d.next_u32();
  }
  EXPECT_LT(same_c, 3);
  EXPECT_LT(same_d, 3);
  EXPECT_TRUE(a == b);
}

TEST(Rng, AdvanceMatchesStepping) {
  for (uint64_t delta : {0ull, 1ull, 2ull, 7ull, 1000ull, 65537ull}) {
    Pcg32 stepped(99, 3), jumped(99, 3);
    for (uint64_t i = 0; i < delta; ++i) stepped.next_u32();
    jumped.advance(delta);
    EXPECT_TRUE(stepped == jumped) << delta;
    EXPECT_EQ(stepped.next_u32(), jumped.next_u32());
  }
  // Backwards: 2^64 - k steps is k steps back.
  Pcg32 r(5, 6);
  Pcg32 start = r;
  for (int i = 0; i < 500; ++i) r.next_u32();
  r.advance(0 - uint64_t(500));
  EXPECT_TRUE(r == start);
}

TEST(Rng, UniformFloatAndDoubleAreUniformInUnitInterval) {
  Pcg32 rng(2024, 7);
  constexpr int kBins = 100, kN = 1000000;
  std::array<int, kBins> f{}, d{};
  for (int i = 0; i < kN; ++i) {
    float x = rng.uniform_float();
    double y = rng.uniform_double();
    ASSERT_TRUE(x >= 0 && x < 1);
    ASSERT_TRUE(y >= 0 && y < 1);
    ++f[size_t(x * kBins)];
    ++d[size_t(y * kBins)];
  }
  EXPECT_LT(test::chi2_uniform(f, kN), test::chi2_bound(kBins - 1));
  EXPECT_LT(test::chi2_uniform(d, kN), test::chi2_bound(kBins - 1));
  // The test can fail: a stream with a 20% density slope is rejected.
  std::array<int, kBins> biased{};
  for (int i = 0; i < kN; ++i) {
    double x = rng.uniform_double();
    ++biased[size_t(x * (1 + 0.2 * x) / 1.2 * kBins)];
  }
  EXPECT_GT(test::chi2_uniform(biased, kN), test::chi2_bound(kBins - 1));
}

TEST(Rng, UniformIntIsUnbiased) {
  Pcg32 rng(77, 1);
  for (auto [lo, hi] : std::vector<std::pair<int64_t, int64_t>>{{0, 0}, {-3, 7}, {1, 6}, {0, 96}, {-1000, 1000}}) {
    int64_t n = hi - lo + 1;
    std::vector<int> counts(size_t(n), 0);
    int draws = int(20000 * n);
    if (draws > 2000000) draws = 2000000;
    for (int i = 0; i < draws; ++i) {
      int64_t x = rng.uniform_int(lo, hi);
      ASSERT_GE(x, lo);
      ASSERT_LE(x, hi);
      ++counts[size_t(x - lo)];
    }
    if (n > 1) {
      EXPECT_LT(test::chi2_uniform(counts, draws), test::chi2_bound(int(n - 1))) << lo << " " << hi;
    }
  }
  // A range of 3·2^30: plain modulo would make the lowest third twice as likely as the
  // others. Count thirds.
  constexpr int64_t kRange = int64_t(3) << 30;
  std::array<int, 3> thirds{};
  constexpr int kN = 300000;
  for (int i = 0; i < kN; ++i) ++thirds[size_t(rng.uniform_int(0, kRange - 1) >> 30)];
  EXPECT_LT(test::chi2_uniform(thirds, kN), test::chi2_bound(2));
  // The same for 64-bit ranges: 3·2^62.
  std::array<int, 3> thirds64{};
  for (int i = 0; i < kN; ++i) {
    const int64_t hi = int64_t(uint64_t(INT64_MIN) + (uint64_t(3) << 62) - 1);
    uint64_t x = uint64_t(rng.uniform_int(INT64_MIN, hi)) - uint64_t(INT64_MIN);
    ++thirds64[size_t(x >> 62)];
  }
  EXPECT_LT(test::chi2_uniform(thirds64, kN), test::chi2_bound(2));
  // The full ranges work and cover both halves.
  int neg = 0;
  for (int i = 0; i < 10000; ++i) neg += rng.uniform_int(INT64_MIN, INT64_MAX) < 0;
  EXPECT_NEAR(neg, 5000, 300);
  int64_t lo32 = 0;
  for (int i = 0; i < 10000; ++i) lo32 += rng.uniform_int(0, 0xFFFFFFFFll) < 0x80000000ll;
  EXPECT_NEAR(double(lo32), 5000, 300);
}

TEST(Rng, SplitStreamsAreDeterministicAndIndependent) {
  Pcg32 base(31337, 0);
  Pcg32 copy = base;
  Pcg32 s3 = base.split(3);
  EXPECT_TRUE(base == copy);  // split does not advance
  EXPECT_TRUE(base.split(3) == s3);
  // The first draw of each of many split streams is uniform and they are all distinct.
  constexpr int kStreams = 100000, kBins = 64;
  std::array<int, kBins> bins{};
  std::set<uint32_t> firsts;
  for (int i = 0; i < kStreams; ++i) {
    uint32_t x = base.split(uint64_t(i)).next_u32();
    firsts.insert(x);
    ++bins[x >> 26];
  }
  EXPECT_GT(firsts.size(), size_t(kStreams - 5));  // birthday collisions ~1
  EXPECT_LT(test::chi2_uniform(bins, kStreams), test::chi2_bound(kBins - 1));
  // Neighbouring streams are uncorrelated: Pearson correlation of 100000 paired draws.
  Pcg32 a = base.split(10), b = base.split(11);
  double sa = 0, sb = 0, sab = 0, saa = 0, sbb = 0;
  constexpr int kN = 100000;
  for (int i = 0; i < kN; ++i) {
    double x = a.uniform_double() - 0.5, y = b.uniform_double() - 0.5;
    sa += x, sb += y, sab += x * y, saa += x * x, sbb += y * y;
  }
  double cov = sab / kN - sa / kN * sb / kN;
  double corr = cov / std::sqrt((saa / kN - sa * sa / kN / kN) * (sbb / kN - sb * sb / kN / kN));
  EXPECT_LT(std::abs(corr), 5 / std::sqrt(double(kN)));
}

}  // namespace
}  // namespace cgpipe
