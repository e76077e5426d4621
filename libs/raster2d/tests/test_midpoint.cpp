// Midpoint circle and ellipse against references that apply SPEC.md section 4's decision
// rules with the implicit function evaluated directly at each midpoint (no incremental d).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "cgpipe/raster2d/midpoint.hpp"

using namespace cgpipe::raster2d;
__extension__ typedef __int128 i128;
using PixelSet = std::set<std::pair<int64_t, int64_t>>;

namespace {

// Second octant from (0, r): keep y while the midpoint (x + 1, y − 1/2) is inside, i.e.
// 4(x+1)² + (2y − 1)² < 4r², else y − 1; points with x <= y, mirrored 8 ways.
PixelSet circle_reference(IPoint c, int64_t r, const Bounds& bd) {
  PixelSet out;
  auto put = [&](int64_t x, int64_t y) {
    if (bd.contains(c.x + x, c.y + y)) out.insert({c.x + x, c.y + y});
  };
  if (r == 0) {
    put(0, 0);
    return out;
  }
  int64_t x = 0, y = r;
  while (x <= y) {
    for (int sx : {1, -1})
      for (int sy : {1, -1}) {
        put(sx * x, sy * y);
        put(sx * y, sy * x);
      }
    i128 f = i128(4) * (x + 1) * (x + 1) + i128(2 * y - 1) * (2 * y - 1) - i128(4) * r * r;
    if (f >= 0) --y;
    ++x;
  }
  return out;
}

PixelSet ellipse_reference(IPoint c, int64_t a, int64_t b, const Bounds& bd) {
  PixelSet out;
  auto put = [&](int64_t x, int64_t y) {
    for (int sx : {1, -1})
      for (int sy : {1, -1})
        if (bd.contains(c.x + sx * x, c.y + sy * y)) out.insert({c.x + sx * x, c.y + sy * y});
  };
  if (b == 0) {
    for (int64_t x = 0; x <= a; ++x) put(x, 0);
    return out;
  }
  const i128 a2 = i128(a) * a, b2 = i128(b) * b;
  // 4·F(px/2, py/2) for half-integer midpoints given doubled coordinates.
  auto F4 = [&](i128 px2, i128 py2) { return b2 * px2 * px2 + a2 * py2 * py2 - 4 * a2 * b2; };
  int64_t x = 0, y = b;
  put(x, y);
  while (a2 * (2 * y - 1) > 2 * b2 * (x + 1)) {
    if (F4(2 * (x + 1), 2 * y - 1) >= 0) --y;  // midpoint (x+1, y−1/2) not inside
    ++x;
    put(x, y);
  }
  while (y > 0) {
    if (F4(2 * x + 1, 2 * (y - 1)) < 0) ++x;  // midpoint (x+1/2, y−1) inside
    --y;
    put(x, y);
  }
  return out;
}

PixelSet circle(IPoint c, int64_t r, const Bounds& bd) {
  PixelSet out;
  midpoint_circle(c, r, bd, [&](int x, int y) {
    EXPECT_TRUE(bd.contains(x, y));
    EXPECT_TRUE(out.insert({x, y}).second) << "pixel emitted twice";
  });
  return out;
}

PixelSet ellipse(IPoint c, int64_t a, int64_t b, const Bounds& bd) {
  PixelSet out;
  midpoint_ellipse(c, a, b, bd, [&](int x, int y) {
    EXPECT_TRUE(bd.contains(x, y));
    out.insert({x, y});
  });
  return out;
}

}  // namespace

TEST(MidpointCircle, MatchesDecisionRuleReference) {
  std::mt19937_64 rng(2024);
  auto u = [&](int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi)(rng); };
  int nonempty = 0;
  for (int t = 0; t < 4000; ++t) {
    int64_t r = t < 60 ? t : u(0, t % 5 == 0 ? 3000 : 60);
    IPoint c{u(-80, 140), u(-80, 140)};
    Bounds bd = u(0, 2) ? Bounds::image(64, 48) : Bounds{u(-10, 30), u(-10, 30), u(30, 70), u(30, 70)};
    PixelSet want = circle_reference(c, r, bd);
    ASSERT_EQ(circle(c, r, bd), want) << "c=(" << c.x << "," << c.y << ") r=" << r;
    nonempty += !want.empty();
  }
  EXPECT_GT(nonempty, 700);
}

