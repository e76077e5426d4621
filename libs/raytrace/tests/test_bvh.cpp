// BVH: structure invariants (every primitive once, boxes nest) and nearest hits equal to the
// brute-force loop over all primitives on random scenes; same tree for any thread count.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#if defined(__SSE2__) || defined(_M_X64)
#include <xmmintrin.h>
#endif

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/raytrace/bvh.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"

namespace cgpipe::raytrace {
namespace {

glm::vec3 rvec(Pcg32& rng, float lo, float hi) {
  return glm::vec3(rng.uniform_float(), rng.uniform_float(), rng.uniform_float()) * (hi - lo) + lo;
}

// n boxes with corners uniform in [-10, 10]^3 and sides up to max_size.
std::vector<Bbox3f> random_boxes(Pcg32& rng, int n, float max_size) {
  std::vector<Bbox3f> boxes;
  for (int i = 0; i < n; ++i) {
    glm::vec3 c = rvec(rng, -10, 10);
    boxes.emplace_back(c, c + rvec(rng, 0, max_size));
  }
  return boxes;
}

scene::Scene random_scene(uint64_t seed, int triangles, int analytic) {
  Pcg32 rng(seed);
  scene::Scene s;
  scene::Object soup;
  for (int i = 0; i < triangles; ++i) {
    glm::vec3 c = rvec(rng, -5, 5);
    float size = 0.05f + rng.uniform_float() * (i % 10 == 0 ? 3.0f : 0.6f);
    uint32_t b = soup.mesh.num_vertices();
    for (int k = 0; k < 3; ++k) soup.mesh.add_vertex(c + rvec(rng, -size, size));
    soup.mesh.add_face({b, b + 1, b + 2});
  }
  s.objects.push_back(std::move(soup));
  for (int i = 0; i < analytic; ++i) {
    scene::Object o;
    o.world_from_object = glm::translate(glm::mat4(1.0f), rvec(rng, -5, 5)) *
                          glm::rotate(glm::mat4(1.0f), rng.uniform_float() * 6.0f, glm::normalize(rvec(rng, -1, 1) + 0.01f)) *
                          glm::scale(glm::mat4(1.0f), rvec(rng, 0.3f, 1.2f));
    switch (i % 4) {
      case 0: o.kind = scene::ObjectKind::Sphere, o.shape = scene::Sphere{{0, 0, 0}, 0.5f}; break;
      case 1: o.kind = scene::ObjectKind::Box, o.shape = scene::Box{glm::vec3(-0.4f), glm::vec3(0.3f)}; break;
      // Tilted axes too: their exact (disc-extent) boxes must hold every hit.
      case 2:
        o.kind = scene::ObjectKind::Cylinder;
        o.shape = i % 8 == 2 ? scene::Cylinder{} : scene::Cylinder{{0.1f, 0, 0}, glm::normalize(glm::vec3(0.3f, 1, -0.5f)), 0.4f, 0.9f};
        break;
      default:
        o.kind = scene::ObjectKind::Torus;
        o.shape = scene::Torus{{0, 0, 0}, i % 8 == 3 ? glm::vec3(0, 1, 0) : glm::normalize(glm::vec3(0.5f, 0.2f, 1)), 0.6f, 0.2f};
        break;
    }
    s.objects.push_back(std::move(o));
  }
  scene::Object plane;
  plane.kind = scene::ObjectKind::Plane;
  plane.shape = scene::Plane{{0, -6, 0}, {0, 1, 0}};
  s.objects.push_back(std::move(plane));
  return s;
}

TEST(Bvh, InvariantsOnRandomBoxes) {
  Pcg32 rng(1);
  std::vector<Bbox3f> boxes = random_boxes(rng, 20000, 0.5f);
  boxes.push_back(Bbox3f());  // empty: dropped
  for (int i = 0; i < 300; ++i) boxes.emplace_back(glm::vec3(1), glm::vec3(2));  // equal centroids
  Bvh bvh = build_bvh(boxes, {.parallel_threshold = 1000});
  std::vector<int> seen(boxes.size(), 0);
  for (uint32_t i = 0; i < bvh.nodes.size(); ++i) {
    const BvhNode& n = bvh.nodes[i];
    Bbox3f nb(n.min, n.max);
    if (n.leaf()) {
      EXPECT_LE(n.count, 8);
      for (uint32_t k = 0; k < n.count; ++k) {
        uint32_t p = bvh.order[n.offset + k];
        ++seen[p];
        EXPECT_TRUE(nb.contains(boxes[p]));
      }
    } else {
      ASSERT_LT(n.offset, bvh.nodes.size());
      EXPECT_GT(n.offset, i + 1);
      EXPECT_TRUE(nb.contains(Bbox3f(bvh.nodes[i + 1].min, bvh.nodes[i + 1].max)));
      EXPECT_TRUE(nb.contains(Bbox3f(bvh.nodes[n.offset].min, bvh.nodes[n.offset].max)));
    }
  }
  for (size_t p = 0; p < boxes.size(); ++p) EXPECT_EQ(seen[p], boxes[p].empty() ? 0 : 1) << p;
  // SAH beats a single leaf by far.
  EXPECT_LT(bvh.sah_cost(), 0.01 * double(boxes.size()));
}

int tree_depth(const Bvh& bvh, uint32_t node) {
  const BvhNode& n = bvh.nodes[node];
  return n.leaf() ? 1 : 1 + std::max(tree_depth(bvh, node + 1), tree_depth(bvh, n.offset));
}

TEST(Bvh, DepthStaysUnderTheTraversalStackOnAdversarialInput) {
  // Boxes at geometrically shrinking positions (x = 2^-k): each SAH split peels off a few,
  // which would make a tree of depth ~n without the depth limit.
  std::vector<Bbox3f> boxes;
  for (int k = 0; k < 3000; ++k) {
    float x = std::ldexp(1.0f, -(k % 120)) * (1 + float(k / 120) * 1e-3f);
    boxes.emplace_back(glm::vec3(x, 0, 0), glm::vec3(x * 1.0001f, 1, 1));
  }
  Bvh bvh = build_bvh(boxes, {.max_leaf_size = 1});
  EXPECT_LT(tree_depth(bvh, 0), kMaxBvhDepth);
  std::vector<int> seen(boxes.size(), 0);
  for (const BvhNode& n : bvh.nodes)
    for (uint32_t k = 0; k < n.count; ++k) ++seen[bvh.order[n.offset + k]];
  for (int c : seen) EXPECT_EQ(c, 1);
}

TEST(Bvh, SinglesGetLeavesOfTheirOwnWhereSahPays) {
  // 8 x 8 disjoint unit boxes 3 apart (spheres, say), after 400 small triangles' boxes.
  Pcg32 rng(9);
  std::vector<Bbox3f> boxes;
  for (int i = 0; i < 400; ++i) {
    glm::vec3 c = rvec(rng, -30, -20);
    boxes.emplace_back(c, c + rvec(rng, 0, 0.3f));
  }
  const uint32_t first = uint32_t(boxes.size());
  for (int i = 0; i < 64; ++i) {
    glm::vec3 c(3.0f * float(i % 8), 3.0f * float(i / 8), 0.0f);
    boxes.emplace_back(c, c + 1.0f);
  }
  const Bvh plain = build_bvh(boxes), singles = build_bvh(boxes, {.first_single = first});
  int shared = 0, leaves_with_singles = 0;
  for (const Bvh* b : {&plain, &singles}) {
    std::vector<int> seen(boxes.size(), 0);
    for (const BvhNode& n : b->nodes) {
      int s = 0;
      for (uint32_t k = 0; k < n.count; ++k) ++seen[b->order[n.offset + k]], s += b->order[n.offset + k] >= first;
      if (b == &plain) {
        shared += s > 1;
      } else if (s > 0) {
        ++leaves_with_singles;
        EXPECT_EQ(s, 1) << "a single shares a leaf";
      }
    }
    for (int c : seen) EXPECT_EQ(c, 1);
  }
  EXPECT_GT(shared, 0) << "blocks of 4 cost one test: the plain build groups them";
  EXPECT_EQ(leaves_with_singles, 64);
  // No singles (first_single past the end): the default tree, node for node.
  const Bvh none = build_bvh(boxes, {.first_single = uint32_t(boxes.size())});
  ASSERT_EQ(none.nodes.size(), plain.nodes.size());
  EXPECT_EQ(0, std::memcmp(none.nodes.data(), plain.nodes.data(), plain.nodes.size() * sizeof(BvhNode)));
  EXPECT_EQ(none.order, plain.order);
}

// The binned SAH tree by its definition, evaluated directly: per node and candidate plane,
// both sides' boxes and counts from a loop over the primitives (no bins, no sweeps, no SIMD).
// Bins: nb = clamp(4 + n / 20, 2, 32) per axis over the doubled centroids c = lo + hi,
// bin = trunc(clamp((c - cmin) * 0.99 nb / extent, 0, nb - 1)); cost of a split
// 1 + (blocks(L) area(L) + blocks(R) area(R)) / area(node), blocks = ceil(n / 4) + singles;
// a leaf when n <= max_leaf and no plane is cheaper than blocks(n), else the cheapest plane (first in
// axis-then-plane order), else the median of the widest centroid axis by (c, index).
struct RefNode {
  Bbox3f box;
  std::vector<uint32_t> prims;  // leaves, sorted
  std::unique_ptr<RefNode> kid[2];
};

float ref_area(const Bbox3f& b) {
  const glm::vec3 d = b.max - b.min;
  return 2 * (d.x * d.y + d.y * d.z + d.z * d.x);
}

std::unique_ptr<RefNode> ref_build(const std::vector<Bbox3f>& boxes, std::vector<uint32_t> ids, uint32_t first_single,
                                   uint32_t max_leaf) {
  auto node = std::make_unique<RefNode>();
  Bbox3f cb;
  uint32_t singles = 0;
  auto cen = [&](uint32_t i, int a) { return boxes[i].min[a] + boxes[i].max[a]; };
  for (uint32_t i : ids) {
    node->box.expand(boxes[i]);
    cb.expand(boxes[i].min + boxes[i].max);
    singles += i >= first_single;
  }
  const uint32_t n = uint32_t(ids.size());
  auto blocks = [&](uint32_t c, uint32_t s) { return float((c - s + 3) / 4 + s); };
  auto leaf = [&] {
    node->prims = ids;
    std::sort(node->prims.begin(), node->prims.end());
    return std::move(node);
  };
  if (n <= 1 || (singles == 0 && n <= std::min(4u, max_leaf))) return leaf();
  const int nb = std::clamp(int(std::min<uint32_t>(4 + n / 20, 32)), 2, 64);
  const glm::vec3 ext = cb.max - cb.min;
  float best = n <= max_leaf ? blocks(n, singles) : std::numeric_limits<float>::infinity();
  int best_axis = -1, best_pos = 0;
  auto bin = [&](uint32_t i, int a) {
    float f = (cen(i, a) - cb.min[a]) * (0.99f * float(nb) / ext[a]);
    f = f > 0 ? f : 0;
    return int(f < float(nb - 1) ? f : float(nb - 1));
  };
  const float inv_area = 1.0f / std::max(ref_area(node->box), 1e-30f);
  for (int a = 0; a < 3; ++a) {
    if (!(ext[a] > 0)) continue;
    for (int p = 0; p + 1 < nb; ++p) {
      Bbox3f l, r;
      uint32_t nl = 0, sl = 0, sr = 0;
      for (uint32_t i : ids) {
        const bool left = bin(i, a) <= p;
        (left ? l : r).expand(boxes[i]);
        nl += left;
        (left ? sl : sr) += i >= first_single;
      }
      if (nl == 0 || nl == n) continue;
      const float cost = 1.0f + (blocks(nl, sl) * ref_area(l) + blocks(n - nl, sr) * ref_area(r)) * inv_area;
      if (cost < best) best = cost, best_axis = a, best_pos = p;
    }
  }
  std::vector<uint32_t> side[2];
  if (best_axis >= 0) {
    for (uint32_t i : ids) side[bin(i, best_axis) <= best_pos ? 0 : 1].push_back(i);
  } else {
    if (n <= max_leaf) return leaf();
    const int a = ext.x >= ext.y ? (ext.x >= ext.z ? 0 : 2) : (ext.y >= ext.z ? 1 : 2);
    std::sort(ids.begin(), ids.end(), [&](uint32_t x, uint32_t y) {
      return cen(x, a) < cen(y, a) || (cen(x, a) == cen(y, a) && x < y);
    });
    side[0].assign(ids.begin(), ids.begin() + n / 2);
    side[1].assign(ids.begin() + n / 2, ids.end());
  }
  for (int k = 0; k < 2; ++k) node->kid[k] = ref_build(boxes, std::move(side[k]), first_single, max_leaf);
  return node;
}

void expect_tree_equal(const Bvh& bvh, uint32_t i, const RefNode& ref, int& mismatches) {
  const BvhNode& n = bvh.nodes[i];
  if (n.min != ref.box.min || n.max != ref.box.max || n.leaf() != !ref.prims.empty()) {
    ++mismatches;
    return;
  }
  if (n.leaf()) {
    std::vector<uint32_t> got(bvh.order.begin() + n.offset, bvh.order.begin() + n.offset + n.count);
    std::sort(got.begin(), got.end());
    mismatches += got != ref.prims;
    return;
  }
  expect_tree_equal(bvh, i + 1, *ref.kid[0], mismatches);
  expect_tree_equal(bvh, n.offset, *ref.kid[1], mismatches);
}

TEST(Bvh, TreeEqualsTheBinnedSahDefinition) {
  Pcg32 rng(17);
  std::vector<Bbox3f> boxes;
  for (int i = 0; i < 3000; ++i) {  // small and a few large boxes, clustered
    glm::vec3 c = rvec(rng, -10, 10) * (i % 3 == 0 ? 0.1f : 1.0f);
    boxes.emplace_back(c, c + rvec(rng, 0, i % 50 == 0 ? 6.0f : 0.4f));
  }
  for (int i = 0; i < 40; ++i) boxes.emplace_back(glm::vec3(3), glm::vec3(4 + 0.01f * float(i)));  // nearly equal centroids
  for (int i = 0; i < 30; ++i) boxes.emplace_back(glm::vec3(-2), glm::vec3(-1));  // equal centroids: median splits
  const uint32_t first_single = uint32_t(boxes.size());
  for (int i = 0; i < 50; ++i) {
    glm::vec3 c = rvec(rng, -12, 12);
    boxes.emplace_back(c, c + rvec(rng, 0.5f, 2));
  }
  for (int max_leaf : {BvhOptions{}.max_leaf_size, 8})  // the default (4) and larger leaves
    for (uint32_t fs : {uint32_t(boxes.size()), first_single}) {
      std::vector<uint32_t> ids(boxes.size());
      for (uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
      const auto ref = ref_build(boxes, ids, fs, uint32_t(max_leaf));
      for (int threshold : {64, 1 << 30}) {
        const Bvh bvh = build_bvh(boxes, {.max_leaf_size = max_leaf, .first_single = fs, .parallel_threshold = threshold});
        int mismatches = 0;
        expect_tree_equal(bvh, 0, *ref, mismatches);
        EXPECT_EQ(mismatches, 0) << "max_leaf " << max_leaf << " first_single " << fs << " threshold " << threshold;
      }
    }
}

#if defined(__SSE2__) || defined(_M_X64)
// A caller running with denormals-are-zero and flush-to-zero (what -ffast-math programs and
// Embree's advice set) gets the same tree: the builder keeps bin counts in float lanes, which
// must never be denormal (a count kept as raw small integer bits was flushed to 0 and aborted).
TEST(Bvh, SameTreeWithDenormalsAreZero) {
  Pcg32 rng(11);
  std::vector<Bbox3f> boxes = random_boxes(rng, 30000, 0.2f);
  ThreadLimit one(1);  // the flags are the calling thread's
  const Bvh normal = build_bvh(boxes);
  const unsigned csr = _mm_getcsr();
  _mm_setcsr(csr | 0x8040);  // DAZ | FTZ
  const Bvh daz = build_bvh(boxes);
  _mm_setcsr(csr);
  ASSERT_EQ(daz.nodes.size(), normal.nodes.size());
  EXPECT_EQ(daz.order, normal.order);
  EXPECT_EQ(0, std::memcmp(daz.nodes.data(), normal.nodes.data(), normal.nodes.size() * sizeof(BvhNode)));
}
#endif

TEST(Bvh, SameTreeForAnyThreadCount) {
  Pcg32 rng(2);
  std::vector<Bbox3f> boxes = random_boxes(rng, 50000, 0.2f);
  auto expect_same = [](const Bvh& a, const Bvh& b) {
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    EXPECT_EQ(a.order, b.order);
    EXPECT_EQ(0, std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(BvhNode)));
  };
  Bvh a, b, serial, fine;
  {
    ThreadLimit one(1);
    a = build_bvh(boxes);
  }
  {
    ThreadLimit two(2);
    b = build_bvh(boxes);
    // No subtree built apart (one node array) and very many (flattened at the end).
    serial = build_bvh(boxes, {.parallel_threshold = 1 << 30});
    fine = build_bvh(boxes, {.parallel_threshold = 16});
  }
  expect_same(a, b);
  expect_same(a, serial);
  expect_same(a, fine);
}

TEST(Bvh, EmptyBoxesAreDroppedAsIfNeverGiven) {
  // Empty boxes scattered over several of the builder's preparation chunks (2^15 boxes): the
  // tree is the one of the non-empty boxes alone, node for node, with indices mapped back.
  Pcg32 rng(5);
  std::vector<Bbox3f> all, kept;
  std::vector<uint32_t> index_of_kept;
  for (uint32_t i = 0; i < 90000; ++i) {
    if (i % 977 == 3 || (i >= 40000 && i < 40100)) {
      all.push_back(Bbox3f());
      continue;
    }
    glm::vec3 c = rvec(rng, -10, 10);
    all.emplace_back(c, c + rvec(rng, 0, 0.3f));
    kept.push_back(all.back());
    index_of_kept.push_back(i);
  }
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    const Bvh a = build_bvh(all), b = build_bvh(kept);
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    EXPECT_EQ(0, std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(BvhNode)));
    ASSERT_EQ(a.order.size(), b.order.size());
    int wrong = 0;
    for (size_t k = 0; k < a.order.size(); ++k) wrong += a.order[k] != index_of_kept[b.order[k]];
    EXPECT_EQ(wrong, 0) << threads;
  }
}

