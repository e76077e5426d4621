// TraceScene's path for scenes of at most kSmallScene analytic objects (each object's box
// tested directly, no tree): the nearest hits are brute force's (every object in order) bit
// for bit, and shadow transmittance equals the BVH traversal's over the same objects (the
// scene with objects added far away, so more than kSmallScene, which traverses the tree).
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <limits>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"

namespace cgpipe::raytrace {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

glm::vec3 rvec(Pcg32& rng, float lo, float hi) {
  return glm::vec3(rng.uniform_float(), rng.uniform_float(), rng.uniform_float()) * (hi - lo) + lo;
}

// `n` overlapping spheres, rotated boxes, tilted cylinders and tori in [-2, 2]^3 with
// transmit 0.5, 0.75 or 0 (opaque) by turns: products of those are exact in any order.
void add_objects(scene::Scene& s, Pcg32& rng, int n, glm::vec3 offset) {
  for (int i = 0; i < n; ++i) {
    scene::Object o;
    o.world_from_object = glm::translate(glm::mat4(1.0f), offset + rvec(rng, -2, 2)) *
                          glm::rotate(glm::mat4(1.0f), rng.uniform_float() * 6.0f, glm::normalize(rvec(rng, -1, 1) + 0.01f));
    switch (rng.uniform_int(0, 3)) {
      case 0: o.kind = scene::ObjectKind::Sphere, o.shape = scene::Sphere{{0, 0, 0}, 0.3f + rng.uniform_float()}; break;
      case 1: o.kind = scene::ObjectKind::Box, o.shape = scene::Box{glm::vec3(-0.6f), glm::vec3(0.5f)}; break;
      case 2:
        o.kind = scene::ObjectKind::Cylinder;
        o.shape = scene::Cylinder{{0.1f, 0, 0}, glm::normalize(glm::vec3(0.3f, 1, -0.5f)), 0.4f, 1.2f};
        break;
      default:
        o.kind = scene::ObjectKind::Torus;
        o.shape = scene::Torus{{0, 0, 0}, glm::normalize(rvec(rng, -1, 1) + 0.01f), 0.7f, 0.25f};
        break;
    }
    o.material = int(s.objects.size() % 3);
    s.objects.push_back(std::move(o));
  }
}

scene::Scene base_scene() {
  scene::Scene s;
  s.materials.resize(3);
  s.materials[0].transmit = 0.5f;
  s.materials[1].transmit = 0.75f;
  s.materials[2].transmit = 0.0f;
  scene::Object plane;  // unbounded: tested before the boxes
  plane.kind = scene::ObjectKind::Plane;
  plane.shape = scene::Plane{{0, -2.5f, 0}, {0, 1, 0}};
  s.objects.push_back(std::move(plane));
  return s;
}

TEST(SmallScene, NearestHitsEqualBruteForceAndTransmittanceTheTraversals) {
  int hits = 0, partial = 0;
  for (int n = 1; n <= 8; ++n) {
    Pcg32 rng(uint64_t(500 + n));
    scene::Scene small = base_scene();
    add_objects(small, rng, n, glm::vec3(0));
    scene::Scene big = small;  // the same objects first, then 9 more far away (never hit below)
    add_objects(big, rng, 9, glm::vec3(100, 0, 0));
    const TraceScene ts(small), tb(big);
    std::vector<int> seen;
    for (int i = 0; i < 3000; ++i) {
      Ray r{rvec(rng, -4, 4), glm::normalize(rvec(rng, -1, 1))};
      if (i % 2) r.direction = glm::normalize(rvec(rng, -1.5f, 1.5f) - r.origin);  // through the objects
      if (!std::isfinite(r.direction.x)) continue;
      // (The far objects are more than 50 away from every origin.)
      const float t_max = i % 3 == 0 ? 3.0f : 50.0f;
      Hit a, b, c;
      {
        const bool fi = ts.intersect(r, kInf, a), gi = ts.intersect_brute_force(r, kInf, b);
        ASSERT_EQ(fi, gi) << n << " " << i;
        if (fi) {
          EXPECT_EQ(a.t, b.t) << n << " " << i;
        }
      }
      const bool fa = ts.intersect(r, t_max, a), fb = ts.intersect_brute_force(r, t_max, b);
      const bool fc = tb.intersect(r, t_max, c);
      ASSERT_EQ(fa, fb) << n << " " << i;
      ASSERT_EQ(fa, fc) << n << " " << i;
      if (fa) {
        ++hits;
        EXPECT_EQ(a.t, b.t) << n << " " << i;
        EXPECT_EQ(a.object, b.object) << n << " " << i;
        EXPECT_EQ(a.point, b.point) << n << " " << i;
        EXPECT_EQ(a.geometric_normal, b.geometric_normal) << n << " " << i;
        EXPECT_EQ(a.uv, b.uv) << n << " " << i;
        EXPECT_EQ(a.p_error, b.p_error) << n << " " << i;
        EXPECT_EQ(a.t, c.t) << n << " " << i;
        EXPECT_EQ(a.object, c.object) << n << " " << i;
      }
      const float sa = ts.transmittance(r, t_max, seen), sb = tb.transmittance(r, t_max, seen);
      EXPECT_EQ(sa, sb) << n << " " << i;
      if (sa > 0 && sa < 1) ++partial;
      // No surface is crossed before the nearest hit.
      if (fa) {
        EXPECT_EQ(ts.transmittance(r, a.t * 0.999f, seen), 1.0f) << n << " " << i;
      }
    }
  }
  EXPECT_GT(hits, 8000);
  EXPECT_GT(partial, 1000);
}

}  // namespace
}  // namespace cgpipe::raytrace
