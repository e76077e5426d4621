// DDA, Bresenham and Xiaolin Wu lines. Each integer algorithm walks its major axis in the
// (u = major, v = minor) frame; the visible step range is found first (the minor offset is a
// monotone closed form of the step number, so a binary search over it is exact), then only
// those steps are walked with the textbook incremental update.
#include "cgpipe/raster2d/line.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "cgpipe/core/check.hpp"
#include "int_math.hpp"

namespace cgpipe::raster2d {
namespace {

using detail::ceil_div;
using detail::floor_div;
using detail::i128;

bool in_range(IPoint p) {
  return p.x >= -kMaxCoord && p.x <= kMaxCoord && p.y >= -kMaxCoord && p.y <= kMaxCoord;
}

// The line in its major/minor frame: u = u0 + k, v = v0 + off(k) for k = 0..n, where off is
// non-decreasing (sv = +1) or non-increasing (sv = -1) in k.
struct Frame {
  bool steep;
  int64_t u0, v0, n;
  int64_t umin, umax, vmin, vmax;
};

// Smallest k in [lo, hi + 1] with pred(k) true, for a predicate that is false then true.
template <typename Pred>
int64_t first_true(int64_t lo, int64_t hi, Pred pred) {
  int64_t a = lo, b = hi + 1;
  while (a < b) {
    int64_t m = a + (b - a) / 2;
    if (pred(m)) b = m;
    else a = m + 1;
  }
  return a;
}

// The step range [k_lo, k_hi] whose minor coordinate v(k) lies in [vmin, vmax], given v(k)
// monotone (increasing when rising) over the u-visible range [lo, hi].
template <typename V>
std::pair<int64_t, int64_t> visible_steps(int64_t lo, int64_t hi, bool rising, const Frame& f, V v) {
  if (lo > hi) return {1, 0};
  if (rising) {
    int64_t a = first_true(lo, hi, [&](int64_t k) { return v(k) >= f.vmin; });
    int64_t b = first_true(lo, hi, [&](int64_t k) { return v(k) > f.vmax; }) - 1;
    return {a, b};
  }
  int64_t a = first_true(lo, hi, [&](int64_t k) { return v(k) <= f.vmax; });
  int64_t b = first_true(lo, hi, [&](int64_t k) { return v(k) < f.vmin; }) - 1;
  return {a, b};
}

Frame make_frame(bool steep, int64_t u0, int64_t v0, int64_t n, const Bounds& b) {
  Frame f{steep, u0, v0, n, 0, 0, 0, 0};
  f.umin = steep ? b.ymin : b.xmin;
  f.umax = steep ? b.ymax : b.xmax;
  f.vmin = steep ? b.xmin : b.ymin;
  f.vmax = steep ? b.xmax : b.ymax;
  return f;
}

inline void emit(const Frame& f, int64_t u, int64_t v, PixelFn plot) {
  if (f.steep) plot(int(v), int(u));
  else plot(int(u), int(v));
}

}  // namespace

void bresenham_line(IPoint p0, IPoint p1, const Bounds& bounds, PixelFn plot) {
  CGPIPE_CHECK(in_range(p0) && in_range(p1));
  if (bounds.empty()) return;
  int64_t dx = p1.x - p0.x, dy = p1.y - p0.y;
  bool steep = std::llabs(dy) > std::llabs(dx);
  // Trace from the endpoint of smaller x (smaller y when steep): order independence.
  if (steep ? p0.y > p1.y : p0.x > p1.x) std::swap(p0, p1);
  int64_t u0 = steep ? p0.y : p0.x, u1 = steep ? p1.y : p1.x;
  int64_t v0 = steep ? p0.x : p0.y, v1 = steep ? p1.x : p1.y;
  int64_t dmaj = u1 - u0, dmin = std::llabs(v1 - v0), sv = v1 >= v0 ? 1 : -1;
  Frame f = make_frame(steep, u0, v0, dmaj, bounds);
  if (dmaj == 0) {  // zero length: one pixel
    if (bounds.contains(p0.x, p0.y)) plot(int(p0.x), int(p0.y));
    return;
  }
  // Minor offset after k steps, the closed form of the decision sequence.
  auto off = [&](int64_t k) { return int64_t(floor_div(i128(2) * k * dmin + dmaj, i128(2) * dmaj)); };
  int64_t lo = std::max<int64_t>(0, f.umin - u0), hi = std::min<int64_t>(dmaj, f.umax - u0);
  auto [k0, k1] = visible_steps(lo, hi, sv > 0, f, [&](int64_t k) { return v0 + sv * off(k); });
  if (k0 > k1) return;
  int64_t o = off(k0);
  // Decision variable before choosing step k0 + 1: d = 2(k+1)·dmin − (2·off + 1)·dmaj.
  int64_t d = int64_t(i128(2) * (k0 + 1) * dmin - i128(2 * o + 1) * dmaj);
  int64_t v = v0 + sv * o;
  const int64_t inc_e = 2 * dmin, inc_ne = 2 * dmin - 2 * dmaj;
  for (int64_t k = k0; k <= k1; ++k) {
    if (v >= f.vmin && v <= f.vmax) emit(f, u0 + k, v, plot);
    if (d >= 0) {
      v += sv;
      d += inc_ne;
    } else {
      d += inc_e;
    }
  }
}

void dda_line(IPoint p0, IPoint p1, const Bounds& bounds, PixelFn plot) {
  CGPIPE_CHECK(in_range(p0) && in_range(p1));
  if (bounds.empty()) return;
  int64_t dx = p1.x - p0.x, dy = p1.y - p0.y;
  int64_t steps = std::max(std::llabs(dx), std::llabs(dy));
  if (steps == 0) {
    if (bounds.contains(p0.x, p0.y)) plot(int(p0.x), int(p0.y));
    return;
  }
  bool steep = std::llabs(dy) > std::llabs(dx);
  // Walk the major axis in increasing direction; the set of points P0 + i·(P1 − P0)/steps
  // is symmetric in the endpoints, so swapping them changes nothing.
  if (steep ? dy < 0 : dx < 0) {
    std::swap(p0, p1);
    dx = -dx;
    dy = -dy;
  }
  int64_t u0 = steep ? p0.y : p0.x, v0 = steep ? p0.x : p0.y;
  int64_t dv = steep ? dx : dy;  // signed minor delta, |dv| <= steps
  Frame f = make_frame(steep, u0, v0, steps, bounds);
  // v(i) = v0 + floor((2·i·dv + steps) / (2·steps)): the minor coordinate rounded floor(v + 0.5).
  const i128 den = i128(2) * steps;
  auto vat = [&](int64_t i) { return v0 + int64_t(floor_div(i128(2) * i * dv + steps, den)); };
  int64_t lo = std::max<int64_t>(0, f.umin - u0), hi = std::min<int64_t>(steps, f.umax - u0);
  auto [i0, i1] = visible_steps(lo, hi, dv >= 0, f, vat);
  if (i0 > i1) return;
  // Exact DDA: the minor coordinate is q + r / den with 0 <= r < den; each step adds the
  // increment dv/steps = 2·dv / den (one carry at most, since |2·dv| <= den).
  i128 num = i128(2) * i0 * dv + steps;
  int64_t q = int64_t(floor_div(num, den));
  int64_t r = int64_t(num - i128(q) * den);
  const int64_t inc = 2 * dv, den64 = int64_t(den);
  for (int64_t i = i0; i <= i1; ++i) {
    int64_t v = v0 + q;
    if (v >= f.vmin && v <= f.vmax) emit(f, u0 + i, v, plot);
    r += inc;
    if (r >= den64) {
      r -= den64;
      ++q;
    } else if (r < 0) {
      r += den64;
      --q;
    }
  }
}

void wu_line(double x0, double y0, double x1, double y1, const Bounds& bounds, CoverageFn plot) {
  const double lim = double(kMaxCoord);
  CGPIPE_CHECK(std::fabs(x0) <= lim && std::fabs(y0) <= lim && std::fabs(x1) <= lim &&
               std::fabs(y1) <= lim);
  if (bounds.empty()) return;
  bool steep = std::fabs(y1 - y0) > std::fabs(x1 - x0);
  if (steep) {
    std::swap(x0, y0);
    std::swap(x1, y1);
  }
  if (x0 > x1) {
    std::swap(x0, x1);
    std::swap(y0, y1);
  }
  Frame f = make_frame(steep, 0, 0, 0, bounds);
  auto put = [&](int64_t u, int64_t v, double c) {
    if (c > 0 && u >= f.umin && u <= f.umax && v >= f.vmin && v <= f.vmax) {
      if (steep) plot(int(v), int(u), float(c));
      else plot(int(u), int(v), float(c));
    }
  };
  auto fpart = [](double v) { return v - std::floor(v); };
  const double dx = x1 - x0, dy = y1 - y0;
  const double g = dx == 0 ? 1.0 : dy / dx;
  // First endpoint.
  const double xe0 = std::floor(x0 + 0.5);
  const double ye0 = y0 + g * (xe0 - x0);
  const double gap0 = 1 - fpart(x0 + 0.5);
  const int64_t xp0 = int64_t(xe0);
  put(xp0, int64_t(std::floor(ye0)), (1 - fpart(ye0)) * gap0);
  put(xp0, int64_t(std::floor(ye0)) + 1, fpart(ye0) * gap0);
  // Second endpoint.
  const double xe1 = std::floor(x1 + 0.5);
  const double ye1 = y1 + g * (xe1 - x1);
  const double gap1 = fpart(x1 + 0.5);
  const int64_t xp1 = int64_t(xe1);
  put(xp1, int64_t(std::floor(ye1)), (1 - fpart(ye1)) * gap1);
  put(xp1, int64_t(std::floor(ye1)) + 1, fpart(ye1) * gap1);
  // Interior columns, visible ones only: u in [umin, umax], and y within a pixel of [vmin, vmax].
  int64_t a = std::max(xp0 + 1, f.umin), b = std::min(xp1 - 1, f.umax);
  if (a > b) return;
  if (g != 0) {
    // y(x) = ye0 + g·(x − xe0) must lie in [vmin − 1, vmax + 1]; widen by one column for rounding.
    double xa = xe0 + (double(f.vmin) - 1 - ye0) / g, xb = xe0 + (double(f.vmax) + 1 - ye0) / g;
    if (xa > xb) std::swap(xa, xb);
    a = std::max(a, int64_t(std::max(std::floor(xa) - 1, double(a))));
    b = std::min(b, int64_t(std::min(std::ceil(xb) + 1, double(b))));
  } else if (ye0 < double(f.vmin) - 1 || ye0 > double(f.vmax) + 1) {
    return;
  }
  for (int64_t x = a; x <= b; ++x) {
    const double y = ye0 + g * double(x - xp0);
    const double fy = std::floor(y);
    put(x, int64_t(fy), 1 - (y - fy));
    put(x, int64_t(fy) + 1, y - fy);
  }
}

}  // namespace cgpipe::raster2d
