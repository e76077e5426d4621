// Fixed-point triangle setup, edge-function row masks (SIMD) and scanline spans; see
// rasterizer.hpp. Coordinates are bounded by 2^29 in fixed point, so edge coefficients fit
// in 31 bits and every E_i value in 63 bits: all of it is exact integer arithmetic.
#include "cgpipe/raster/rasterizer.hpp"

#include <algorithm>
#include <cmath>

namespace cgpipe::raster {

bool setup_edges(const int32_t x[3], const int32_t y[3], int screen_w, int screen_h, EdgeSetup& e) {
  if (!setup_box(x, y, screen_w, screen_h, e)) return false;
  setup_edge_functions(x, y, e);
  return true;
}

namespace {

typedef int64_t I64x4 __attribute__((vector_size(32)));

inline int64_t edge_at(const EdgeSetup& e, int i, int64_t px, int64_t py) {
  return e.a[i] * px + e.b[i] * py + e.c[i] - e.bias[i];
}

}  // namespace

// Function multiversioning: the AVX2 clone evaluates the three edge functions of four
// samples per vector operation; the default clone is the same code for SSE2 / scalar.
__attribute__((target_clones("avx2", "default")))
uint64_t edge_row_mask(const EdgeSetup& e, int x0, int y, int n, int32_t ox, int32_t oy) {
  const int64_t px = int64_t(x0) * kSubpixelOne + ox;
  const int64_t py = int64_t(y) * kSubpixelOne + oy;
  uint64_t mask = 0;
  I64x4 e0, e1, e2;
  const I64x4 lane = {0, 1, 2, 3};
  const int64_t s0 = e.a[0] * kSubpixelOne, s1 = e.a[1] * kSubpixelOne, s2 = e.a[2] * kSubpixelOne;
  e0 = edge_at(e, 0, px, py) + lane * s0;
  e1 = edge_at(e, 1, px, py) + lane * s1;
  e2 = edge_at(e, 2, px, py) + lane * s2;
  for (int k = 0; k < n; k += 4) {
    I64x4 inside = (e0 | e1 | e2) >= 0;  // all three non-negative <=> sign bit of the OR clear
    uint64_t bits = uint64_t(inside[0] & 1) | uint64_t(inside[1] & 2) | uint64_t(inside[2] & 4) |
                    uint64_t(inside[3] & 8);
    mask |= bits << k;
    e0 += 4 * s0;
    e1 += 4 * s1;
    e2 += 4 * s2;
  }
  return n >= 64 ? mask : mask & ((uint64_t(1) << n) - 1);
}

void scanline_span(const EdgeSetup& e, int y, int* x_begin, int* x_end, int32_t ox, int32_t oy) {
  // Each edge is one inequality a·px + (b·py + c - bias) >= 0 in px = x·256 + ox; with
  // a > 0 it bounds x from below (a left edge of the span), a < 0 from above, a = 0 it
  // holds for the whole scanline or not at all. Exact in 64-bit integers (all terms below 2^62).
  const int64_t py = int64_t(y) * kSubpixelOne + oy;
  int64_t lo = e.xmin, hi = e.xmax + 1;  // [lo, hi)
  for (int i = 0; i < 3; ++i) {
    int64_t r = int64_t(e.b[i]) * py + e.c[i] - e.bias[i] + int64_t(e.a[i]) * ox;  // at x = 0
    int64_t a = int64_t(e.a[i]) * kSubpixelOne;  // per pixel step
    if (a == 0) {
      if (r < 0) hi = lo;
    } else if (a > 0) {
      // a·x + r >= 0  <=>  x >= ceil(-r / a)
      int64_t num = -r;
      int64_t q = num / a;
      if (q * a < num) ++q;  // ceil for positive divisor
      lo = std::max(lo, q);
    } else {
      // a·x + r >= 0  <=>  x <= floor(r / -a)
      int64_t d = -a;
      int64_t q = r / d;
      if (q * d > r) --q;  // floor
      hi = std::min(hi, q + 1);
    }
  }
  *x_begin = int(lo);
  *x_end = int(std::max(lo, hi));
}

SpanWalk::SpanWalk(const EdgeSetup& e, int y0, int32_t ox, int32_t oy) : xmin_(e.xmin), xmax1_(int64_t(e.xmax) + 1) {
  // floor division with a non-negative remainder (d > 0)
  auto floor_div = [](int64_t n, int64_t d, int64_t& q, int64_t& r) {
    q = n / d;
    if (q * d > n) --q;
    r = n - q * d;
  };
  const int64_t py = int64_t(y0) * kSubpixelOne + oy;
  for (int i = 0; i < 3; ++i) {
    Edge& g = edge_[i];
    const int64_t R = int64_t(e.b[i]) * py + e.c[i] - e.bias[i] + int64_t(e.a[i]) * ox;  // scanline_span's r
    const int64_t A = int64_t(e.a[i]) * kSubpixelOne, S = int64_t(e.b[i]) * kSubpixelOne;
    g.kind = A > 0 ? 1 : A < 0 ? -1 : 0;
    if (g.kind == 0) {
      g.q = R, g.sq = S, g.r = 0, g.sr = 0, g.d = 1;
      continue;
    }
    g.d = A > 0 ? A : -A;
    floor_div(R, g.d, g.q, g.r);
    floor_div(S, g.d, g.sq, g.sr);
  }
}

}  // namespace cgpipe::raster