TEST(Bvh, NearestHitEqualsBruteForce) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    scene::Scene s = random_scene(seed, 3000, 40);
    TraceScene ts(s, {.max_leaf_size = int(seed * 2)});
    Pcg32 rng(seed + 100);
    int hits = 0;
    for (int i = 0; i < 4000; ++i) {
      Ray r{rvec(rng, -8, 8), glm::normalize(rvec(rng, -1, 1))};
      if (!std::isfinite(r.direction.x)) continue;
      float t_max = i % 5 == 0 ? 4.0f : std::numeric_limits<float>::infinity();
      Hit a, b;
      bool ha = ts.intersect(r, t_max, a), hb = ts.intersect_brute_force(r, t_max, b);
      ASSERT_EQ(ha, hb) << "seed " << seed << " ray " << i;
      if (!ha) continue;
      ++hits;
      EXPECT_EQ(a.t, b.t) << "seed " << seed << " ray " << i;
      EXPECT_EQ(a.point, b.point);
      // The surface of the nearest analytic candidate is completed once, after the traversal
      // (intersect_t, then surface_at); brute force completes every hit as it finds it.
      EXPECT_EQ(a.object, b.object);
      EXPECT_EQ(a.geometric_normal, b.geometric_normal);
      EXPECT_EQ(a.shading_normal, b.shading_normal);
      EXPECT_EQ(a.uv, b.uv);
      EXPECT_EQ(a.p_error, b.p_error);
      // Shadow query agrees: everything is opaque here.
      std::vector<int> seen;
      EXPECT_EQ(ts.transmittance(r, t_max, seen), 0.0f);
      EXPECT_EQ(ts.transmittance(r, a.t * 0.999f, seen), 1.0f) << "nothing before the nearest hit";
    }
    EXPECT_GT(hits, 1000);
  }
}