TEST(MidpointCircle, StartsWithSpecDecisionAndRadiusZeroIsOnePixel) {
  EXPECT_EQ(circle({5, 5}, 0, Bounds::image(10, 10)), (PixelSet{{5, 5}}));
  // r = 1: d = 0 at (0, 1) steps to (1, 0), past the octant: the four axis pixels only.
  EXPECT_EQ(circle({5, 5}, 1, Bounds::image(10, 10)), (PixelSet{{5, 6}, {5, 4}, {6, 5}, {4, 5}}));
  // r = 2: d = -1 keeps y (1, 2); then d = 2 >= 0 ends the octant: 12 pixels.
  EXPECT_EQ(circle({5, 5}, 2, Bounds::image(10, 10)).size(), 12u);
}

TEST(MidpointCircle, HugeRadiusFinishesAndStaysOnTheCircle) {
  // Radius 1e12 with the image on the arc: each visible pixel of the second octant has the
  // closed-form y = max{y : 4x² + (2y−1)² < 4r²} (equivalent to the decision rule, which the
  // test above checks for small radii); mirrored octants likewise.
  const int64_t r = 1000000000000;
  for (IPoint c : {IPoint{0, -r + 20}, IPoint{-r + 30, 10}, IPoint{r + 5, r / 3}, IPoint{-700000000000, -700000000000}}) {
    Bounds img = Bounds::image(64, 64);
    PixelSet got = circle(c, r, img);
    for (auto [px, py] : got) {
      i128 dx = px - c.x, dy = py - c.y;
      i128 ax = dx < 0 ? -dx : dx, ay = dy < 0 ? -dy : dy;
      i128 x = std::min(ax, ay), y = std::max(ax, ay);
      EXPECT_LT(i128(4) * x * x + (2 * y - 1) * (2 * y - 1), i128(4) * r * r);
      EXPECT_GE(i128(4) * x * x + (2 * y + 1) * (2 * y + 1), i128(4) * r * r);
    }
    // Near-vertical or near-horizontal arcs cross the 64-pixel image in about 64 pixels.
    if (c.x == 0 || c.y == 10) {
      EXPECT_GE(got.size(), 60u);
    }
  }
}

TEST(MidpointEllipse, MatchesDecisionRuleReference) {
  std::mt19937_64 rng(77);
  auto u = [&](int64_t lo, int64_t hi) { return std::uniform_int_distribution<int64_t>(lo, hi)(rng); };
  for (int t = 0; t < 3000; ++t) {
    int64_t a = u(0, t % 7 == 0 ? 2000 : 50), b = u(0, t % 11 == 0 ? 2000 : 50);
    IPoint c{u(-60, 120), u(-60, 120)};
    Bounds bd = u(0, 2) ? Bounds::image(64, 48) : Bounds{u(-10, 30), u(-10, 30), u(30, 70), u(30, 70)};
    ASSERT_EQ(ellipse(c, a, b, bd), ellipse_reference(c, a, b, bd))
        << "c=(" << c.x << "," << c.y << ") a=" << a << " b=" << b;
  }
}

TEST(MidpointEllipse, EqualRadiiIsClosedAndSymmetric) {
  // 4-way symmetry and a closed 8-connected curve: every pixel has a neighbour on each side.
  PixelSet e = ellipse({50, 40}, 37, 21, Bounds::image(100, 80));
  for (auto [x, y] : e) {
    EXPECT_TRUE(e.count({100 - x, y}) && e.count({x, 80 - y}));
    int nb = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) nb += (dx || dy) && e.count({x + dx, y + dy});
    EXPECT_GE(nb, 2);
  }
}
