// Line clipping against an exact parametric reference: on integer grids the clipped
// interval [t_lo, t_hi] of p0 + t (p1 - p0) is computed in exact rational arithmetic
// (128-bit cross-multiplication), then Cohen-Sutherland and Liang-Barsky are checked
// against it and against each other.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <glm/geometric.hpp>

#include "cgpipe/clip/line_clip.hpp"

namespace cgpipe::clip {
namespace {

__extension__ typedef __int128 I128;

struct Rational {
  int64_t num, den;  // den > 0
};
bool less(Rational a, Rational b) { return I128(a.num) * b.den < I128(b.num) * a.den; }
Rational make(int64_t n, int64_t d) { return d < 0 ? Rational{-n, -d} : Rational{n, d}; }

struct Exact {
  bool hit = false;
  Rational t0{0, 1}, t1{1, 1};
};

// The exact parametric clip of an integer segment against an integer window.
Exact exact_clip(int64_t x0, int64_t y0, int64_t x1, int64_t y1, int64_t xmin, int64_t ymin,
                 int64_t xmax, int64_t ymax) {
  Exact e;
  auto axis = [&](int64_t a0, int64_t a1, int64_t lo, int64_t hi) {
    int64_t d = a1 - a0;
    if (d == 0) return a0 >= lo && a0 <= hi;
    // lo <= a0 + t d <= hi
    Rational ta = make(lo - a0, d), tb = make(hi - a0, d);
    if (d < 0) std::swap(ta, tb);
    if (less(e.t0, ta)) e.t0 = ta;
    if (less(tb, e.t1)) e.t1 = tb;
    return true;
  };
  if (!axis(x0, x1, xmin, xmax) || !axis(y0, y1, ymin, ymax)) return e;
  e.hit = !less(e.t1, e.t0);
  return e;
}

// The coordinate a0 + t (a1 - a0) for rational t, in long double.
long double at(int64_t a0, int64_t a1, Rational t) {
  return (static_cast<long double>(a0) * t.den + static_cast<long double>(t.num) * (a1 - a0)) /
         static_cast<long double>(t.den);
}
// True when the coordinate is an integer (then both algorithms must hit it exactly).
bool integral(int64_t a0, int64_t a1, Rational t, int64_t* value) {
  I128 n = I128(a0) * t.den + I128(t.num) * (a1 - a0);
  if (n % t.den != 0) return false;
  *value = int64_t(n / t.den);
  return true;
}

void expect_matches(const std::optional<Segment>& got, const Exact& ex, int64_t x0, int64_t y0,
                    int64_t x1, int64_t y1, const char* algo, int case_id) {
  ASSERT_EQ(got.has_value(), ex.hit) << algo << " case " << case_id << ": segment (" << x0
                                     << ", " << y0 << ") -> (" << x1 << ", " << y1 << ")";
  if (!got) return;
  const Vec2d q[2] = {got->p0, got->p1};
  const Rational t[2] = {ex.t0, ex.t1};
  for (int k = 0; k < 2; ++k) {
    long double ex_x = at(x0, x1, t[k]), ex_y = at(y0, y1, t[k]);
    // One rounding of a term as large as the inputs, plus one of the result.
    long double scale = 1 + std::max({std::abs(x0), std::abs(y0), std::abs(x1), std::abs(y1)});
    EXPECT_NEAR(double(q[k].x), double(ex_x), double(4e-16L * scale)) << algo << " case " << case_id;
    EXPECT_NEAR(double(q[k].y), double(ex_y), double(4e-16L * scale)) << algo << " case " << case_id;
    int64_t v;
    if (integral(x0, x1, t[k], &v)) {
      EXPECT_EQ(q[k].x, double(v)) << algo << " case " << case_id;
    }
    if (integral(y0, y1, t[k], &v)) {
      EXPECT_EQ(q[k].y, double(v)) << algo << " case " << case_id;
    }
  }
  // A single touching point comes back as [p, p] exactly.
  if (!less(ex.t0, ex.t1) && !less(ex.t1, ex.t0)) {
    EXPECT_EQ(q[0].x, q[1].x) << algo << " case " << case_id;
    EXPECT_EQ(q[0].y, q[1].y) << algo << " case " << case_id;
  }
  // Direction kept.
  EXPECT_GE((q[1].x - q[0].x) * double(x1 - x0) + (q[1].y - q[0].y) * double(y1 - y0), 0.0);
}

// Thousands of seeded integer segments around a window, many of them adversarial: ends on
// the window's edges and corners, axis-parallel, zero length, far outside.
TEST(LineClip, MatchesExactParametricReferenceOnIntegerGrids) {
  std::mt19937_64 rng(20240601);
  int mismatches_cs_lb = 0;
  for (int c = 0; c < 40000; ++c) {
    int64_t xmin = int64_t(rng() % 21) - 10, ymin = int64_t(rng() % 21) - 10;
    int64_t xmax = xmin + int64_t(rng() % 12), ymax = ymin + int64_t(rng() % 12);
    auto coord = [&](int64_t lo, int64_t hi) -> int64_t {
      switch (rng() % 8) {
        case 0: return lo;  // on an edge line
        case 1: return hi;
        case 2: return int64_t(rng() % 2001) - 1000;  // far
        default: return lo - 6 + int64_t(rng() % uint64_t(hi - lo + 13));
      }
    };
    int64_t x0 = coord(xmin, xmax), y0 = coord(ymin, ymax);
    int64_t x1 = coord(xmin, xmax), y1 = coord(ymin, ymax);
    switch (rng() % 10) {
      case 0: x1 = x0; break;               // vertical
      case 1: y1 = y0; break;               // horizontal
      case 2: x1 = x0, y1 = y0; break;      // zero length
      case 3: x1 = 2 * xmin - x0 + int64_t(rng() % 3) - 1, y1 = 2 * ymin - y0; break;  // corner
      default: break;
    }
    Segment s{{double(x0), double(y0)}, {double(x1), double(y1)}};
    Rect r{double(xmin), double(ymin), double(xmax), double(ymax)};
    Exact ex = exact_clip(x0, y0, x1, y1, xmin, ymin, xmax, ymax);
    auto cs = cohen_sutherland(s, r);
    auto lb = liang_barsky(s, r);
    expect_matches(cs, ex, x0, y0, x1, y1, "cohen-sutherland", c);
    expect_matches(lb, ex, x0, y0, x1, y1, "liang-barsky", c);
    if (cs.has_value() != lb.has_value() ||
        (cs && (cs->p0 != lb->p0 || cs->p1 != lb->p1)))
      ++mismatches_cs_lb;
    if (::testing::Test::HasFailure()) return;
  }
  // Same crossing formula from the original endpoints: bit-identical on integer grids.
  EXPECT_EQ(mismatches_cs_lb, 0);
}

// Random real-valued segments: the two algorithms agree to rounding and with a long double
// parametric reference, except within rounding of a tie (never seen at this seed).
TEST(LineClip, RealSegmentsAgreeWithLongDoubleReference) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-3, 3);
  Rect r{-1, -0.5, 1.25, 1};
  int hits = 0;
  for (int c = 0; c < 20000; ++c) {
    Segment s{{u(rng), u(rng)}, {u(rng), u(rng)}};
    long double t0 = 0, t1 = 1;
    bool ok = true;
    auto axis = [&](long double a0, long double a1, long double lo, long double hi) {
      long double d = a1 - a0;
      if (d == 0) return a0 >= lo && a0 <= hi;
      long double ta = (lo - a0) / d, tb = (hi - a0) / d;
      if (d < 0) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      return true;
    };
    ok = axis(s.p0.x, s.p1.x, r.xmin, r.xmax) && axis(s.p0.y, s.p1.y, r.ymin, r.ymax);
    ok = ok && t0 <= t1;
    auto cs = cohen_sutherland(s, r);
    auto lb = liang_barsky(s, r);
    ASSERT_EQ(cs.has_value(), ok) << c;
    ASSERT_EQ(lb.has_value(), ok) << c;
    if (!ok) continue;
    ++hits;
    for (const auto& g : {*cs, *lb}) {
      long double dx = (long double)s.p1.x - s.p0.x, dy = (long double)s.p1.y - s.p0.y;
      EXPECT_NEAR(g.p0.x, double(s.p0.x + t0 * dx), 1e-14) << c;
      EXPECT_NEAR(g.p0.y, double(s.p0.y + t0 * dy), 1e-14) << c;
      EXPECT_NEAR(g.p1.x, double(s.p0.x + t1 * dx), 1e-14) << c;
      EXPECT_NEAR(g.p1.y, double(s.p0.y + t1 * dy), 1e-14) << c;
      // Endpoints lie in the closed window.
      EXPECT_TRUE(g.p0.x >= r.xmin && g.p0.x <= r.xmax && g.p0.y >= r.ymin && g.p0.y <= r.ymax);
      EXPECT_TRUE(g.p1.x >= r.xmin && g.p1.x <= r.xmax && g.p1.y >= r.ymin && g.p1.y <= r.ymax);
    }
    EXPECT_EQ(cs->p0, lb->p0) << c;
    EXPECT_EQ(cs->p1, lb->p1) << c;
  }
  EXPECT_GT(hits, 3000);
}

