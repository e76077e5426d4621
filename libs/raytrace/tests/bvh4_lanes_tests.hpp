// Tests of the BVH4 kernels (bvh4_traverse.hpp) shared by the SSE build (test_bvh4_lanes.cpp)
// and the portable one (test_bvh4_lanes_portable.cpp, CGPIPE_BVH4_PORTABLE): the suite is
// CGPIPE_LANES_SUITE. Against intersect_triangle (the scalar test, independent of the 4-wide
// code) and brute force over every triangle.
#pragma once

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <array>
#include <bit>
#include <cmath>
#include <vector>

#include "../src/bvh4_traverse.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/raytrace/bvh.hpp"
#include "cgpipe/raytrace/intersect.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"  // Ray

namespace cgpipe::raytrace {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

glm::vec3 rvec(Pcg32& rng, float lo, float hi) {
  return glm::vec3(rng.uniform_float(), rng.uniform_float(), rng.uniform_float()) * (hi - lo) + lo;
}

uint32_t bits(float f) { return std::bit_cast<uint32_t>(f); }

void expect_same(const TriangleHit& a, const TriangleHit& b, int k) {
  EXPECT_EQ(bits(a.t), bits(b.t)) << k;
  EXPECT_EQ(bits(a.b0), bits(b.b0)) << k;
  EXPECT_EQ(bits(a.b1), bits(b.b1)) << k;
  EXPECT_EQ(bits(a.b2), bits(b.b2)) << k;
}

PrimPack4 pack_of(const glm::vec3 (&tri)[4][3]) {
  PrimPack4 p{};
  for (int l = 0; l < 4; ++l) {
    p.prim[l] = uint32_t(l);
    for (int i = 0; i < 3; ++i)
      for (int a = 0; a < 3; ++a) p.v[i][a][l] = tri[l][i][a];
  }
  return p;
}

// A random case: triangles near the ray, some degenerate (zero area, collinear), some
// through exact grid points with an axis-aligned ray (edge functions exactly 0).
struct Case {
  glm::vec3 tri[4][3];
  Ray ray;
  float t_max;
};

Case random_case(Pcg32& rng, int k) {
  Case c;
  const int kind = k % 4;
  if (kind == 3) {  // integer grid in z = 0, ray down through a grid point or edge
    c.ray = {glm::vec3(float(rng.uniform_int(0, 4)), float(rng.uniform_int(0, 4)), 3.0f), glm::vec3(0, 0, -1)};
    if (k % 8 == 3) c.ray.origin.x += 0.5f;  // through an edge's middle
    for (auto& t : c.tri) {
      const glm::vec3 o(float(rng.uniform_int(0, 3)), float(rng.uniform_int(0, 3)), 0.0f);
      const bool up = rng.uniform_float() < 0.5f;
      t[0] = o, t[1] = o + glm::vec3(1, 0, 0), t[2] = o + (up ? glm::vec3(0, 1, 0) : glm::vec3(1, 1, 0));
      if (rng.uniform_float() < 0.5f) std::swap(t[1], t[2]);  // both windings
    }
  } else {
    c.ray = {rvec(rng, -2, 2), glm::normalize(rvec(rng, -1, 1))};
    for (auto& t : c.tri) {
      const glm::vec3 center = c.ray.origin + c.ray.direction * (rng.uniform_float() * 4 - 0.5f) + rvec(rng, -0.3f, 0.3f);
      for (auto& v : t) v = center + rvec(rng, -0.6f, 0.6f);
      if (kind == 1) t[2] = t[1];                     // zero area
      if (kind == 2) t[2] = 0.5f * (t[0] + t[1]);     // collinear
    }
  }
  c.t_max = k % 5 == 0 ? 1.5f : kInf;
  return c;
}

TEST(CGPIPE_LANES_SUITE, SingleRayLanesEqualTheScalarTest) {
  Pcg32 rng(21);
  int hits = 0, zero_lanes = 0;
  for (int k = 0; k < 40000; ++k) {
    const Case c = random_case(rng, k);
    if (!std::isfinite(c.ray.direction.x)) continue;
    const PrimPack4 pack = pack_of(c.tri);
    const WatertightRay wr(c.ray.origin, c.ray.direction);
    const detail::Ray4 r4(c.ray.origin, c.ray.direction, wr);
    detail::LaneHits lh;
    const int mask = detail::triangle_candidates(pack, r4, c.t_max, lh);
    // each lane alone at the pack's bound
    for (int l = 0; l < 4; ++l) {
      TriangleHit s{}, v{};
      const bool fs = intersect_triangle(wr, c.tri[l][0], c.tri[l][1], c.tri[l][2], c.t_max, s);
      if (!(mask & (1 << l))) {
        EXPECT_FALSE(fs) << k << " lane " << l;
        continue;
      }
      zero_lanes += (lh.zero >> l) & 1;
      const bool fv = detail::pack_triangle_hit(pack, l, lh, wr, c.t_max, v);
      ASSERT_EQ(fv, fs) << k << " lane " << l;
      if (fs) ++hits, expect_same(v, s, k);
    }
    // a leaf's loop: the bound drops with every hit
    float ts = c.t_max, tv = c.t_max;
    int bs = -1, bv = -1;
    for (int l = 0; l < 4; ++l) {
      TriangleHit s;
      if (intersect_triangle(wr, c.tri[l][0], c.tri[l][1], c.tri[l][2], ts, s)) ts = s.t, bs = l;
    }
    for (int m = mask; m; m &= m - 1) {
      TriangleHit v;
      const int l = detail::first_lane(m);
      if (detail::pack_triangle_hit(pack, l, lh, wr, tv, v)) tv = v.t, bv = l;
    }
    EXPECT_EQ(bv, bs) << k;
    EXPECT_EQ(bits(tv), bits(ts)) << k;
  }
  EXPECT_GT(hits, 5000);
  EXPECT_GT(zero_lanes, 1000);  // the exact edge and vertex cases were exercised
}

// Exact reference for the slab test: does origin + t d, 0 <= t <= t_max (t_max = inf: no
// bound), meet the closed box [lo, hi]? On the test's values (multiples of 1/1024 below 64 in
// magnitude, directions on that grid or tiny powers of two times a short mantissa, t_max a
// grid value scaled by 1 - 2^-20) every difference, and every product of a difference and a
// direction component, is exact in double, so the entry and exit distances (p - o) / d are
// compared exactly, cross-multiplied with positive denominators.
bool exact_enters(glm::vec3 lo, glm::vec3 hi, glm::vec3 o, glm::vec3 d, double t_max) {
  struct Frac {
    double num, den;  // den > 0
  };
  std::vector<Frac> lower{{0, 1}}, upper;
  if (std::isfinite(t_max)) upper.push_back({t_max, 1});
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    const double s = d[a] > 0 ? 1 : -1, den = s * double(d[a]);
    const double near = d[a] > 0 ? lo[a] : hi[a], far = d[a] > 0 ? hi[a] : lo[a];
    lower.push_back({s * (near - double(o[a])), den});
    upper.push_back({s * (far - double(o[a])), den});
  }
  for (const Frac& l : lower)
    for (const Frac& u : upper)
      if (l.num * u.den > u.num * l.den) return false;
  return true;
}

