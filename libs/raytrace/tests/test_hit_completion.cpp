// Triangle hit completion (TraceScene's F4 form of point, error bound, normals, uv, tangent):
// every Hit field of intersect() and of intersect4()'s packets is, bit for bit, the scalar
// formula applied to the brute-force nearest triangle (append_world_triangles' triangles and
// intersect_triangle on each): with vertex normals, without them (a zero interpolated normal:
// the geometric normal), with normals that cancel on a line across triangles, and with and
// without tangents (a bump-mapped and a plain material).
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/raytrace/intersect.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"
#include "cgpipe/scene/primitives.hpp"
#include "cgpipe/scene/texture.hpp"

namespace cgpipe::raytrace {
namespace {

// The completion as scalar glm arithmetic (the form TraceScene used before its F4 one).
Hit scalar_hit(const WorldTriangle& tri, const std::vector<glm::vec4>& tangents, const TriangleHit& th) {
  const float b0 = th.b0, b1 = th.b1, b2 = th.b2;
  Hit hit;
  hit.t = th.t;
  hit.object = tri.object;
  hit.material = tri.material;
  hit.point = b0 * tri.v[0] + b1 * tri.v[1] + b2 * tri.v[2];
  hit.p_error = gamma_bound(7) * (glm::abs(b0 * tri.v[0]) + glm::abs(b1 * tri.v[1]) + glm::abs(b2 * tri.v[2]));
  // The unit geometric normal from the vertices (not the stored tri.ng the code under test
  // copies), as the hit computed it before the triangles stored it.
  const glm::vec3 cr = glm::cross(tri.v[1] - tri.v[0], tri.v[2] - tri.v[0]);
  const float lg = glm::length(cr);
  const glm::vec3 ng = lg > 0 ? cr / lg : glm::vec3(0, 0, 1);
  hit.geometric_normal = ng;
  const glm::vec3 ns = b0 * tri.n[0] + b1 * tri.n[1] + b2 * tri.n[2];
  const float ls = glm::length(ns);
  hit.shading_normal = ls > 0 && std::isfinite(ls) ? ns / ls : ng;
  hit.uv = b0 * tri.uv[0] + b1 * tri.uv[1] + b2 * tri.uv[2];
  hit.tangent = glm::vec4(0);
  if (tri.tangents >= 0) {
    const glm::vec4* tg = &tangents[size_t(tri.tangents)];
    hit.tangent = b0 * tg[0] + b1 * tg[1] + b2 * tg[2];
  }
  return hit;
}

// The interpolated vertex normal (before normalization).
glm::vec3 interpolated_normal(const WorldTriangle& tri, const TriangleHit& th) {
  return th.b0 * tri.n[0] + th.b1 * tri.n[1] + th.b2 * tri.n[2];
}

template <class V>
bool same_bits(const V& a, const V& b) {
  return std::memcmp(&a, &b, sizeof(V)) == 0;
}

void expect_same_hit(const Hit& a, const Hit& ref, const char* what, int ray) {
  EXPECT_TRUE(same_bits(a.t, ref.t)) << what << " ray " << ray;
  EXPECT_EQ(a.object, ref.object) << what << " ray " << ray;
  EXPECT_EQ(a.material, ref.material) << what << " ray " << ray;
  EXPECT_TRUE(same_bits(a.point, ref.point)) << what << " ray " << ray;
  EXPECT_TRUE(same_bits(a.p_error, ref.p_error)) << what << " ray " << ray;
  EXPECT_TRUE(same_bits(a.geometric_normal, ref.geometric_normal)) << what << " ray " << ray;
  EXPECT_TRUE(same_bits(a.shading_normal, ref.shading_normal)) << what << " ray " << ray;
  EXPECT_TRUE(same_bits(a.uv, ref.uv)) << what << " ray " << ray;
  EXPECT_TRUE(same_bits(a.tangent, ref.tangent)) << what << " ray " << ray;
}

// A w x h grid quad in the z = z0 plane, optionally with per-vertex normals that point to +z and
// -z on alternate columns (their sum is 0 halfway between two columns).
scene::Object grid(int w, int h, float z0, bool cancelling_normals) {
  scene::Object o;
  for (int y = 0; y <= h; ++y)
    for (int x = 0; x <= w; ++x) o.mesh.add_vertex({-3.0f + 6.0f * float(x) / float(w), -2.0f + 4.0f * float(y) / float(h), z0});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint32_t a = uint32_t(y * (w + 1) + x), b = a + 1, c = a + uint32_t(w + 1), d = c + 1;
      o.mesh.add_face({a, b, d});
      o.mesh.add_face({a, d, c});
    }
  if (cancelling_normals) {
    o.mesh.normals.binding = mesh::Binding::PerVertex;
    for (int y = 0; y <= h; ++y)
      for (int x = 0; x <= w; ++x) o.mesh.normals.values.push_back({0, 0, x % 2 ? -1.0f : 1.0f});
  }
  return o;
}

// Two spheres (normals, uvs; one bump-mapped: tangents), a grid without normals behind and
// one with cancelling normals.
scene::Scene completion_scene() {
  scene::Scene s;
  s.materials.resize(2);
  ImageF height(8, 8, 1);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) height.at(x, y) = float((x * 3 + y) % 5) / 4.0f;
  s.materials[1].bump_map = std::make_shared<const scene::Texture>(height);
  // Spheres with normals and uvs: plain (no tangents) and bump-mapped (tangents).
  for (int i = 0; i < 2; ++i) {
    scene::Object o;
    o.mesh = scene::tessellate(scene::Sphere{{0, 0, 0}, 0.8f}, 20 + 4 * i);
    o.world_from_object = glm::translate(glm::mat4(1.0f), glm::vec3(i ? 0.9f : -0.9f, 0.2f * float(i), 0.3f)) *
                          glm::rotate(glm::mat4(1.0f), 0.7f + float(i), glm::normalize(glm::vec3(1, 2, 3)));
    o.material = i;
    s.objects.push_back(std::move(o));
  }
  s.objects.push_back(grid(9, 6, -1.5f, false));  // no normals: ns = 0, the geometric normal
  s.objects.push_back(grid(7, 5, -1.0f, true));   // cancelling normals (half the width: behind)
  for (glm::vec3& p : s.objects.back().mesh.positions) p.x = p.x * 0.5f - 1.5f;
  s.camera.eye = {0.1f, 0.05f, 4.0f};
  s.camera.target = {0, 0, 0};
  return s;
}

