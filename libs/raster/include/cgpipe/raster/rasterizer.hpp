// Triangle setup and scan conversion in fixed point: edge functions (Pineda, "A Parallel
// Algorithm for Polygon Rasterization", SIGGRAPH 1988) with 8 sub-pixel bits and 64-bit
// evaluation, the top-left fill rule, bounding boxes clamped to the screen; and a scanline
// rasterizer (edge intersections per scanline, spans between the active edges; Foley et
// al., CGPP 2nd ed., 3.6) computing the very same coverage with exact integer division.
//
// Conventions (SPEC.md section 1): window y points up (row 0 = bottom); pixel (i, j) has
// its center at (i + 0.5, j + 0.5); a sample is covered when inside, and a sample exactly
// on an edge belongs to the triangle for which that edge is a top edge (horizontal, the
// triangle below it: "top" = toward the top of the image file) or a left edge.
#pragma once

#include <glm/vec2.hpp>

#include <algorithm>
#include <cstdint>

namespace cgpipe::raster {

inline constexpr int kSubpixelBits = 8;
inline constexpr int32_t kSubpixelOne = 1 << kSubpixelBits;
// Window coordinates must stay within ±kMaxWindowCoord pixels (the guard band ensures it).
inline constexpr float kMaxWindowCoord = float(1 << 21);

// Window coordinate to fixed point (round to nearest 1/256 pixel, clamped to the range).
// Inline: the front end calls it twice per vertex.
inline int32_t to_fixed(float v) {
  if (!(v > -kMaxWindowCoord)) v = -kMaxWindowCoord;  // NaN goes here too
  if (v > kMaxWindowCoord) v = kMaxWindowCoord;
  // Round to nearest even as lrint does: |v·256| <= 2^29, so adding 1.5·2^52 leaves the
  // rounded integer in the low mantissa bits (needs strict IEEE: no -ffast-math here).
  constexpr double kRound = 6755399441055744.0;
  const double shifted = double(v) * kSubpixelOne + kRound;
  return int32_t(shifted - kRound);
}

// A triangle's edge functions E_i(p) = A_i·p.x + B_i·p.y + C_i over fixed-point p, where
// edge i runs from vertex i+1 to vertex i+2, positive inside; bias_i = 0 for top or left
// edges and 1 otherwise, so "E_i - bias_i >= 0" is the top-left-rule coverage test.
struct EdgeSetup {
  int32_t x[3], y[3];  // fixed-point vertices, counter-clockwise
  int64_t a[3], b[3], c[3];
  int64_t bias[3];
  int64_t area2;  // twice the signed area in fixed-point² units (> 0)
  int xmin, ymin, xmax, ymax;  // pixel bounding box (inclusive), clamped to the screen
};

// The edge functions, bias and area2 of a counter-clockwise fixed-point triangle (the box is
// left alone): setup_edges without the box, for callers that keep the box themselves.
inline void setup_edge_functions(const int32_t x[3], const int32_t y[3], EdgeSetup& e) {
  for (int i = 0; i < 3; ++i) {
    e.x[i] = x[i];
    e.y[i] = y[i];
  }
  for (int i = 0; i < 3; ++i) {
    const int j = i == 2 ? 0 : i + 1, k = i == 0 ? 2 : i - 1;  // edge i: vertex j -> vertex k
    const int64_t dx = int64_t(x[k]) - x[j], dy = int64_t(y[k]) - y[j];
    // E(p) = dx·(py - yj) - dy·(px - xj)
    e.a[i] = -dy;
    e.b[i] = dx;
    e.c[i] = dy * x[j] - dx * y[j];
    // Counter-clockwise in y-up: left edges go down (dy < 0); top edges are horizontal
    // running toward -x (the interior, on their left, is below them).
    e.bias[i] = dy < 0 || (dy == 0 && dx < 0) ? 0 : 1;
  }
  e.area2 = int64_t(x[1] - x[0]) * int64_t(y[2] - y[0]) - int64_t(y[1] - y[0]) * int64_t(x[2] - x[0]);
}

// setup_edges' pixel box (and e.x, e.y, area2) without the edge functions: false when the
// triangle is clockwise, degenerate or off the screen.
inline bool setup_box(const int32_t x[3], const int32_t y[3], int screen_w, int screen_h, EdgeSetup& e) {
  e.area2 = int64_t(x[1] - x[0]) * int64_t(y[2] - y[0]) - int64_t(y[1] - y[0]) * int64_t(x[2] - x[0]);
  if (e.area2 <= 0) return false;
  for (int i = 0; i < 3; ++i) {
    e.x[i] = x[i];
    e.y[i] = y[i];
  }
  auto lo = [](const int32_t* v) { return v[0] < v[1] ? (v[0] < v[2] ? v[0] : v[2]) : (v[1] < v[2] ? v[1] : v[2]); };
  auto hi = [](const int32_t* v) { return v[0] > v[1] ? (v[0] > v[2] ? v[0] : v[2]) : (v[1] > v[2] ? v[1] : v[2]); };
  // Pixels whose square [i, i+1) meets the fixed-point box (conservative for any sample
  // offset): an arithmetic shift is the floor division by 256.
  const int xmin = lo(x) >> kSubpixelBits, ymin = lo(y) >> kSubpixelBits;
  const int xmax = hi(x) >> kSubpixelBits, ymax = hi(y) >> kSubpixelBits;
  e.xmin = xmin > 0 ? xmin : 0;
  e.ymin = ymin > 0 ? ymin : 0;
  e.xmax = xmax < screen_w - 1 ? xmax : screen_w - 1;
  e.ymax = ymax < screen_h - 1 ? ymax : screen_h - 1;
  return e.xmin <= e.xmax && e.ymin <= e.ymax;
}

// Sets up a triangle given in fixed point. Clockwise triangles are not accepted: returns
// false for clockwise or zero-area triangles (the caller culls or swaps), or when the
// clamped box is empty. screen_w/h clamp the box to [0, w) x [0, h).
bool setup_edges(const int32_t x[3], const int32_t y[3], int screen_w, int screen_h, EdgeSetup& e);

// Shrinks e's pixel box to the pixels owning a sample inside the triangle's fixed-point
// bounding box, for samples at fixed-point offsets within [lo, hi] of their pixel (per axis;
// lo = hi = (128, 128): pixel centers). Returns false when no pixel is left: the triangle
// covers no sample (small-triangle culling). The coverage inside the box is unchanged.
inline bool tighten_to_samples(EdgeSetup& e, glm::ivec2 lo, glm::ivec2 hi) {
  // Pixel i has samples at i·256 + [lo, hi]; it can own one inside [f0, f1] when
  // i·256 + hi >= f0 and i·256 + lo <= f1, i.e. ceil((f0 - hi) / 256) <= i <= floor((f1 - lo) / 256).
  auto axis = [](int32_t f0, int32_t f1, int32_t l, int32_t h, int& imin, int& imax) {
    const int64_t first = -((-(int64_t(f0) - h)) >> kSubpixelBits);  // ceil division by 256
    const int64_t last = (int64_t(f1) - l) >> kSubpixelBits;          // floor division
    imin = int(std::max<int64_t>(imin, first));
    imax = int(std::min<int64_t>(imax, last));
  };
  axis(std::min({e.x[0], e.x[1], e.x[2]}), std::max({e.x[0], e.x[1], e.x[2]}), lo.x, hi.x, e.xmin, e.xmax);
  axis(std::min({e.y[0], e.y[1], e.y[2]}), std::max({e.y[0], e.y[1], e.y[2]}), lo.y, hi.y, e.ymin, e.ymax);
  return e.xmin <= e.xmax && e.ymin <= e.ymax;
}

// Twice the signed area (fixed point) of (x, y): > 0 counter-clockwise.
inline int64_t signed_area2(const int32_t x[3], const int32_t y[3]) {
  return int64_t(x[1] - x[0]) * int64_t(y[2] - y[0]) - int64_t(y[1] - y[0]) * int64_t(x[2] - x[0]);
}

// Triangle (0, k, k + 1) of the fan of a clipped polygon's window vertices (wx, wy), made
// counter-clockwise: its corners, which polygon vertices they are (sv), twice its area (> 0)
// and whether it was clockwise (a back face: corners 1 and 2 swapped). False when it has no
// area.
struct FanTriangle {
  int sv[3];
  int32_t x[3], y[3];
  int64_t area2;
  bool back;
};
inline bool fan_triangle(const int32_t* wx, const int32_t* wy, int k, FanTriangle& t) {
  t.sv[0] = 0, t.sv[1] = k, t.sv[2] = k + 1;
  t.x[0] = wx[0], t.x[1] = wx[k], t.x[2] = wx[k + 1];
  t.y[0] = wy[0], t.y[1] = wy[k], t.y[2] = wy[k + 1];
  t.area2 = signed_area2(t.x, t.y);
  if (t.area2 == 0) return false;
  t.back = t.area2 < 0;  // front faces are counter-clockwise in window space
  if (t.back) {
    const int s = t.sv[1];
    t.sv[1] = t.sv[2], t.sv[2] = s;
    const int32_t x = t.x[1], y = t.y[1];
    t.x[1] = t.x[2], t.y[1] = t.y[2];
    t.x[2] = x, t.y[2] = y;
    t.area2 = -t.area2;
  }
  return true;
}

// Edge-function coverage of n <= 64 consecutive samples in one row: bit k of the result is
// sample (x0 + k, y) at fixed-point offset (ox, oy) inside the pixel (ox = oy = 128 is the
// pixel center). Evaluated 4 or 8 samples at a time with AVX2 where the CPU has it.
uint64_t edge_row_mask(const EdgeSetup& e, int x0, int y, int n, int32_t ox = kSubpixelOne / 2,
                       int32_t oy = kSubpixelOne / 2);

// The scanline rasterizer's span of row y: covered samples are x in [*x_begin, *x_end)
// (empty when x_begin >= x_end), clamped to the bounding box, for the same sample offset.
void scanline_span(const EdgeSetup& e, int y, int* x_begin, int* x_end, int32_t ox = kSubpixelOne / 2,
                   int32_t oy = kSubpixelOne / 2);

// scanline_span row after row without its divisions: each edge's bound x >= -floor(R/|A|)
// (A > 0) or x <= floor(R/|A|) (A < 0), R = E at x = 0 of the row, is carried as a quotient
// and remainder that step exactly by B·256 per row (Bresenham's carry). Six divisions once,
// then additions: for triangles spanning many rows. span() gives scanline_span's result for
// the current row (starting at y0), next() moves one row up.
class SpanWalk {
 public:
  SpanWalk(const EdgeSetup& e, int y0, int32_t ox = kSubpixelOne / 2, int32_t oy = kSubpixelOne / 2);
  void span(int* x_begin, int* x_end) const {
    int64_t lo = xmin_, hi = xmax1_;
    for (int i = 0; i < 3; ++i) {
      const Edge& g = edge_[i];
      if (g.kind > 0) lo = lo > -g.q ? lo : -g.q;
      else if (g.kind < 0) hi = hi < g.q + 1 ? hi : g.q + 1;
      else if (g.q < 0) hi = lo;  // horizontal edge: R < 0 excludes the whole row
    }
    *x_begin = int(lo);
    *x_end = int(hi > lo ? hi : lo);
  }
  void next() {
    for (Edge& g : edge_) {
      if (g.kind == 0) {
        g.q += g.sq;  // horizontal: q is R itself
        continue;
      }
      g.q += g.sq;
      g.r += g.sr;
      if (g.r >= g.d) {
        g.r -= g.d;
        ++g.q;
      }
    }
  }

 private:
  struct Edge {
    int64_t q, r;    // R = q·d + r, 0 <= r < d (kind 0: q = R)
    int64_t d;       // |A|
    int64_t sq, sr;  // the per-row step B·256 = sq·d + sr, 0 <= sr < d (kind 0: sq = step)
    int kind;        // +1: A > 0 (lower bound), -1: A < 0 (upper bound), 0: A = 0
  };
  Edge edge_[3];
  int64_t xmin_, xmax1_;
};

}  // namespace cgpipe::raster