// The 4-wide slab test never drops a box the ray enters before t_max, grazing cases
// included: rays through box corners (also at distances other than 1, where the roundings of
// the entry and exit distances do not cancel) and edges, rays in a face's plane (a zero
// direction component of either sign, the origin on the plane: NaN distances), origins on
// faces, direction components so small that the inverse (or the widened inverse) overflows;
// empty lanes (lo = +inf, hi = -inf) are never entered. Against the exact test above, with
// t_max itself not widened (as in pbrt): a box entered within 2^-20 t_max of t_max is exempt.
TEST(CGPIPE_LANES_SUITE, BoxTestKeepsEveryBoxTheRayEnters) {
  Pcg32 rng(77);
  auto grid = [&](int lo, int hi) { return float(rng.uniform_int(lo * 64, hi * 64)) / 64.0f; };
  auto gvec = [&](int lo, int hi) { return glm::vec3(grid(lo, hi), grid(lo, hi), grid(lo, hi)); };
  auto coin = [&] { return rng.uniform_float() < 0.5f; };
  int entered = 0, grazing = 0, off_unit = 0, tiny = 0;
  for (int k = 0; k < 240000; ++k) {
    Bvh4Node n{};
    glm::vec3 lo[4], hi[4];
    for (int c = 0; c < 4; ++c) {
      const glm::vec3 a = gvec(-8, 8), b = a + glm::vec3(grid(0, 4), grid(0, 4), grid(0, 4));
      lo[c] = a, hi[c] = b;
      for (int ax = 0; ax < 3; ++ax) n.lo[ax][c] = a[ax], n.hi[ax][c] = b[ax];
    }
    const int empty = k % 11 == 0 ? int(rng.uniform_int(0, 3)) : -1;
    if (empty >= 0)
      for (int ax = 0; ax < 3; ++ax) n.lo[ax][empty] = kInf, n.hi[ax][empty] = -kInf;
    glm::vec3 o = gvec(-12, 12), d = gvec(-2, 2);
    const int c0 = int(rng.uniform_int(0, 3));
    const glm::vec3 corner(coin() ? lo[c0].x : hi[c0].x, coin() ? lo[c0].y : hi[c0].y, coin() ? lo[c0].z : hi[c0].z);
    const int kind = k % 7;
    switch (kind) {
      case 0:  // at a corner of child c0
        d = corner - o;
        break;
      case 1: {  // at a point on an edge of child c0 (two coordinates on planes)
        glm::vec3 p = 0.5f * (lo[c0] + hi[c0]);
        const int free_axis = int(rng.uniform_int(0, 2));
        for (int ax = 0; ax < 3; ++ax)
          if (ax != free_axis) p[ax] = coin() ? lo[c0][ax] : hi[c0][ax];
        d = p - o;
        break;
      }
      case 2: {  // in the plane of a face of child c0 (a zero direction component, +0 or -0)
        const int ax = int(rng.uniform_int(0, 2));
        o[ax] = coin() ? lo[c0][ax] : hi[c0][ax];
        d[ax] = coin() ? 0.0f : -0.0f;
        break;
      }
      case 3: {  // the origin on a face of child c0
        const int ax = int(rng.uniform_int(0, 2));
        o = 0.5f * (lo[c0] + hi[c0]);
        o[ax] = coin() ? lo[c0][ax] : hi[c0][ax];
        break;
      }
      case 4: {  // through a corner of child c0 at t = j / 16 (o = corner - t d, exact)
        const float t = float(rng.uniform_int(3, 40)) / 16.0f;
        for (int ax = 0; ax < 3; ++ax)
          if (d[ax] == 0) d[ax] = 1.0f / 64;
        o = corner - t * d;
        break;
      }
      case 5: {  // a tiny direction component: 1/d overflows to inf, or inv * w does
        const int ax = int(rng.uniform_int(0, 2));
        d[ax] = std::ldexp(1.0f + float(rng.uniform_int(0, 7)) / 8.0f, -128) * (coin() ? 1.0f : -1.0f);
        if (coin()) o[ax] = coin() ? lo[c0][ax] : hi[c0][ax];
        break;
      }
      default:
        break;
    }
    if (d == glm::vec3(0)) continue;
    const float t_max = k % 3 == 0 ? grid(0, 3) : kInf;
    const detail::Ray4 r4(o, d);
    float tn[4];
    const int mask = detail::hit_boxes(n, r4, t_max, tn);
    for (int c = 0; c < 4; ++c) {
      if (c == empty) {
        EXPECT_FALSE(mask & (1 << c)) << k << " child " << c;
        continue;
      }
      if (!exact_enters(lo[c], hi[c], o, d, double(t_max) * (1 - 0x1p-20))) continue;
      ++entered;
      grazing += kind < 3 && c == c0;
      off_unit += kind == 4 && c == c0;
      tiny += kind == 5;
      EXPECT_TRUE(mask & (1 << c)) << k << " child " << c << " kind " << kind;
    }
  }
  EXPECT_GT(entered, 60000);
  EXPECT_GT(grazing, 20000);  // the corner, edge and in-plane cases were exercised
  EXPECT_GT(off_unit, 10000);
  EXPECT_GT(tiny, 500);
}