TEST(Bvh, TiltedCylinderAndTorusBoxesHoldEveryHit) {
  // One object each, so the root box is the object's: every brute-force hit of rays aimed
  // through it must lie inside (the boxes are the exact disc extents, barely padded), and
  // the box must be tight (touched by hits on every side, to 2%).
  Pcg32 rng(3);
  for (int k = 0; k < 6; ++k) {
    scene::Scene s;
    scene::Object o;
    const glm::vec3 axis = glm::normalize(rvec(rng, -1, 1));
    if (k % 2) o.kind = scene::ObjectKind::Torus, o.shape = scene::Torus{rvec(rng, -1, 1), axis, 0.7f, 0.25f};
    else o.kind = scene::ObjectKind::Cylinder, o.shape = scene::Cylinder{rvec(rng, -1, 1), axis, 0.5f, 1.3f};
    s.objects.push_back(std::move(o));
    TraceScene ts(s);
    const glm::vec3 lo = ts.bvh().nodes[0].min, hi = ts.bvh().nodes[0].max;
    glm::vec3 seen_lo(std::numeric_limits<float>::infinity()), seen_hi(-std::numeric_limits<float>::infinity());
    for (int i = 0; i < 20000; ++i) {
      const glm::vec3 target = lo + (hi - lo) * rvec(rng, 0, 1);
      const glm::vec3 origin = target + 6.0f * glm::normalize(rvec(rng, -1, 1));
      Ray r{origin, glm::normalize(target - origin)};
      Hit a, b;
      const bool ha = ts.intersect(r, std::numeric_limits<float>::infinity(), a);
      const bool hb = ts.intersect_brute_force(r, std::numeric_limits<float>::infinity(), b);
      ASSERT_EQ(ha, hb) << k << " " << i;
      if (!hb) continue;
      EXPECT_EQ(a.t, b.t);
      for (int ax = 0; ax < 3; ++ax) {
        EXPECT_GE(b.point[ax], lo[ax]) << k << " " << i;
        EXPECT_LE(b.point[ax], hi[ax]) << k << " " << i;
      }
      seen_lo = glm::min(seen_lo, b.point), seen_hi = glm::max(seen_hi, b.point);
    }
    for (int ax = 0; ax < 3; ++ax) {
      EXPECT_LT(seen_lo[ax] - lo[ax], 0.02f * (hi[ax] - lo[ax])) << k;
      EXPECT_LT(hi[ax] - seen_hi[ax], 0.02f * (hi[ax] - lo[ax])) << k;
    }
  }
}

