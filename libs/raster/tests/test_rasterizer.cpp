// Scan conversion against independent definitions: a brute-force per-sample test of the
// top-left rule in exact integers, crack-free / no-double-coverage tilings, the scanline
// rasterizer against the edge-function one, and homogeneous clipping invariants.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/raster/homogeneous_clip.hpp"
#include "cgpipe/raster/rasterizer.hpp"

namespace cgpipe::raster {
namespace {

// The definition of SPEC.md section 1, written from scratch: sample s is covered by the
// counter-clockwise triangle when every edge function is > 0 there, or = 0 on an edge that
// is a left edge (its inward normal points to +x) or a top edge (horizontal, inward normal
// pointing to -y, i.e. the triangle lies below it toward the bottom of the image).
bool covered_by_definition(const int32_t x[3], const int32_t y[3], int64_t sx, int64_t sy) {
  for (int i = 0; i < 3; ++i) {
    int64_t ax = x[i], ay = y[i], bx = x[(i + 1) % 3], by = y[(i + 1) % 3];
    int64_t cross = (bx - ax) * (sy - ay) - (by - ay) * (sx - ax);
    if (cross > 0) continue;
    if (cross < 0) return false;
    int64_t nx = -(by - ay), ny = bx - ax;  // inward normal of a CCW edge
    bool left = nx > 0;
    bool top = nx == 0 && ny < 0;
    if (!left && !top) return false;
  }
  return true;
}

void random_ccw_triangle(Pcg32& rng, int extent, int snap, int32_t x[3], int32_t y[3]) {
  do {
    for (int i = 0; i < 3; ++i) {
      // snap > 1: coordinates on a coarse lattice (often through pixel centers and on
      // shared horizontal/vertical lines), to make on-edge samples common.
      x[i] = int32_t(rng.uniform_int(-extent / 4, extent + extent / 4)) / snap * snap;
      y[i] = int32_t(rng.uniform_int(-extent / 4, extent + extent / 4)) / snap * snap;
    }
    if (signed_area2(x, y) < 0) {
      std::swap(x[1], x[2]);
      std::swap(y[1], y[2]);
    }
  } while (signed_area2(x, y) == 0);
}

TEST(Rasterizer, EdgeFunctionsMatchBruteForceTopLeftRule) {
  Pcg32 rng(20240401);
  const int W = 40, H = 32;
  int mismatches = 0, covered_total = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    int32_t x[3], y[3];
    int snap = iter % 3 == 0 ? 128 : iter % 3 == 1 ? 64 : 1;
    random_ccw_triangle(rng, W * kSubpixelOne, snap, x, y);
    EdgeSetup e;
    std::vector<uint8_t> got(W * H, 0);
    if (setup_edges(x, y, W, H, e))
      for (int py = e.ymin; py <= e.ymax; ++py) {
        uint64_t m = edge_row_mask(e, e.xmin, py, e.xmax - e.xmin + 1);
        for (int k = 0; k <= e.xmax - e.xmin; ++k) got[py * W + e.xmin + k] = (m >> k) & 1;
      }
    for (int py = 0; py < H; ++py)
      for (int px = 0; px < W; ++px) {
        bool want = covered_by_definition(x, y, int64_t(px) * 256 + 128, int64_t(py) * 256 + 128);
        covered_total += want;
        mismatches += want != bool(got[py * W + px]);
      }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(covered_total, 10000);
}

// Small-triangle culling keeps every covered sample: against the brute-force definition over
// the whole screen, for tiny triangles (mostly covering nothing) and sample offsets in a range.
TEST(Rasterizer, TightenedBoxKeepsEveryCoveredSample) {
  Pcg32 rng(4242);
  const int W = 24, H = 20;
  const int32_t ranges[][4] = {{128, 128, 128, 128}, {16, 240, 32, 224}, {0, 0, 255, 255}, {200, 40, 210, 60}};
  int culled = 0, kept_samples = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    int32_t x[3], y[3];
    do {  // triangles of up to ~2 pixels, on and off the screen
      const int32_t cx = int32_t(rng.uniform_int(-512, W * 256 + 512)), cy = int32_t(rng.uniform_int(-512, H * 256 + 512));
      for (int i = 0; i < 3; ++i) {
        x[i] = cx + int32_t(rng.uniform_int(0, 520)) - 260;
        y[i] = cy + int32_t(rng.uniform_int(0, 520)) - 260;
      }
      if (signed_area2(x, y) < 0) {
        std::swap(x[1], x[2]);
        std::swap(y[1], y[2]);
      }
    } while (signed_area2(x, y) == 0);
    const auto& r = ranges[iter % 4];
    const glm::ivec2 lo(std::min(r[0], r[1]), std::min(r[2], r[3])), hi(std::max(r[0], r[1]), std::max(r[2], r[3]));
    EdgeSetup e;
    const bool on_screen = setup_edges(x, y, W, H, e);
    const bool kept = on_screen && tighten_to_samples(e, lo, hi);
    culled += on_screen && !kept;
    for (int py = 0; py < H; ++py)
      for (int px = 0; px < W; ++px)
        for (int64_t oy : {lo.y, hi.y, (lo.y + hi.y) / 2})
          for (int64_t ox : {lo.x, hi.x, (lo.x + hi.x) / 2}) {
            if (!covered_by_definition(x, y, int64_t(px) * 256 + ox, int64_t(py) * 256 + oy)) continue;
            ASSERT_TRUE(kept) << "triangle " << iter << " covers (" << px << ", " << py << ") but was culled";
            ASSERT_TRUE(px >= e.xmin && px <= e.xmax && py >= e.ymin && py <= e.ymax) << "triangle " << iter;
            ++kept_samples;
          }
  }
  EXPECT_GT(culled, 1000);
  EXPECT_GT(kept_samples, 1000);
}

TEST(Rasterizer, ScanlineGivesTheSameCoverage) {
  Pcg32 rng(77);
  const int W = 96, H = 80;
  const int32_t offsets[][2] = {{128, 128}, {0, 0}, {32, 224}, {255, 17}};
  int compared = 0;
  for (int iter = 0; iter < 5000; ++iter) {
    int32_t x[3], y[3];
    random_ccw_triangle(rng, W * kSubpixelOne, iter % 2 ? 64 : 1, x, y);
    EdgeSetup e;
    if (!setup_edges(x, y, W, H, e)) continue;
    const auto& o = offsets[iter % 4];
    for (int py = e.ymin; py <= e.ymax; ++py)
      for (int x0 = e.xmin; x0 <= e.xmax; x0 += 64) {
        int n = std::min(64, e.xmax - x0 + 1);
        uint64_t m = edge_row_mask(e, x0, py, n, o[0], o[1]);
        int xb, xe;
        scanline_span(e, py, &xb, &xe, o[0], o[1]);
        uint64_t s = 0;
        for (int k = 0; k < n; ++k)
          if (x0 + k >= xb && x0 + k < xe) s |= uint64_t(1) << k;
        ASSERT_EQ(m, s) << "triangle " << iter << " row " << py;
        ++compared;
      }
  }
  EXPECT_GT(compared, 50000);
}

// The incremental walk gives scanline_span's span on every row, for any sample offset, from
// tiny to long sliver triangles (steps much larger and much smaller than |A|).
TEST(Rasterizer, SpanWalkMatchesScanlineSpan) {
  Pcg32 rng(78);
  const int W = 96, H = 80;
  const int32_t offsets[][2] = {{128, 128}, {0, 0}, {32, 224}, {255, 17}};
  int compared = 0;
  for (int iter = 0; iter < 5000; ++iter) {
    int32_t x[3], y[3];
    random_ccw_triangle(rng, W * kSubpixelOne, iter % 3 == 0 ? 64 : iter % 3 == 1 ? 1 : 4096, x, y);
    EdgeSetup e;
    if (!setup_edges(x, y, W, H, e)) continue;
    const auto& o = offsets[iter % 4];
    SpanWalk walk(e, e.ymin, o[0], o[1]);
    for (int py = e.ymin; py <= e.ymax; ++py, walk.next()) {
      int xb, xe, wb, we;
      scanline_span(e, py, &xb, &xe, o[0], o[1]);
      walk.span(&wb, &we);
      if (xb >= xe) {
        ASSERT_GE(wb, we) << "triangle " << iter << " row " << py;
      } else {
        ASSERT_EQ(xb, wb) << "triangle " << iter << " row " << py;
        ASSERT_EQ(xe, we) << "triangle " << iter << " row " << py;
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 50000);
}

// A jittered grid of triangles (many vertices on pixel centers and shared edges through
// sample rows/columns) covers each sample inside it exactly once: no cracks, no double hits.
TEST(Rasterizer, TilingCoversEverySampleExactlyOnce) {
  Pcg32 rng(5);
  const int W = 64, H = 64, G = 9;
  for (int round = 0; round < 20; ++round) {
    std::vector<int32_t> gx((G + 1) * (G + 1)), gy((G + 1) * (G + 1));
    for (int j = 0; j <= G; ++j)
      for (int i = 0; i <= G; ++i) {
        int32_t bx = int32_t(i * W * 256 / G), by = int32_t(j * H * 256 / G);
        bool inner = i > 0 && j > 0 && i < G && j < G;
        int32_t jx = inner ? int32_t(rng.uniform_int(-300, 300)) : 0, jy = inner ? int32_t(rng.uniform_int(-300, 300)) : 0;
        if (round % 2) {  // snap to pixel centers
          jx = (bx + jx) / 256 * 256 + 128 - bx;
          jy = (by + jy) / 256 * 256 + 128 - by;
          if (!inner) jx = jy = 0;
        }
        gx[j * (G + 1) + i] = bx + jx;
        gy[j * (G + 1) + i] = by + jy;
      }
    std::vector<int> count(W * H, 0);
    auto draw = [&](int a, int b, int c) {
      int32_t x[3] = {gx[a], gx[b], gx[c]}, y[3] = {gy[a], gy[b], gy[c]};
      if (signed_area2(x, y) < 0) {
        std::swap(x[1], x[2]);
        std::swap(y[1], y[2]);
      }
      EdgeSetup e;
      if (!setup_edges(x, y, W, H, e)) return;
      for (int py = e.ymin; py <= e.ymax; ++py) {
        uint64_t m = edge_row_mask(e, e.xmin, py, e.xmax - e.xmin + 1);
        for (int k = 0; k <= e.xmax - e.xmin; ++k) count[py * W + e.xmin + k] += (m >> k) & 1;
      }
    };
    for (int j = 0; j < G; ++j)
      for (int i = 0; i < G; ++i) {
        int v00 = j * (G + 1) + i, v10 = v00 + 1, v01 = v00 + G + 1, v11 = v01 + 1;
        if ((i + j + round) % 2) {
          draw(v00, v10, v11);
          draw(v00, v11, v01);
        } else {
          draw(v00, v10, v01);
          draw(v10, v11, v01);
        }
      }
    for (int p = 0; p < W * H; ++p) ASSERT_EQ(count[p], 1) << "round " << round << " pixel " << p % W << "," << p / W;
  }
}

TEST(Rasterizer, BoundingBoxIsClampedToTheScreen) {
  int32_t x[3] = {-100000, 500000, -100000}, y[3] = {-100000, -100000, 500000};
  EdgeSetup e;
  ASSERT_TRUE(setup_edges(x, y, 50, 40, e));
  EXPECT_EQ(e.xmin, 0);
  EXPECT_EQ(e.ymin, 0);
  EXPECT_EQ(e.xmax, 49);
  EXPECT_EQ(e.ymax, 39);
  int32_t cw_x[3] = {0, 0, 1000}, cw_y[3] = {0, 1000, 0};
  EXPECT_FALSE(setup_edges(cw_x, cw_y, 50, 40, e));  // clockwise: caller culls or swaps
  int32_t far_x[3] = {-5000, -4000, -5000}, far_y[3] = {0, 0, 1000};
  EXPECT_FALSE(setup_edges(far_x, far_y, 50, 40, e));  // off screen
}

TEST(HomogeneousClip, InsideTrianglesAreUntouched) {
  glm::vec4 t[3] = {{0.1f, 0.2f, 0.3f, 1.0f}, {-0.5f, 0.4f, -0.2f, 1.0f}, {0.3f, -0.9f, 0.9f, 1.0f}};
  ClippedVertex out[kMaxClippedVertices];
  ASSERT_EQ(clip_triangle(t, {}, out), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(out[i].clip, t[i]);
    EXPECT_EQ(out[i].bary[i], 1.0f);
  }
}

TEST(HomogeneousClip, RandomTrianglesSatisfyThePlanesAndTheirBarycentrics) {
  Pcg32 rng(99);
  ClipVolume vol{1.5f, 2.0f};
  int partial = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    glm::vec4 t[3];
    for (auto& p : t) {
      p.w = rng.uniform_float() * 4.0f - 1.0f;  // includes points behind the eye (w < 0)
      p.x = (rng.uniform_float() * 2 - 1) * 4;
      p.y = (rng.uniform_float() * 2 - 1) * 4;
      p.z = (rng.uniform_float() * 2 - 1) * 4;
    }
    ClippedVertex out[kMaxClippedVertices];
    int n = clip_triangle(t, vol, out);
    ASSERT_TRUE(n == 0 || (n >= 3 && n <= kMaxClippedVertices));
    if (n > 0 && n != 3) ++partial;
    for (int v = 0; v < n; ++v) {
      const glm::vec4& p = out[v].clip;
      const float eps = 1e-4f * (1 + std::abs(p.w));
      EXPECT_GE(p.w + p.z, -eps);
      EXPECT_GE(p.w - p.z, -eps);
      EXPECT_GE(vol.guard_x * p.w - std::abs(p.x), -eps * 4);
      EXPECT_GE(vol.guard_y * p.w - std::abs(p.y), -eps * 4);
      EXPECT_GT(p.w, -eps);  // never behind the eye
      glm::vec3 b = out[v].bary;
      EXPECT_NEAR(b.x + b.y + b.z, 1.0f, 1e-5f);
      glm::vec4 r = b.x * t[0] + b.y * t[1] + b.z * t[2];
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(r[k], p[k], 1e-4f * 8);
    }
  }
  EXPECT_GT(partial, 1000);
}

// Two triangles sharing an edge that crosses the near plane get bit-identical crossings.
TEST(HomogeneousClip, SharedEdgesGetIdenticalNewVertices) {
  Pcg32 rng(3);
  for (int iter = 0; iter < 2000; ++iter) {
    glm::vec4 a(rng.uniform_float(), rng.uniform_float(), -3.0f, 1.0f), b(rng.uniform_float(), rng.uniform_float(), 0.5f, 2.0f);
    glm::vec4 c(rng.uniform_float(), -0.5f, 0.0f, 1.0f), d(-0.3f, rng.uniform_float(), 0.2f, 1.5f);
    glm::vec4 t1[3] = {a, b, c}, t2[3] = {b, a, d};  // edge a-b, opposite directions
    ClippedVertex o1[kMaxClippedVertices], o2[kMaxClippedVertices];
    int n1 = clip_triangle(t1, {}, o1), n2 = clip_triangle(t2, {}, o2);
    int matches = 0;
    for (int i = 0; i < n1; ++i)
      for (int j = 0; j < n2; ++j)
        if (o1[i].bary.z == 0 && o2[j].bary.z == 0 && o1[i].clip == o2[j].clip) ++matches;
    EXPECT_GE(matches, 2) << iter;  // b itself and the crossing of a-b with the near plane
  }
}

}  // namespace
}  // namespace cgpipe::raster