TEST(LineClip, EdgeCases) {
  Rect r{0, 0, 10, 10};
  for (auto f : {&cohen_sutherland, &liang_barsky}) {
    // Lying exactly on an edge, both directions.
    auto a = f({{-5, 10}, {15, 10}}, r);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->p0, Vec2d(0, 10));
    EXPECT_EQ(a->p1, Vec2d(10, 10));
    auto b = f({{10, 12}, {10, -3}}, r);
    ASSERT_TRUE(b);
    EXPECT_EQ(b->p0, Vec2d(10, 10));
    EXPECT_EQ(b->p1, Vec2d(10, 0));
    // Touching a corner from outside: [p, p].
    auto c = f({{-1, 9}, {1, 11}}, r);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->p0, Vec2d(0, 10));
    EXPECT_EQ(c->p1, Vec2d(0, 10));
    auto c2 = f({{-1, 1}, {1, -1}}, r);
    ASSERT_TRUE(c2);
    EXPECT_EQ(c2->p0, Vec2d(0, 0));
    EXPECT_EQ(c2->p1, Vec2d(0, 0));
    // Just missing a corner.
    EXPECT_FALSE(f({{-1, 0.5}, {0.5, -1}}, r));
    // Zero length inside, on the boundary, outside.
    auto d = f({{3, 4}, {3, 4}}, r);
    ASSERT_TRUE(d);
    EXPECT_EQ(d->p0, Vec2d(3, 4));
    EXPECT_EQ(d->p1, Vec2d(3, 4));
    EXPECT_TRUE(f({{10, 0}, {10, 0}}, r));
    EXPECT_FALSE(f({{11, 0}, {11, 0}}, r));
    // Degenerate window (a point) still clips.
    auto e = f({{-1, -1}, {1, 1}}, Rect{0, 0, 0, 0});
    ASSERT_TRUE(e);
    EXPECT_EQ(e->p0, Vec2d(0, 0));
    EXPECT_EQ(e->p1, Vec2d(0, 0));
    // Non-finite input: nullopt, never a hang.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(f({{nan, 0}, {5, 5}}, r));
    EXPECT_FALSE(f({{1, 1}, {5, nan}}, r));
    EXPECT_FALSE(f({{-inf, 5}, {inf, 5}}, r));
    EXPECT_FALSE(f({{1, 1}, {2, 2}}, Rect{0, 0, nan, 10}));
    EXPECT_FALSE(f({{1, 1}, {2, 2}}, Rect{5, 0, 0, 10}));  // xmin > xmax: empty
  }
}