TEST(HitCompletion, EveryFieldIsTheScalarFormulaOnTheBruteForceTriangle) {
  const scene::Scene s = completion_scene();
  const TraceScene ts(s, {.instance_min_triangles = INT_MAX});

  std::vector<WorldTriangle> tris;
  std::vector<glm::vec4> tangents;
  for (int o = 0; o < int(s.objects.size()); ++o) append_world_triangles(s, o, tris, tangents);
  ASSERT_EQ(tris.size(), ts.num_triangles());
  ASSERT_FALSE(tangents.empty());

  const int width = 96, height_px = 64;
  std::vector<Ray> rays;
  for (int y = 0; y < height_px; ++y)
    for (int x = 0; x < width; ++x) rays.push_back(camera_ray(s.camera, width, height_px, x + 0.5, y + 0.5));
  int with_tangent = 0, without_tangent = 0, fallback = 0, packets = 0;
  // t_max = 4.6 cuts some hits off.
  for (const float t_max : {std::numeric_limits<float>::infinity(), 4.6f}) {
    // References: the brute-force nearest triangle below t_max.
    std::vector<int> ref_tri(rays.size(), -1);
    std::vector<Hit> ref(rays.size());
    for (size_t r = 0; r < rays.size(); ++r) {
      const WatertightRay wr(rays[r].origin, rays[r].direction);
      float best = t_max;
      TriangleHit best_th{};
      for (size_t k = 0; k < tris.size(); ++k) {
        TriangleHit th;
        if (intersect_triangle(wr, tris[k].v[0], tris[k].v[1], tris[k].v[2], best, th))
          best = th.t, best_th = th, ref_tri[r] = int(k);
      }
      if (ref_tri[r] < 0) continue;
      const WorldTriangle& tri = tris[size_t(ref_tri[r])];
      ref[r] = scalar_hit(tri, tangents, best_th);
      (tri.tangents >= 0 ? with_tangent : without_tangent)++;
      fallback += glm::length(interpolated_normal(tri, best_th)) == 0;
    }
    // Single rays.
    for (size_t r = 0; r < rays.size(); ++r) {
      Hit h;
      const bool found = ts.intersect(rays[r], t_max, h);
      ASSERT_EQ(found, ref_tri[r] >= 0) << r;
      if (found) expect_same_hit(h, ref[r], "intersect", int(r));
    }
    // 2x2 packets (coherent: traced together).
    for (int y = 0; y < height_px; y += 2)
      for (int x = 0; x < width; x += 2) {
        const size_t idx[4] = {size_t(y * width + x), size_t(y * width + x + 1), size_t((y + 1) * width + x),
                               size_t((y + 1) * width + x + 1)};
        const Ray q[4] = {rays[idx[0]], rays[idx[1]], rays[idx[2]], rays[idx[3]]};
        Hit h[4];
        bool f[4];
        ts.intersect4(q, t_max, h, f);
        int n = 0;
        for (int i = 0; i < 4; ++i) {
          ASSERT_EQ(f[i], ref_tri[idx[i]] >= 0) << idx[i];
          if (f[i]) expect_same_hit(h[i], ref[idx[i]], "intersect4", int(idx[i])), ++n;
        }
        packets += n == 4;
      }
  }
  std::printf("%d hits with tangents, %d without, %d on the geometric-normal fallback; %d packets of 4 hits\n",
              with_tangent, without_tangent, fallback, packets);
  EXPECT_GT(with_tangent, 500);
  EXPECT_GT(without_tangent, 2000);
  EXPECT_GT(fallback, 1000);
  EXPECT_GT(packets, 1000);
}