TEST(CGPIPE_LANES_SUITE, PacketLanesEqualTheScalarTest) {
  Pcg32 rng(22);
  int hits = 0;
  for (int k = 0; k < 20000; ++k) {
    Case c = random_case(rng, k);
    if (!std::isfinite(c.ray.direction.x)) continue;
    // four rays sharing the first one's axes and signs: small perturbations (kind 3: other
    // grid points, the same direction)
    Ray rays[4];
    WatertightRay wr[4];
    bool ok = true;
    for (int i = 0; i < 4; ++i) {
      rays[i] = c.ray;
      if (k % 4 == 3) rays[i].origin += glm::vec3(float(i & 1), float(i >> 1), 0);
      else if (i) rays[i].direction = glm::normalize(c.ray.direction + rvec(rng, -0.01f, 0.01f));
      wr[i] = WatertightRay(rays[i].origin, rays[i].direction);
      ok = ok && wr[i].kx == wr[0].kx && wr[i].ky == wr[0].ky && wr[i].kz == wr[0].kz;
    }
    if (!ok) continue;
    detail::Packet4 p;
    alignas(16) float lane[9][4];
    for (int i = 0; i < 4; ++i) {
      for (int a = 0; a < 3; ++a) lane[a][i] = rays[i].origin[a];
      lane[3][i] = wr[i].sx, lane[4][i] = wr[i].sy, lane[5][i] = wr[i].sz;
    }
    for (int a = 0; a < 3; ++a) p.o[a] = detail::F4::load(lane[a]);
    p.kx = wr[0].kx, p.ky = wr[0].ky, p.kz = wr[0].kz;
    p.sx = detail::F4::load(lane[3]), p.sy = detail::F4::load(lane[4]), p.sz = detail::F4::load(lane[5]);
    const PrimPack4 pack = pack_of(c.tri);
    for (int j = 0; j < 4; ++j) {
      detail::LaneHits lh;
      const int mask = detail::packet_triangle_candidates(pack, j, p, detail::F4::all(c.t_max), lh);
      for (int i = 0; i < 4; ++i) {
        TriangleHit s{}, v{};
        const bool fs = intersect_triangle(wr[i], c.tri[j][0], c.tri[j][1], c.tri[j][2], c.t_max, s);
        if (!(mask & (1 << i))) {
          EXPECT_FALSE(fs) << k;
          continue;
        }
        const bool fv = lh.zero & (1 << i) ? intersect_triangle(wr[i], c.tri[j][0], c.tri[j][1], c.tri[j][2], c.t_max, v)
                                           : detail::finish_lane(lh, i, c.t_max, v);
        ASSERT_EQ(fv, fs) << k;
        if (fs) ++hits, expect_same(v, s, k);
      }
    }
  }
  EXPECT_GT(hits, 5000);
}

