// Lines against brute-force references of SPEC.md section 4's rules, evaluated step by step
// with exact rational arithmetic (no decision variables, no closed-form entry).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <map>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "cgpipe/raster2d/line.hpp"

using namespace cgpipe::raster2d;
__extension__ typedef __int128 i128;
using PixelSet = std::vector<std::pair<int64_t, int64_t>>;

namespace {

PixelSet sorted(PixelSet v) {
  std::sort(v.begin(), v.end());
  return v;
}

i128 floor_div(i128 a, i128 b) {  // b > 0
  i128 q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}

// Bresenham per SPEC: at each major step the minor coordinate nearest the ideal line; on an
// exact tie the diagonal step (away from the start point, which is the endpoint of smaller
// x, or smaller y when steep). Only the steps in [umin, umax] are evaluated.
PixelSet bresenham_reference(IPoint a, IPoint b, const Bounds& bd) {
  int64_t dx = b.x - a.x, dy = b.y - a.y;
  bool steep = std::llabs(dy) > std::llabs(dx);
  if (steep ? a.y > b.y : a.x > b.x) std::swap(a, b);
  PixelSet out;
  if (a.x == b.x && a.y == b.y) {
    if (bd.contains(a.x, a.y)) out.push_back({a.x, a.y});
    return out;
  }
  int64_t u0 = steep ? a.y : a.x, u1 = steep ? b.y : b.x, v0 = steep ? a.x : a.y, v1 = steep ? b.x : b.y;
  int64_t umin = steep ? bd.ymin : bd.xmin, umax = steep ? bd.ymax : bd.xmax;
  i128 den = u1 - u0, dv = v1 - v0;
  for (int64_t u = std::max(u0, umin); u <= std::min(u1, umax); ++u) {
    i128 num = i128(u - u0) * (dv < 0 ? -dv : dv);  // |offset| = num / den exactly
    i128 q = num / den, rem = num - q * den;
    if (2 * rem >= den) ++q;  // nearest; tie -> diagonal (away from the start)
    int64_t v = v0 + int64_t(dv < 0 ? -q : q);
    int64_t x = steep ? v : u, y = steep ? u : v;
    if (bd.contains(x, y)) out.push_back({x, y});
  }
  return sorted(out);
}

// DDA per SPEC: points P0 + i(P1 − P0)/steps, each coordinate floor(v + 1/2), exactly.
PixelSet dda_reference(IPoint a, IPoint b, const Bounds& bd) {
  int64_t dx = b.x - a.x, dy = b.y - a.y;
  int64_t steps = std::max(std::llabs(dx), std::llabs(dy));
  PixelSet out;
  if (steps == 0) {
    if (bd.contains(a.x, a.y)) out.push_back({a.x, a.y});
    return sorted(out);
  }
  bool steep = std::llabs(dy) > std::llabs(dx);
  // Only the i whose major coordinate is inside the bounds.
  int64_t major0 = steep ? a.y : a.x, dmaj = steep ? dy : dx;
  int64_t lo = steep ? bd.ymin : bd.xmin, hi = steep ? bd.ymax : bd.xmax;
  int64_t s = dmaj > 0 ? 1 : -1;
  int64_t i_a = s > 0 ? lo - major0 : major0 - hi, i_b = s > 0 ? hi - major0 : major0 - lo;
  for (int64_t i = std::max<int64_t>(0, i_a); i <= std::min(steps, i_b); ++i) {
    // floor(x0 + i·dx/steps + 1/2) = floor((2·x0·steps + 2·i·dx + steps) / (2·steps))
    int64_t x = int64_t(floor_div(i128(2) * a.x * steps + i128(2) * i * dx + steps, i128(2) * steps));
    int64_t y = int64_t(floor_div(i128(2) * a.y * steps + i128(2) * i * dy + steps, i128(2) * steps));
    if (bd.contains(x, y)) out.push_back({x, y});
  }
  return sorted(out);
}

template <typename Fn>
PixelSet collect(Fn fn, IPoint a, IPoint b, const Bounds& bd) {
  PixelSet out;
  fn(a, b, bd, [&](int x, int y) {
    EXPECT_TRUE(bd.contains(x, y));
    out.push_back({x, y});
  });
  return sorted(out);
}

struct Case {
  IPoint a, b;
  Bounds bd;
};

std::vector<Case> cases(uint32_t seed, int n) {
  std::mt19937_64 rng(seed);
  std::vector<Case> out;
  auto u = [&](int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi)(rng); };
  const Bounds img = Bounds::image(64, 48);
  for (int i = 0; i < n; ++i) {
    int kind = int(u(0, 5));
    IPoint a, b;
    if (kind == 0) {  // inside-ish, all octants
      a = {u(-10, 74), u(-10, 58)};
      b = {u(-10, 74), u(-10, 58)};
    } else if (kind == 1) {  // 45 degrees, horizontal, vertical, zero length
      a = {u(-20, 80), u(-20, 70)};
      int64_t l = u(0, 60);
      int dir = int(u(0, 7));
      int64_t sx[8] = {1, -1, 1, -1, 1, -1, 0, 0}, sy[8] = {1, 1, -1, -1, 0, 0, 1, -1};
      b = {a.x + sx[dir] * l, a.y + sy[dir] * l};
      if (u(0, 9) == 0) b = a;
    } else if (kind == 2) {  // endpoints far outside
      a = {u(-2000000, 2000000), u(-2000000, 2000000)};
      b = {u(-2000000, 2000000), u(-2000000, 2000000)};
    } else if (kind == 3) {  // huge coordinates, passing near the image
      int64_t big = int64_t(1e9);
      a = {u(-big, big), u(-big, big)};
      b = {64 - a.x + u(-40, 40), 48 - a.y + u(-40, 40)};
    } else if (kind == 4) {  // ties: slopes 1/2, 3/2, 2/4 ...
      a = {u(-5, 40), u(-5, 40)};
      int64_t m = u(1, 4) * 2;
      b = {a.x + m * (u(0, 1) ? 1 : -1), a.y + (m / 2) * (u(0, 1) ? 1 : -1)};
      if (u(0, 1)) {
        int64_t ddx = b.x - a.x, ddy = b.y - a.y;
        b = {a.x + ddy, a.y + ddx};
      }
    } else {  // up to the library limit
      int64_t big = kMaxCoord;
      a = {u(-big, big), u(-big, big)};
      b = {32 - (a.x - 32) + u(-10, 10), 24 - (a.y - 24) + u(-10, 10)};
    }
    Bounds bd = img;
    if (u(0, 3) == 0) bd = {u(-5, 30), u(-5, 20), u(30, 70), u(20, 50)};
    out.push_back({a, b, bd});
  }
  return out;
}

}  // namespace