TEST(HitCompletion, PacketsOfTiedAxesSignedZerosAndMixedAxesGiveTheSingleRayHits) {
  // intersect4 derives the four rays' watertight axes at once: directions with equal
  // |components| (set_axes' ties), signed zeros, axis-aligned ones and packets whose rays
  // differ in kz or in the sign of direction[kz] (traced one by one) must all give
  // intersect()'s hits, every field.
  const scene::Scene s = completion_scene();
  const TraceScene ts(s, {.instance_min_triangles = INT_MAX});
  const float comps[] = {1.0f, -1.0f, 0.5f, -0.5f, 0.0f, -0.0f, 0.25f, -0.25f};
  Pcg32 rng(41);
  auto pick = [&] { return comps[rng.next_u32() % 8]; };
  int hits = 0, packets = 0, shared = 0;
  for (int k = 0; k < 6000; ++k) {
    glm::vec3 base(pick(), pick(), pick());
    if (base == glm::vec3(0)) continue;
    base = glm::normalize(base);
    const glm::vec3 target(rng.uniform_float() * 4 - 2, rng.uniform_float() * 3 - 1.5f, rng.uniform_float() * 2 - 1.5f);
    Ray q[4];
    for (int i = 0; i < 4; ++i) {
      glm::vec3 d = base;
      if (k % 4 == 1 && i == 3) d = glm::normalize(glm::vec3(pick(), pick(), pick()) + glm::vec3(0, 0, 1e-3f));  // mixed
      const glm::vec3 jitter(0.01f * float(i & 1), 0.01f * float(i >> 1), 0.0f);
      q[i] = {target + jitter - 5.0f * d, d};
    }
    Hit h[4];
    bool f[4];
    ts.intersect4(q, std::numeric_limits<float>::infinity(), h, f);
    ++packets;
    int n = 0;
    for (int i = 0; i < 4; ++i) {
      Hit r;
      const bool fr = ts.intersect(q[i], std::numeric_limits<float>::infinity(), r);
      ASSERT_EQ(f[i], fr) << k << " " << i;
      if (fr) expect_same_hit(h[i], r, "intersect4", k), ++hits, ++n;
    }
    shared += n == 4 && k % 4 != 1;
  }
  std::printf("%d packets, %d hits, %d packets of one direction with four hits\n", packets, hits, shared);
  EXPECT_GT(hits, 8000);
  EXPECT_GT(shared, 1000);
}

}  // namespace
}  // namespace cgpipe::raytrace