TEST(LineClip, HugeCoordinatesClipWithoutOverflow) {
  Rect r{0, 0, 10, 10};
  const double big = std::numeric_limits<double>::max();
  auto inside = [&](Vec2d p, const Rect& w) {
    return p.x >= w.xmin && p.x <= w.xmax && p.y >= w.ymin && p.y <= w.ymax;
  };
  for (auto f : {&cohen_sutherland, &liang_barsky}) {
    // Beyond ~1e154 a crossing is only known to within the rounding of the inputs' size:
    // the result must still be a part of the window.
    auto a = f({{-1e300, -1e300}, {1e300, 1e300}}, r);
    ASSERT_TRUE(a);
    EXPECT_TRUE(inside(a->p0, r) && inside(a->p1, r));
    // x1 - x0 overflows to infinity here.
    auto b = f({{-big, 0}, {big, 5}}, r);
    ASSERT_TRUE(b);
    EXPECT_EQ(b->p0.x, 0);
    EXPECT_NEAR(b->p0.y, 2.5, 1e-12);
    EXPECT_NEAR(b->p1.y, 2.5, 1e-12);
    // 10 / 3.6e308 is below the resolution of t: Liang-Barsky sees a touch, which is right
    // to within rounding; Cohen-Sutherland works on coordinates and keeps the length.
    if (f == &cohen_sutherland) {
      EXPECT_EQ(b->p1.x, 10);
    }
    Rect w{-10, -10, 10, 10};
    auto c = f({{big, -big}, {-big, big}}, w);
    ASSERT_TRUE(c);
    EXPECT_TRUE(inside(c->p0, w) && inside(c->p1, w));
    EXPECT_FALSE(f({{big, big}, {-big, big}}, w));
    // Up to 1e15 the crossings keep their precision (ulp(1e15) = 0.125).
    EXPECT_FALSE(f({{1e15, 1e15 + 20}, {-1e15, -1e15 + 20}}, r));  // y = x + 20: misses
    auto d = f({{1e15, 1e15 + 5}, {-1e15, -1e15 + 5}}, r);         // y = x + 5
    ASSERT_TRUE(d);
    EXPECT_NEAR(d->p0.x, 5, 0.5);
    EXPECT_EQ(d->p0.y, 10);
    EXPECT_EQ(d->p1.x, 0);
    EXPECT_NEAR(d->p1.y, 5, 0.5);
  }
}

