// The BVH4's 4-wide watertight triangle test against the scalar one (intersect_triangle, the
// independent definition): for every lane, the lanes it rejects the scalar test rejects, and
// the hits it completes itself (finish_lane) are the scalar test's bit for bit, also when the
// distance bound drops lane by lane as in a leaf; rays through shared edges and vertices
// (edge functions exactly 0, left to the scalar test) included; single rays and packets; the
// kernels' traversals against brute force (bvh4_lanes_tests.hpp, also run on the portable
// kernels by test_bvh4_lanes_portable.cpp). TraceScene over the bunny and a grid of shared
// edges gives brute force's nearest hits and occlusion.
#define CGPIPE_LANES_SUITE PackLanes
#include "bvh4_lanes_tests.hpp"

#include "cgpipe/raytrace/trace_scene.hpp"
#include "cgpipe/scene/scene_loader.hpp"

namespace cgpipe::raytrace {
namespace {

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
