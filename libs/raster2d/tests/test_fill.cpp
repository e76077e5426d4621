// Scanline fill against per-pixel point-in-polygon at pixel centers (crossing parity and
// winding number with the top-left rule), the shared-edge property, and flood fill against
// a brute-force breadth-first search.
#include <gtest/gtest.h>

#include <deque>
#include <random>
#include <vector>

#include "cgpipe/raster2d/flood_fill.hpp"
#include "cgpipe/raster2d/scanline_fill.hpp"

using namespace cgpipe;
using namespace cgpipe::raster2d;
using Rings = std::vector<std::vector<Vec2d>>;

namespace {

constexpr int kW = 40, kH = 36;

// Winding number of pixel center (x, y) with the SPEC's rule: an edge counts when
// y_min < y <= y_max and its crossing lies at or left of x (so x_left <= x < x_right);
// upward edges +1. The sign test is exact for the dyadic coordinates used here.
int winding(const Rings& rings, double x, double y) {
  int w = 0;
  for (const auto& r : rings)
    for (size_t i = 0; i < r.size(); ++i) {
      Vec2d a = r[i], b = r[(i + 1) % r.size()];
      if (a.y == b.y) continue;
      int dir = b.y > a.y ? 1 : -1;
      Vec2d lo = dir > 0 ? a : b, hi = dir > 0 ? b : a;
      if (!(lo.y < y && y <= hi.y)) continue;
      double side = (x - lo.x) * (hi.y - lo.y) - (y - lo.y) * (hi.x - lo.x);
      if (side >= 0) w += dir;
    }
  return w;
}
int crossings(const Rings& rings, double x, double y) {
  int n = 0;
  for (const auto& r : rings)
    for (size_t i = 0; i < r.size(); ++i) {
      Vec2d a = r[i], b = r[(i + 1) % r.size()];
      if (a.y == b.y) continue;
      Vec2d lo = a.y < b.y ? a : b, hi = a.y < b.y ? b : a;
      if (lo.y < y && y <= hi.y && (x - lo.x) * (hi.y - lo.y) - (y - lo.y) * (hi.x - lo.x) >= 0) ++n;
    }
  return n;
}

std::vector<int> fill_counts(const Rings& rings, FillRule rule, const Bounds& bd) {
  std::vector<int> img(size_t(kW) * kH, 0);
  scanline_fill(rings, rule, bd, [&](const FillSpan& s) {
    EXPECT_LT(s.x_begin, s.x_end);
    for (int x = s.x_begin; x < s.x_end; ++x) {
      EXPECT_TRUE(bd.contains(x, s.y));
      ++img[size_t(s.y) * kW + size_t(x)];
    }
  });
  return img;
}

// Random coordinates on a 1/4 grid (so centers often lie exactly on edges and vertices).
Rings random_polygon(std::mt19937& rng, int rings_max) {
  std::uniform_int_distribution<int> q(-20, 4 * 44), nv(3, 9), nr(1, rings_max), grid(0, 3);
  Rings out(size_t(nr(rng)));
  for (auto& r : out) {
    int n = nv(rng);
    bool integer = grid(rng) == 0;
    for (int i = 0; i < n; ++i) {
      double x = q(rng) / 4.0, y = q(rng) / 4.0;
      if (integer) x = std::floor(x), y = std::floor(y);
      r.push_back({x, y});
    }
  }
  return out;
}

}  // namespace

TEST(ScanlineFill, MatchesPointInPolygonAtPixelCenters) {
  std::mt19937 rng(31337);
  for (int t = 0; t < 3000; ++t) {
    Rings rings = random_polygon(rng, t % 4 == 0 ? 3 : 1);
    Bounds bd = Bounds::image(kW, kH);
    if (t % 5 == 0) bd = {3, 5, 30, 28};
    for (FillRule rule : {FillRule::EvenOdd, FillRule::NonZero}) {
      std::vector<int> got = fill_counts(rings, rule, bd);
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          bool in = rule == FillRule::EvenOdd ? crossings(rings, x, y) % 2 == 1 : winding(rings, x, y) != 0;
          in = in && bd.contains(x, y);
          ASSERT_EQ(got[size_t(y) * kW + size_t(x)], in ? 1 : 0)
              << "case " << t << " rule " << int(rule) << " pixel " << x << "," << y;
        }
    }
  }
}

TEST(ScanlineFill, SharedEdgesNeverFillTwiceAndLeaveNoGap) {
  // A fan of triangles around a center: their fills are disjoint and their union is the
  // fill of the whole (star-shaped) polygon.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ang(0, 1);
  for (int t = 0; t < 500; ++t) {
    Vec2d c(std::floor(10 + 20 * ang(rng)) + (t % 2 ? 0.0 : 0.5), std::floor(10 + 16 * ang(rng)));
    int n = 5 + t % 9;  // angular gaps < pi, so the fan does not overlap
    std::vector<Vec2d> outer;
    for (int i = 0; i < n; ++i) {
      double a = 2 * 3.14159265358979 * (i + 0.8 * ang(rng)) / n, rad = 4 + 20 * ang(rng);
      outer.push_back({std::round(4 * (c.x + rad * std::cos(a))) / 4, std::round(4 * (c.y + rad * std::sin(a))) / 4});
    }
    std::vector<int> sum(size_t(kW) * kH, 0);
    for (int i = 0; i < n; ++i) {
      std::vector<int> tri = fill_counts({{c, outer[size_t(i)], outer[size_t((i + 1) % n)]}}, FillRule::EvenOdd,
                                         Bounds::image(kW, kH));
      for (size_t k = 0; k < sum.size(); ++k) sum[k] += tri[k];
    }
    std::vector<int> whole = fill_counts({outer}, FillRule::NonZero, Bounds::image(kW, kH));
    for (size_t k = 0; k < sum.size(); ++k) {
      ASSERT_LE(sum[k], 1) << "pixel filled by two triangles, case " << t;
      ASSERT_EQ(sum[k], whole[k]) << "gap or overfill, case " << t;
    }
  }
}