TEST(Bresenham, MatchesExactReferenceOnRandomAndAdversarialCases) {
  int nonempty = 0;
  for (const Case& c : cases(12345, 6000)) {
    PixelSet got = collect(bresenham_line, c.a, c.b, c.bd);
    PixelSet want = bresenham_reference(c.a, c.b, c.bd);
    ASSERT_EQ(got, want) << "(" << c.a.x << "," << c.a.y << ")-(" << c.b.x << "," << c.b.y << ")";
    nonempty += !want.empty();
  }
  EXPECT_GT(nonempty, 3000);
}

TEST(Bresenham, EndpointOrderIndependentAndDrawsBothEndpoints) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int64_t> u(-20, 80);
  const Bounds big{-100, -100, 200, 200};
  for (int i = 0; i < 3000; ++i) {
    IPoint a{u(rng), u(rng)}, b{u(rng), u(rng)};
    PixelSet ab = collect(bresenham_line, a, b, big), ba = collect(bresenham_line, b, a, big);
    ASSERT_EQ(ab, ba);
    EXPECT_TRUE(std::binary_search(ab.begin(), ab.end(), std::pair<int64_t, int64_t>{a.x, a.y}));
    EXPECT_TRUE(std::binary_search(ab.begin(), ab.end(), std::pair<int64_t, int64_t>{b.x, b.y}));
    int64_t n = std::max(std::llabs(a.x - b.x), std::llabs(a.y - b.y)) + 1;
    EXPECT_EQ(int64_t(ab.size()), n);  // one pixel per major step
  }
}

TEST(Bresenham, TieStepsDiagonallyFromTheSmallerEndpoint) {
  // (0,0)-(4,2): at x = 1 the ideal y is 1/2 exactly; d = 2·2 − 4 = 0 steps diagonally.
  PixelSet got = collect(bresenham_line, {0, 0}, {4, 2}, {-10, -10, 10, 10});
  PixelSet want = {{0, 0}, {1, 1}, {2, 1}, {3, 2}, {4, 2}};
  EXPECT_EQ(got, want);
  // Falling: (0,0)-(4,-2) ties step away from the start too: (1,-1), (3,-2).
  got = collect(bresenham_line, {4, -2}, {0, 0}, {-10, -10, 10, 10});
  want = {{0, 0}, {1, -1}, {2, -1}, {3, -2}, {4, -2}};
  EXPECT_EQ(sorted(got), sorted(want));
  // Zero length: one pixel.
  EXPECT_EQ(collect(bresenham_line, {3, 3}, {3, 3}, {0, 0, 9, 9}), (PixelSet{{3, 3}}));
}

