// PCG32 (XSH RR output, 64-bit LCG state): a small, fast, seeded and deterministic random
// generator. O'Neill, "PCG: A Family of Simple Fast Space-Efficient Statistically Good
// Algorithms for Random Number Generation" (HMC-CS-2014-0905), and pcg-random.org.
#pragma once

#include <cstdint>

#include "cgpipe/core/check.hpp"

namespace cgpipe {

class Pcg32 {
 public:
  // O'Neill's pcg32_srandom(seed, stream): the stream selects one of 2^63 sequences.
  explicit Pcg32(uint64_t seed, uint64_t stream = 0) {
    inc_ = (stream << 1) | 1;
    state_ = 0;
    next_u32();
    state_ += seed;
    next_u32();
  }

  uint32_t next_u32() {
    uint64_t old = state_;
    state_ = old * kMultiplier + inc_;
    uint32_t xorshifted = uint32_t(((old >> 18) ^ old) >> 27);
    uint32_t rot = uint32_t(old >> 59);
    return (xorshifted >> rot) | (xorshifted << ((0u - rot) & 31));
  }
  uint64_t next_u64() {
    uint64_t hi = next_u32();
    return (hi << 32) | next_u32();
  }

  // Uniform in [0, 1): 24 (float) or 53 (double) random bits, so 1 is never returned.
  float uniform_float() { return float(next_u32() >> 8) * 0x1p-24f; }
  double uniform_double() { return double(next_u64() >> 11) * 0x1p-53; }

  // Uniform integer in [lo, hi] (lo <= hi), without modulo bias: draws below
  // 2^k mod range are rejected, so every value has exactly the same number of preimages.
  int64_t uniform_int(int64_t lo, int64_t hi) {
    CGPIPE_CHECK(lo <= hi);
    uint64_t span = uint64_t(hi) - uint64_t(lo);  // range - 1, no overflow
    uint64_t r;
    if (span < 0xFFFFFFFFull) {
      uint32_t range = uint32_t(span) + 1;
      uint32_t threshold = (0u - range) % range;  // 2^32 mod range
      uint32_t x;
      do x = next_u32();
      while (x < threshold);
      r = x % range;
    } else if (span == 0xFFFFFFFFull) {
      r = next_u32();
    } else if (span == ~uint64_t(0)) {
      r = next_u64();
    } else {
      uint64_t range = span + 1;
      uint64_t threshold = (0 - range) % range;  // 2^64 mod range
      uint64_t x;
      do x = next_u64();
      while (x < threshold);
      r = x % range;
    }
    return int64_t(uint64_t(lo) + r);
  }

  // Moves `delta` steps ahead (or back, as delta = 2^64 - k) in O(log delta), Brown's
  // "Random Number Generation with Arbitrary Stride" as in O'Neill's pcg32_advance.
  void advance(uint64_t delta) {
    uint64_t mult = kMultiplier, plus = inc_, acc_mult = 1, acc_plus = 0;
    while (delta > 0) {
      if (delta & 1) {
        acc_mult *= mult;
        acc_plus = acc_plus * mult + plus;
      }
      plus = (mult + 1) * plus;
      mult *= mult;
      delta >>= 1;
    }
    state_ = acc_mult * state_ + acc_plus;
  }

  // An independent generator for sub-task `index` (a tile, a row, a thread's share),
  // derived from this generator's current state without advancing it, so parallel code
  // gets the same streams whatever the thread count. Seed and stream are both hashed
  // (SplitMix64) from (state, stream, index), so neighbouring indices are unrelated.
  Pcg32 split(uint64_t index) const {
    uint64_t a = mix(state_ ^ mix(index + 0x9E3779B97F4A7C15ull));
    uint64_t b = mix(inc_ ^ mix(~index));
    return Pcg32(a, b);
  }

  bool operator==(const Pcg32&) const = default;

 private:
  static constexpr uint64_t kMultiplier = 6364136223846793005ull;
  static uint64_t mix(uint64_t z) {  // SplitMix64 finalizer (Steele, Lea, Flood 2014)
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  uint64_t state_ = 0;
  uint64_t inc_ = 1;
};

}  // namespace cgpipe