// Adversarial rounding: many random real segments through (or within an ulp of) window
// corners; the loops must end and the endpoints stay in the window.
TEST(LineClip, NearCornerSegmentsTerminateInsideTheWindow) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Rect r{0.1, 0.3, 0.7, 0.9};
  const Vec2d corners[4] = {{0.1, 0.3}, {0.7, 0.3}, {0.1, 0.9}, {0.7, 0.9}};
  for (int c = 0; c < 20000; ++c) {
    Vec2d k = corners[rng() % 4];
    Vec2d d{u(rng), u(rng)};
    double eps = (rng() % 3) * 1e-17;
    Segment s{k - d + Vec2d(eps, 0), k + 0.7 * d};
    auto cs = cohen_sutherland(s, r);
    auto lb = liang_barsky(s, r);
    for (const auto& g : {cs, lb}) {
      if (!g) continue;
      for (Vec2d p : {g->p0, g->p1})
        EXPECT_TRUE(p.x >= r.xmin && p.x <= r.xmax && p.y >= r.ymin && p.y <= r.ymax)
            << c << ": (" << s.p0.x << ", " << s.p0.y << ") -> (" << s.p1.x << ", " << s.p1.y
            << ") gives (" << p.x << ", " << p.y << ")";
    }
    // Near a tie they may pick different edges for an endpoint: the same point to within
    // the rounding of a crossing (amplified by steep slopes).
    if (cs && lb) {
      EXPECT_LT(glm::length(cs->p0 - lb->p0), 1e-12) << c;
      EXPECT_LT(glm::length(cs->p1 - lb->p1), 1e-12) << c;
    }
  }
}

}  // namespace
}  // namespace cgpipe::clip
