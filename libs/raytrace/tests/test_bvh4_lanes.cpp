// The BVH4's 4-wide watertight triangle test against the scalar one (intersect_triangle, the
// independent definition): for every lane, the lanes it rejects the scalar test rejects, and
// the hits it completes itself (finish_lane) are the scalar test's bit for bit, also when the
// distance bound drops lane by lane as in a leaf; rays through shared edges and vertices
// (edge functions exactly 0, left to the scalar test) included; single rays and packets.
// TraceScene over the bunny and a grid of shared edges gives brute force's nearest hits and
// occlusion.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <bit>
#include <cmath>

#include "../src/bvh4_traverse.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/raytrace/intersect.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"
#include "cgpipe/scene/scene_loader.hpp"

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

TEST(PackLanes, SingleRayLanesEqualTheScalarTest) {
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

TEST(PackLanes, PacketLanesEqualTheScalarTest) {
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

// Brute force (every primitive, intersect_brute_force) against the traversal: the same
// nearest primitive (point, normal) and t; the same occlusion for shadow rays.
void expect_traversal_equals_brute_force(const scene::Scene& s, Pcg32& rng, glm::vec3 lo, glm::vec3 hi, int rays,
                                         bool grid_rays) {
  const TraceScene ts(s);
  int hits = 0;
  std::vector<int> seen;
  for (int k = 0; k < rays; ++k) {
    Ray r{rvec(rng, lo.x, hi.x), glm::normalize(rvec(rng, -1, 1))};
    r.origin.y = lo.y + (hi.y - lo.y) * rng.uniform_float();
    if (grid_rays && k % 2) {  // straight down through grid points and edges
      r.origin = glm::vec3(float(rng.uniform_int(-4, 4)) * 0.5f, 2.0f, float(rng.uniform_int(-4, 4)) * 0.5f);
      r.direction = {0, -1, 0};
    } else if (k % 3 == 0) {  // aimed into the middle
      r.direction = glm::normalize(0.5f * (lo + hi) + rvec(rng, -0.3f, 0.3f) - r.origin);
    }
    if (!std::isfinite(r.direction.x)) continue;
    const float t_max = k % 4 == 0 ? 0.7f * glm::length(hi - lo) : kInf;
    Hit a, b;
    const bool fa = ts.intersect(r, t_max, a), fb = ts.intersect_brute_force(r, t_max, b);
    ASSERT_EQ(fa, fb) << k;
    const bool occluded = ts.transmittance(r, t_max, seen) == 0.0f;
    EXPECT_EQ(occluded, fb) << k;
    if (!fb) continue;
    ++hits;
    EXPECT_EQ(bits(a.t), bits(b.t)) << k;
    EXPECT_EQ(a.point, b.point) << k;
    EXPECT_EQ(a.geometric_normal, b.geometric_normal) << k;
  }
  EXPECT_GT(hits, rays / 5);
}

TEST(PackLanes, TraversalOfTheBunnyEqualsBruteForce) {
  const scene::Scene s = scene::scene_from_mesh(std::string(CGPIPE_DATA_DIR) + "/bunny.obj");
  Bbox3f box;
  for (const glm::vec3& p : s.objects[0].mesh.positions) box.expand(glm::vec3(s.objects[0].world_from_object * glm::vec4(p, 1.0f)));
  Pcg32 rng(23);
  expect_traversal_equals_brute_force(s, rng, box.min, box.max, 3000, false);
}

TEST(PackLanes, TraversalOfSharedEdgesEqualsBruteForce) {
  // A 8x8 grid of unit-half squares in y = 0, two triangles each, rays through its vertices
  // and edges: exactly one triangle per ray (watertight), the same as brute force's.
  scene::Scene s;
  scene::Object o;
  for (int z = 0; z <= 8; ++z)
    for (int x = 0; x <= 8; ++x) o.mesh.add_vertex(glm::vec3(-2.0f + 0.5f * float(x), 0.0f, -2.0f + 0.5f * float(z)));
  for (uint32_t z = 0; z < 8; ++z)
    for (uint32_t x = 0; x < 8; ++x) {
      const uint32_t a = z * 9 + x, b = a + 1, c = a + 9, d = c + 1;
      o.mesh.add_face({a, c, b});
      o.mesh.add_face({b, c, d});
    }
  s.objects.push_back(std::move(o));
  Pcg32 rng(24);
  expect_traversal_equals_brute_force(s, rng, glm::vec3(-2.5f, 0.2f, -2.5f), glm::vec3(2.5f, 2.0f, 2.5f), 3000, true);
}

}  // namespace
}  // namespace cgpipe::raytrace