TEST(Dda, MatchesExactReference) {
  for (const Case& c : cases(999, 6000)) {
    PixelSet got = collect(dda_line, c.a, c.b, c.bd);
    ASSERT_EQ(got, dda_reference(c.a, c.b, c.bd))
        << "(" << c.a.x << "," << c.a.y << ")-(" << c.b.x << "," << c.b.y << ")";
  }
}

TEST(Dda, RoundsTiesUpwardUnlikeBresenham) {
  // (0,0)-(4,-2): at x = 1, y = -1/2 rounds floor(-1/2 + 1/2) = 0; Bresenham goes to -1.
  PixelSet dda = collect(dda_line, {0, 0}, {4, -2}, {-10, -10, 10, 10});
  EXPECT_TRUE(std::binary_search(dda.begin(), dda.end(), std::pair<int64_t, int64_t>{1, 0}));
  PixelSet bre = collect(bresenham_line, {0, 0}, {4, -2}, {-10, -10, 10, 10});
  EXPECT_TRUE(std::binary_search(bre.begin(), bre.end(), std::pair<int64_t, int64_t>{1, -1}));
}

TEST(Lines, HugeCoordinatesWalkOnlyTheVisibleSteps) {
  // A line across 2^52 in each direction through the image: only visible pixels are emitted,
  // and the emitted count equals the reference's (which evaluates the visible steps only).
  IPoint a{-kMaxCoord, -kMaxCoord + 7}, b{kMaxCoord, kMaxCoord - 3};
  Bounds img = Bounds::image(100, 100);
  PixelSet got = collect(bresenham_line, a, b, img);
  EXPECT_EQ(got, bresenham_reference(a, b, img));
  EXPECT_GE(got.size(), 90u);
  EXPECT_EQ(collect(dda_line, a, b, img), dda_reference(a, b, img));
}

// Wu: interior columns get 1 − |y_pixel − y_line(x)| for the two pixels straddling the line
// (the exact vertical distance); endpoint columns are scaled by their gaps.
TEST(Wu, CoverageEqualsOneMinusExactVerticalDistance) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-5, 69);
  for (int t = 0; t < 2000; ++t) {
    double x0 = u(rng), y0 = u(rng), x1 = u(rng), y1 = u(rng);
    Bounds bd = Bounds::image(64, 64);
    std::vector<std::tuple<int, int, float>> px;
    wu_line(x0, y0, x1, y1, bd, [&](int x, int y, float c) { px.emplace_back(x, y, c); });
    bool steep = std::fabs(y1 - y0) > std::fabs(x1 - x0);
    double ax = steep ? y0 : x0, ay = steep ? x0 : y0, bx = steep ? y1 : x1, by = steep ? x1 : y1;
    if (ax > bx) std::swap(ax, bx), std::swap(ay, by);
    double g = bx == ax ? 1 : (by - ay) / (bx - ax);
    int64_t c0 = int64_t(std::floor(ax + 0.5)), c1 = int64_t(std::floor(bx + 0.5));
    std::map<int64_t, double> column_sum;
    for (auto [x, y, c] : px) {
      double u_ = steep ? y : x, v = steep ? x : y;
      ASSERT_GE(c, 0.0f);
      ASSERT_LE(c, 1.0f + 1e-6f);
      if (int64_t(u_) == c0 || int64_t(u_) == c1) continue;
      ASSERT_GT(int64_t(u_), c0);
      ASSERT_LT(int64_t(u_), c1);
      double yl = ay + g * (u_ - ax);  // the ideal line at this column's center
      EXPECT_NEAR(c, 1 - std::fabs(v - yl), 1e-5) << t;
      column_sum[int64_t(u_)] += c;
    }
    // Every interior column whose pair lies fully inside the image sums to 1.
    for (auto [col, sum] : column_sum) {
      double yl = ay + g * (double(col) - ax);
      double lo = std::floor(yl);
      bool inside = steep ? (lo >= 0 && lo + 1 < 64) : (lo >= 0 && lo + 1 < 64);
      if (inside) {
        EXPECT_NEAR(sum, 1.0, 1e-5);
      }
    }
  }
}

TEST(Wu, EndpointGaps) {
  // A horizontal line from x = 2.25 to 7.75 at y = 3: first endpoint column 2 gets
  // gap 1 − fpart(2.75) = 0.25, last column 8 gets fpart(8.25) = 0.25.
  std::map<std::pair<int, int>, float> got;
  wu_line(2.25, 3, 7.75, 3, Bounds::image(16, 16), [&](int x, int y, float c) { got[{x, y}] += c; });
  EXPECT_NEAR(got[std::make_pair(2, 3)], 0.25f, 1e-6);
  EXPECT_NEAR(got[std::make_pair(8, 3)], 0.25f, 1e-6);
  EXPECT_NEAR(got[std::make_pair(5, 3)], 1.0f, 1e-6);
  EXPECT_EQ(got.count({5, 4}), 0u);  // zero weights are not emitted
}