// The kernels' traversals (no TraceScene) over a random soup against brute force: nearest
// (same triangle, same t bits), any-hit (same occlusion), packets (the single-ray hits).
TEST(CGPIPE_LANES_SUITE, KernelTraversalsEqualBruteForce) {
  Pcg32 rng(25);
  std::vector<std::array<glm::vec3, 3>> tris;
  std::vector<Bbox3f> boxes;
  for (int i = 0; i < 3000; ++i) {
    const glm::vec3 c = rvec(rng, -5, 5);
    std::array<glm::vec3, 3> t{c + rvec(rng, -0.4f, 0.4f), c + rvec(rng, -0.4f, 0.4f), c + rvec(rng, -0.4f, 0.4f)};
    Bbox3f b(t[0], t[1]);
    b.expand(t[2]);
    boxes.push_back(b);
    tris.push_back(t);
  }
  const Bvh bvh = build_bvh(boxes, {.parallel_threshold = 500});
  const Bvh4 b4 = collapse_bvh4(bvh, [&](uint32_t p, glm::vec3 v[3]) {
    for (int k = 0; k < 3; ++k) v[k] = tris[p][size_t(k)];
    return true;
  });
  auto brute = [&](const WatertightRay& wr, float t_max, uint32_t& prim) {
    float best = t_max;
    prim = kNoPrim;
    for (uint32_t p = 0; p < tris.size(); ++p) {
      TriangleHit th;
      if (intersect_triangle(wr, tris[p][0], tris[p][1], tris[p][2], best, th)) best = th.t, prim = p;
    }
    return best;
  };
  int hits = 0, packets = 0;
  for (int k = 0; k < 600; ++k) {
    const glm::vec3 o = rvec(rng, -7, 7), d = rvec(rng, -1, 1);
    Ray r[4];
    for (int i = 0; i < 4; ++i) r[i] = {o + rvec(rng, -0.05f, 0.05f), glm::normalize(d + rvec(rng, -0.02f, 0.02f))};
    const float t_max = k % 4 == 0 ? 6.0f : kInf;
    WatertightRay wr[4];
    bool coherent = true;
    float best_single[4];
    for (int i = 0; i < 4; ++i) {
      wr[i] = WatertightRay(r[i].origin, r[i].direction);
      coherent = coherent && wr[i].kx == wr[0].kx && wr[i].ky == wr[0].ky && wr[i].kz == wr[0].kz;
      for (int a = 0; a < 3; ++a) coherent = coherent && (1.0f / r[i].direction[a] < 0) == (1.0f / r[0].direction[a] < 0);
      const detail::Ray4 r4(r[i].origin, r[i].direction, wr[i]);
      float best = t_max;
      uint32_t prim = kNoPrim;
      detail::traverse_nearest(b4, r4, best, [&](const PrimPack4& pack, float& t) {
        detail::LaneHits lh;
        for (int m = detail::triangle_candidates(pack, r4, t, lh); m; m &= m - 1) {
          const int l = detail::first_lane(m);
          TriangleHit th;
          if (detail::pack_triangle_hit(pack, l, lh, wr[i], t, th)) t = th.t, prim = pack.prim[l];
        }
      });
      uint32_t bprim;
      const float bt = brute(wr[i], t_max, bprim);
      ASSERT_EQ(prim, bprim) << k;
      EXPECT_EQ(bits(best), bits(bt)) << k;
      hits += prim != kNoPrim;
      best_single[i] = best;
      const bool occluded = !detail::traverse_any(b4, r4, t_max, [&](const PrimPack4& pack) {
        detail::LaneHits lh;
        for (int m = detail::triangle_candidates(pack, r4, t_max, lh); m; m &= m - 1) {
          TriangleHit th;
          if (detail::pack_triangle_hit(pack, detail::first_lane(m), lh, wr[i], t_max, th)) return false;
        }
        return true;
      });
      EXPECT_EQ(occluded, bprim != kNoPrim) << k;
    }
    if (!coherent) continue;
    ++packets;
    detail::Packet4 p;
    alignas(16) float lane[9][4];
    for (int i = 0; i < 4; ++i) {
      for (int a = 0; a < 3; ++a) lane[a][i] = r[i].origin[a], lane[3 + a][i] = 1.0f / r[i].direction[a];
      lane[6][i] = wr[i].sx, lane[7][i] = wr[i].sy, lane[8][i] = wr[i].sz;
    }
    for (int a = 0; a < 3; ++a) {
      p.o[a] = detail::F4::load(lane[a]), p.inv[a] = detail::F4::load(lane[3 + a]);
      p.neg[a] = lane[3 + a][0] < 0;
    }
    p.kx = wr[0].kx, p.ky = wr[0].ky, p.kz = wr[0].kz;
    p.sx = detail::F4::load(lane[6]), p.sy = detail::F4::load(lane[7]), p.sz = detail::F4::load(lane[8]);
    alignas(16) float best[4] = {t_max, t_max, t_max, t_max};
    detail::traverse_packet(b4, p, best, [&](const PrimPack4& pack, float* t) {
      for (int j = 0; j < 4; ++j) {
        if (pack.prim[j] == kNoPrim) continue;
        const glm::vec3 v0(pack.v[0][0][j], pack.v[0][1][j], pack.v[0][2][j]);
        const glm::vec3 v1(pack.v[1][0][j], pack.v[1][1][j], pack.v[1][2][j]);
        const glm::vec3 v2(pack.v[2][0][j], pack.v[2][1][j], pack.v[2][2][j]);
        detail::LaneHits lh;
        for (int m = detail::packet_triangle_candidates(pack, j, p, detail::F4::load(t), lh); m; m &= m - 1) {
          const int i = detail::first_lane(m);
          TriangleHit th;
          const bool hit = lh.zero & (1 << i) ? intersect_triangle(wr[i], v0, v1, v2, t[i], th) : detail::finish_lane(lh, i, t[i], th);
          if (hit) t[i] = th.t;
        }
      }
    });
    for (int i = 0; i < 4; ++i) EXPECT_EQ(bits(best[i]), bits(best_single[i])) << k << " " << i;
  }
  EXPECT_GT(hits, 400);
  EXPECT_GT(packets, 300);
}

}  // namespace
}  // namespace cgpipe::raytrace