TEST(ScanlineFill, TopLeftRuleOnAnAxisAlignedSquare) {
  // The square [2,5]x[2,5]: centers x = 2..4 (left edge in, right edge out), rows y = 3..5
  // (y_min < y <= y_max).
  std::vector<int> got = fill_counts({{{2, 2}, {5, 2}, {5, 5}, {2, 5}}}, FillRule::EvenOdd, Bounds::image(kW, kH));
  int n = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      bool want = x >= 2 && x <= 4 && y >= 3 && y <= 5;
      EXPECT_EQ(got[size_t(y) * kW + size_t(x)], want ? 1 : 0) << x << "," << y;
      n += want;
    }
  EXPECT_EQ(n, 9);
}

TEST(ScanlineFill, EdgeCrossingsCarryInterpolationParameters) {
  // Triangle (0,0),(20,0),(0,20): on row y, the left edge (v2 -> v0) is met at t = 1 − y/20.
  scanline_fill(Rings{{{0, 0}, {20, 0}, {0, 20}}}, FillRule::EvenOdd, Bounds::image(kW, kH),
                [&](const FillSpan& s) {
                  EXPECT_EQ(s.left.v0, 2u);
                  EXPECT_EQ(s.left.v1, 0u);
                  EXPECT_NEAR(s.left.t, 1 - s.y / 20.0, 1e-12);
                  EXPECT_NEAR(s.right.x, 20 - s.y, 1e-12);
                });
}

TEST(ScanlineFill, HugeCoordinatesScanOnlyVisibleRows) {
  // A triangle with vertices at ±1e12 covering the image fills every pixel.
  std::vector<int> got = fill_counts({{{-1e12, -1e12}, {1e12, -1e12}, {0, 1e12}}}, FillRule::EvenOdd,
                                     Bounds::image(kW, kH));
  for (int v : got) EXPECT_EQ(v, 1);
}

namespace {
int64_t bfs_fill(ImageF& img, int sx, int sy, const float* color, int conn) {
  const int w = img.width(), h = img.height();
  std::vector<float> target(img.pixel(sx, sy), img.pixel(sx, sy) + 3);
  if (std::equal(target.begin(), target.end(), color)) return 0;
  std::vector<char> seen(size_t(w) * h, 0);
  std::deque<std::pair<int, int>> q{{sx, sy}};
  seen[size_t(sy) * w + sx] = 1;
  int64_t n = 0;
  while (!q.empty()) {
    auto [x, y] = q.front();
    q.pop_front();
    std::copy(color, color + 3, img.pixel(x, y));
    ++n;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || (conn == 4 && dx != 0 && dy != 0)) continue;
        int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || seen[size_t(ny) * w + nx]) continue;
        if (!std::equal(target.begin(), target.end(), img.pixel(nx, ny))) continue;
        seen[size_t(ny) * w + nx] = 1;
        q.push_back({nx, ny});
      }
  }
  return n;
}
}  // namespace

TEST(FloodFill, MatchesBreadthFirstSearch) {
  std::mt19937 rng(99);
  for (int t = 0; t < 400; ++t) {
    int w = 5 + t % 37, h = 3 + (t * 7) % 29;
    ImageF img(w, h, 3);
    std::uniform_int_distribution<int> col(0, t % 3 == 0 ? 1 : 2);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float v = float(col(rng)) * 0.5f;
        img.pixel(x, y)[0] = v;
        img.pixel(x, y)[1] = v;
        img.pixel(x, y)[2] = (t % 4 == 0 && x == y) ? 0.25f : v;  // differs in one channel
      }
    int sx = int(rng() % unsigned(w)), sy = int(rng() % unsigned(h));
    const float color[3] = {0.5f, 0.5f, t % 5 == 0 ? 0.5f : 1.0f};
    for (int conn : {4, 8}) {
      ImageF a = img, b = img;
      int64_t na = flood_fill(a, sx, sy, color, {.connectivity = conn});
      int64_t nb = bfs_fill(b, sx, sy, color, conn);
      ASSERT_EQ(na, nb) << t;
      ASSERT_TRUE(a == b) << t;
    }
  }
}

TEST(FloodFill, RespectsBoundsAndSeedOutside) {
  ImageF img(10, 10, 3, 0.0f);
  const float c[3] = {1, 1, 1};
  EXPECT_EQ(flood_fill(img, -1, 3, c), 0);
  EXPECT_EQ(flood_fill(img, 2, 2, c, {.connectivity = 4, .bounds = {1, 1, 4, 3}}), 12);
  EXPECT_EQ(img.at(5, 2), 0.0f);
  EXPECT_EQ(img.at(4, 3), 1.0f);
}

TEST(FloodFill, LargeImageIsIterative) {
  // A 4096x4096 serpentine maze: a recursive fill would need millions of frames.
  const int n = 4096;
  ImageF img(n, n, 3, 0.0f);
  for (int y = 1; y < n; y += 2)
    for (int x = 0; x < n; ++x)
      if (!((y / 2) % 2 == 0 ? x == n - 1 : x == 0)) std::fill_n(img.pixel(x, y), 3, 1.0f);
  const float c[3] = {0, 0, 1};
  int64_t open = 0;
  for (float v : img.values()) open += v == 0.0f;
  EXPECT_EQ(flood_fill(img, 0, 0, c, {.connectivity = 4}) * 3, open);
}