TEST(Camera, RaysThroughPixelCenters) {
  scene::Camera cam;
  cam.eye = {1, 2, 3};
  cam.target = {0, 0, 0};
  cam.fov_y = 60;
  // The center of a 2x2 image is the viewing direction; the ray through window (x, y)
  // projects back to (x, y) by the scene's clip_from_world (the rasterizer's matrix).
  Ray c = camera_ray(cam, 2, 2, 1.0, 1.0);
  EXPECT_NEAR(glm::dot(c.direction, cam.forward()), 1.0f, 1e-6f);
  const glm::mat4 clip = cam.clip_from_world(4.0f / 3.0f);
  Pcg32 rng(4);
  for (int proj = 0; proj < 2; ++proj) {
    cam.projection = proj ? scene::Projection::Orthographic : scene::Projection::Perspective;
    const glm::mat4 m = cam.clip_from_world(4.0f / 3.0f);
    (void)clip;
    for (int i = 0; i < 200; ++i) {
      double x = rng.uniform_double() * 640, y = rng.uniform_double() * 480;
      Ray r = camera_ray(cam, 640, 480, x, y);
      glm::vec4 p = m * glm::vec4(r.origin + 5.0f * r.direction, 1.0f);
      EXPECT_NEAR((p.x / p.w * 0.5 + 0.5) * 640, x, 1e-3);
      EXPECT_NEAR((p.y / p.w * 0.5 + 0.5) * 480, y, 1e-3);
      if (proj) {
        EXPECT_NEAR(glm::dot(r.origin - cam.eye, cam.forward()), 0.0f, 1e-5f);
      } else {
        EXPECT_EQ(r.origin, cam.eye);
      }
    }
  }
}

}  // namespace
}  // namespace cgpipe::raytrace
