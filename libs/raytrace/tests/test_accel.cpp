// Acceleration: the BVH4 holds every primitive once with boxes that contain the primitives;
// instancing (one bottom-level BVH per shared mesh, a top-level BVH over the instances) gives
// the brute-force hits exactly, the flattened scene's hits within float tolerance, and the
// flattened scene's image; memory is O(M + N) for N instances of an M-triangle mesh; four-ray
// packets give the single-ray and brute-force hits.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <climits>
#include <cmath>
#include <cstdio>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/raytrace/bvh4.hpp"
#include "cgpipe/raytrace/intersect.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "cgpipe/scene/primitives.hpp"
#include "cgpipe/scene/texture.hpp"
#include "test_scene_helpers.hpp"

namespace cgpipe::raytrace {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

glm::vec3 rvec(Pcg32& rng, float lo, float hi) {
  return glm::vec3(rng.uniform_float(), rng.uniform_float(), rng.uniform_float()) * (hi - lo) + lo;
}

TEST(Bvh4, EveryPrimitiveOnceInsideItsChildBox) {
  Pcg32 rng(11);
  std::vector<Bbox3f> boxes;
  std::vector<std::array<glm::vec3, 3>> tris;
  for (int i = 0; i < 5000; ++i) {
    glm::vec3 c = rvec(rng, -10, 10);
    std::array<glm::vec3, 3> t{c + rvec(rng, -0.3f, 0.3f), c + rvec(rng, -0.3f, 0.3f), c + rvec(rng, -0.3f, 0.3f)};
    Bbox3f b(t[0], t[1]);
    b.expand(t[2]);
    boxes.push_back(b);
    tris.push_back(t);
  }
  for (int i = 0; i < 50; ++i) boxes.push_back(Bbox3f(glm::vec3(float(i)), glm::vec3(float(i) + 1)));  // "analytic"
  const Bvh bvh = build_bvh(boxes, {.parallel_threshold = 500});
  const Bvh4 b4 = collapse_bvh4(bvh, [&](uint32_t p, glm::vec3 v[3]) {
    if (p >= tris.size()) return false;
    for (int k = 0; k < 3; ++k) v[k] = tris[p][size_t(k)];
    return true;
  });
  std::vector<int> seen(boxes.size(), 0);
  // Walk: each child box must contain every primitive below it.
  std::vector<std::pair<uint32_t, Bbox3f>> todo{{b4.root, Bbox3f(glm::vec3(-1e30f), glm::vec3(1e30f))}};
  while (!todo.empty()) {
    auto [node, box] = todo.back();
    todo.pop_back();
    if (node & kBvh4Leaf) {
      for (uint32_t k = node & ~kBvh4Leaf;; ++k) {
        const PrimPack4& p = b4.packs[k];
        for (int lane = 0; lane < 4; ++lane) {
          if (p.prim[lane] == kNoPrim) continue;
          ++seen[p.prim[lane]];
          EXPECT_TRUE(box.contains(boxes[p.prim[lane]]));
          const bool tri = p.prim[lane] < tris.size();
          EXPECT_EQ(tri, !(p.flags & (1u << lane)));
          if (tri) {
            for (int v = 0; v < 3; ++v)
              for (int a = 0; a < 3; ++a) EXPECT_EQ(p.v[v][a][lane], tris[p.prim[lane]][size_t(v)][a]);
          }
        }
        if (p.flags & kPackLast) break;
      }
      continue;
    }
    ASSERT_LT(node, b4.nodes.size());
    const Bvh4Node& n = b4.nodes[node];
    for (int i = 0; i < 4; ++i) {
      if (n.child[i] == kBvh4Empty) continue;
      Bbox3f cb;
      cb.min = {n.lo[0][i], n.lo[1][i], n.lo[2][i]};
      cb.max = {n.hi[0][i], n.hi[1][i], n.hi[2][i]};
      EXPECT_TRUE(box.contains(cb));
      todo.push_back({n.child[i], cb});
    }
  }
  for (size_t p = 0; p < boxes.size(); ++p) EXPECT_EQ(seen[p], 1) << p;
}

// N objects sharing one M-triangle mesh (a sphere tessellation, closed), with rotations,
// non-uniform scales and one mirror transform; a few analytic objects beside them.
scene::Scene instanced_scene(int n, uint64_t seed) {
  Pcg32 rng(seed);
  scene::Scene s;
  scene::Material half;
  half.name = "half";
  half.transmit = 0.5f;
  s.materials.push_back(half);
  const mesh::IndexedMesh m = scene::tessellate(scene::Sphere{{0, 0, 0}, 0.6f}, 24);
  for (int i = 0; i < n; ++i) {
    scene::Object o;
    o.mesh = m;  // a copy, as the loader makes one per object naming the file
    glm::vec3 scale = rvec(rng, 0.5f, 1.5f);
    if (i == 3) scale.x = -scale.x;  // mirrored
    o.world_from_object = glm::translate(glm::mat4(1.0f), rvec(rng, -5, 5)) *
                          glm::rotate(glm::mat4(1.0f), rng.uniform_float() * 6.0f, glm::normalize(rvec(rng, -1, 1) + 0.01f)) *
                          glm::scale(glm::mat4(1.0f), scale);
    o.material = i % 3 == 0 ? 1 : 0;
    s.objects.push_back(std::move(o));
  }
  scene::Object ball;
  ball.kind = scene::ObjectKind::Sphere;
  ball.shape = scene::Sphere{{1, 1, 1}, 0.7f};
  s.objects.push_back(std::move(ball));
  return s;
}

// The scene build writes each face's fan in parallel at its own place: 6000 faces (several
// parallel chunks) of 3, 4 and 5 corners, each a convex polygon in its own grid cell at its
// own height with its own material, and the same with 2-corner faces mixed in (no triangle; the
// prefix-sum placement). Every face's centre ray must hit that face (height and material), a
// 2-corner face's none, and the count is the sum of size - 2.
TEST(SceneBuild, EveryFaceFanInItsPlace) {
  for (bool with_pairs : {false, true}) {
    scene::Scene s;
    s.materials.resize(3);
    scene::Object o;
    o.kind = scene::ObjectKind::Mesh;
    mesh::IndexedMesh& m = o.mesh;
    const int cols = 100, faces = 6000;
    size_t want_triangles = 0;
    std::vector<int> size_of(faces);
    auto height = [](int f) { return 0.01f * float(f % 7); };
    for (int f = 0; f < faces; ++f) {
      const int k = with_pairs ? 2 + f % 4 : 3 + f % 3;
      size_of[size_t(f)] = k;
      const glm::vec2 c(float(f % cols) + 0.5f, float(f / cols) + 0.5f);
      for (int i = 0; i < k; ++i) {
        const float a = 2.0f * 3.14159265f * float(i) / float(k);
        m.positions.push_back(glm::vec3(c + 0.4f * glm::vec2(std::cos(a), std::sin(a)), height(f)));
        m.face_vertices.push_back(uint32_t(m.positions.size() - 1));
      }
      m.face_offsets.push_back(uint32_t(m.face_vertices.size()));
      m.face_materials.push_back(f % 3);
      want_triangles += size_t(k >= 3 ? k - 2 : 0);
    }
    s.objects.push_back(std::move(o));
    TraceScene ts(s);
    EXPECT_EQ(ts.num_triangles(), want_triangles) << with_pairs;
    int wrong = 0;
    for (int f = 0; f < faces; ++f) {
      const glm::vec2 c(float(f % cols) + 0.5f, float(f / cols) + 0.5f);
      Hit h;
      const bool hit = ts.intersect(Ray{glm::vec3(c, 10.0f), glm::vec3(0, 0, -1)}, kInf, h);
      if (size_of[size_t(f)] < 3) {
        wrong += hit;
        continue;
      }
      wrong += !hit || std::abs(h.t - (10.0f - height(f))) > 1e-4f || h.material != f % 3;
    }
    EXPECT_EQ(wrong, 0) << with_pairs;
  }
}

TEST(Instancing, HitsEqualBruteForceAndTheFlattenedScene) {
  const int n = 40;
  const scene::Scene s = instanced_scene(n, 5);
  const TraceScene inst(s), flat(s, {.instance_min_triangles = INT_MAX});
  const size_t m = s.objects[0].mesh.num_faces();
  ASSERT_GE(m, 64u);
  // O(M + N): one copy of the mesh, N instances, no world-space triangles.
  EXPECT_EQ(inst.num_instances(), size_t(n));
  EXPECT_EQ(inst.num_shared_mesh_triangles(), m);
  EXPECT_EQ(inst.num_triangles(), 0u);
  EXPECT_EQ(flat.num_instances(), 0u);
  EXPECT_EQ(flat.num_triangles(), size_t(n) * m);
  Pcg32 rng(6);
  int hits = 0, differ = 0;
  std::vector<int> seen;
  const int rays = 2000;
  for (int i = 0; i < rays; ++i) {
    Ray r{rvec(rng, -7, 7), glm::normalize(rvec(rng, -1, 1))};
    if (i % 2) {  // aimed near an instance's center
      const glm::vec3 c(s.objects[size_t(rng.uniform_float() * n) % size_t(n)].world_from_object[3]);
      r.direction = glm::normalize(c + rvec(rng, -0.5f, 0.5f) - r.origin);
    }
    if (!std::isfinite(r.direction.x)) continue;
    const float t_max = i % 4 == 0 ? 3.0f : kInf;
    Hit a, b, c;
    const bool ha = inst.intersect(r, t_max, a), hb = inst.intersect_brute_force(r, t_max, b);
    ASSERT_EQ(ha, hb) << i;
    if (ha) {  // the BVHs (top and bottom) find exactly the brute-force hit
      EXPECT_EQ(a.t, b.t) << i;
      EXPECT_EQ(a.object, b.object) << i;
      EXPECT_EQ(a.point, b.point) << i;
    }
    const bool hc = flat.intersect(r, t_max, c);
    if (ha != hc) {  // possible only for rays grazing a silhouette or ending at a surface
      ++differ;
      continue;
    }
    if (!ha) continue;
    ++hits;
    // The flattened scene: the same object and point to float rounding of the transforms.
    EXPECT_EQ(a.object, c.object) << i;
    EXPECT_NEAR(a.t, c.t, 1e-4f * (1 + c.t)) << i;
    EXPECT_LT(glm::length(a.point - c.point), 1e-4f * (1 + glm::length(c.point))) << i;
    EXPECT_GT(glm::dot(a.geometric_normal, c.geometric_normal), 0.9999f) << i;
    EXPECT_GT(glm::dot(a.shading_normal, c.shading_normal), 0.99999f) << i;
    EXPECT_EQ(a.material, c.material) << i;
    // The transformed point's error bound is enough to leave the surface: a ray from the
    // offset point back toward the origin does not hit the same object right away.
    const glm::vec3 back = -r.direction;
    const Ray out{offset_ray_origin(a.point, a.p_error, a.geometric_normal, back), back};
    Hit self;
    if (inst.intersect(out, a.t, self)) {
      EXPECT_FALSE(self.object == a.object && self.t < 1e-3f) << i << " t " << self.t;
    }
    // Shadow queries (transparent instances, each object counted once) agree.
    EXPECT_FLOAT_EQ(inst.transmittance(r, a.t * 0.999f, seen), flat.transmittance(r, a.t * 0.999f, seen)) << i;
    EXPECT_FLOAT_EQ(inst.transmittance(r, kInf, seen), flat.transmittance(r, kInf, seen)) << i;
  }
  std::printf("%d hits, %d hit/miss disagreements with the flattened scene\n", hits, differ);
  EXPECT_GT(hits, 700);
  EXPECT_LE(differ, rays / 1000) << "hit/miss disagreements beyond grazing rays";
}

TEST(Packets, FourRayPacketsGiveTheSingleRayAndBruteForceHits) {
  // A triangle soup, analytic objects, instances and a plane under one BVH.
  scene::Scene s = instanced_scene(8, 9);
  Pcg32 rng(10);
  scene::Object soup;
  for (int i = 0; i < 3000; ++i) {
    const glm::vec3 c = rvec(rng, -5, 5);
    const float size = 0.05f + rng.uniform_float() * 0.6f;
    const uint32_t b = soup.mesh.num_vertices();
    for (int k = 0; k < 3; ++k) soup.mesh.add_vertex(c + rvec(rng, -size, size));
    soup.mesh.add_face({b, b + 1, b + 2});
  }
  s.objects.push_back(std::move(soup));
  scene::Object plane;
  plane.kind = scene::ObjectKind::Plane;
  plane.shape = scene::Plane{{0, -6, 0}, {0, 1, 0}};
  s.objects.push_back(std::move(plane));
  s.camera.eye = {0.5f, 1.0f, 9.0f};
  s.camera.target = {0, 0, 0};
  const TraceScene ts(s);
  int hits = 0, packets = 0;
  for (int k = 0; k < 1500; ++k) {
    Ray r[4];
    if (k % 3 == 0) {  // 2x2 camera pixels
      const int x = int(rng.uniform_float() * 318), y = int(rng.uniform_float() * 238);
      for (int i = 0; i < 4; ++i) r[i] = camera_ray(s.camera, 320, 240, x + (i & 1) + 0.5, y + (i >> 1) + 0.5);
    } else if (k % 3 == 1) {  // one origin, nearby directions
      const glm::vec3 o = rvec(rng, -8, 8), d = rvec(rng, -1, 1);
      for (int i = 0; i < 4; ++i) r[i] = {o, glm::normalize(d + rvec(rng, -0.02f, 0.02f))};
    } else {  // incoherent: traced one by one
      for (int i = 0; i < 4; ++i) r[i] = {rvec(rng, -8, 8), glm::normalize(rvec(rng, -1, 1))};
    }
    bool ok = true;
    for (const Ray& x : r) ok = ok && std::isfinite(x.direction.x);
    if (!ok) continue;
    const float t_max = k % 5 == 0 ? 4.0f : kInf;
    Hit h4[4];
    bool f4[4];
    ts.intersect4(r, t_max, h4, f4);
    ++packets;
    for (int i = 0; i < 4; ++i) {
      Hit a, b;
      const bool fa = ts.intersect(r[i], t_max, a), fb = ts.intersect_brute_force(r[i], t_max, b);
      ASSERT_EQ(fa, fb) << k << " " << i;
      ASSERT_EQ(f4[i], fb) << k << " " << i;
      if (!fb) continue;
      ++hits;
      EXPECT_EQ(h4[i].t, b.t) << k << " " << i;
      EXPECT_EQ(h4[i].point, b.point) << k << " " << i;
      EXPECT_EQ(h4[i].object, b.object) << k << " " << i;
      EXPECT_EQ(h4[i].shading_normal, b.shading_normal) << k << " " << i;
      EXPECT_EQ(a.t, b.t) << k << " " << i;
    }
  }
  EXPECT_GT(hits, 1500);
  EXPECT_GT(packets, 1450);
}

TEST(Instancing, SmallOrSingleMeshesStayFlattened) {
  scene::Scene s = instanced_scene(1, 7);
  EXPECT_EQ(TraceScene(s).num_instances(), 0u);  // used once
  scene::Object box;
  box.mesh = scene::tessellate(scene::Box{glm::vec3(0), glm::vec3(1)}, 1);
  s.objects.push_back(box);
  s.objects.push_back(box);
  const TraceScene ts(s);
  EXPECT_EQ(ts.num_instances(), 0u);  // 12 triangles: under instance_min_triangles
  EXPECT_EQ(TraceScene(s, {.instance_min_triangles = 1}).num_instances(), 2u);
  // Meshes of equal array sizes are compared by content: one moved vertex keeps them apart,
  // and a third mesh of other sizes does not disturb the pair that is equal.
  {
    scene::Scene e;
    e.materials.push_back(scene::Material{});
    scene::Object big;
    big.mesh = scene::tessellate(scene::Sphere{{0, 0, 0}, 1.0f}, 16);
    e.objects.push_back(big);
    e.objects.push_back(big);
    e.objects.back().mesh.positions[5].x += 0.25f;
    EXPECT_EQ(TraceScene(e).num_instances(), 0u);
    e.objects.push_back(big);
    scene::Object other;
    other.mesh = scene::tessellate(scene::Sphere{{3, 0, 0}, 1.0f}, 20);
    e.objects.push_back(other);
    EXPECT_EQ(TraceScene(e).num_instances(), 2u);  // objects 0 and 2
  }
  // A bump-mapped material (per-material triangles and tangents): flattened, and hits equal
  // to the same scene without the second copy being instanced.
  scene::Scene b = instanced_scene(3, 8);
  ImageF height(4, 4, 1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) height.at(x, y) = float((x + y) % 2);
  b.materials[1].bump_map = std::make_shared<const scene::Texture>(height);
  const TraceScene mapped(b);
  EXPECT_EQ(mapped.num_instances(), 2u);  // objects 1 and 2 (material 0); object 0 is bumped
  EXPECT_EQ(mapped.num_triangles(), b.objects[0].mesh.num_faces());
}

TEST(Instancing, WhittedImageEqualsTheFlattenedOne) {
  // The same mesh file named by four objects of the JSON scene.
  const std::string data = CGPIPE_DATA_DIR;
  std::string objects;
  // The bunny is 10 units tall, its base at y = 0: scaled to 1.2 and centred first.
  const std::string fit = R"({"scale": 0.12}, {"translate": [0, -4.8, 0]})";
  const std::string tf[] = {R"([{"translate": [-0.6, 0, 0]}, )" + fit + "]", R"([{"translate": [0.6, 0, 0]}, )" + fit + "]",
                            R"([{"translate": [0, 0.7, -0.5]}, {"rotate": {"axis": [0, 1, 0], "angle": 60}}, )" + fit + "]",
                            R"([{"translate": [0, -0.6, 0.3]}, {"scale": [1.3, 0.8, 1]}, )" + fit + "]"};
  const char* mat[] = {"mirror", "clay", "glass", "clay"};
  for (int i = 0; i < 4; ++i)
    objects += std::string(i ? "," : "") + R"({"mesh": ")" + data + R"(/bunny.obj", "material": ")" + mat[i] +
               R"(", "transform": )" + tf[i] + "}";
  const std::string text = R"({
    "image": {"width": 96, "height": 72, "background": [0.2, 0.3, 0.5]},
    "camera": {"eye": [0, 0.2, 3.2], "target": [0, 0, 0], "fov_y": 45},
    "render": {"renderer": "raytrace", "max_depth": 3},
    "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
               {"type": "point", "position": [2, 3, 3], "color": [0.9, 0.9, 0.9]}],
    "materials": {"clay": {"kd": [0.8, 0.5, 0.3], "ks": [0.3, 0.3, 0.3], "shininess": 20},
                  "mirror": {"kd": [0.1, 0.1, 0.1], "reflect": 0.8},
                  "glass": {"kd": [0, 0, 0], "transmit": 0.8, "reflect": 0.1, "ior": 1.4}},
    "objects": [)" + objects + R"(, {"plane": {"point": [0, -1, 0], "normal": [0, 1, 0]}}]})";
  const scene::Scene s = scene::load_scene_text(text, {});
  const TraceScene inst(s), flat(s, {.instance_min_triangles = INT_MAX});
  ASSERT_EQ(inst.num_instances(), 4u);
  const WhittedOptions opt = WhittedOptions::from_settings(s.render);
  const RenderResult a = render_whitted(inst, s, opt), b = render_whitted(flat, s, opt);
  int off = 0, covered = 0;
  float worst = 0;
  for (int y = 0; y < 72; ++y)
    for (int x = 0; x < 96; ++x) {
      Hit h;
      covered += inst.intersect(camera_ray(s.camera, 96, 72, x + 0.5, y + 0.5), kInf, h) && h.object < 4;
      float d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(a.color.at(x, y, k) - b.color.at(x, y, k)));
      worst = std::max(worst, d);
      off += d > 1.0f / 255;
    }
  EXPECT_GT(covered, 96 * 72 / 5);  // pixels that see a bunny first
  std::printf("instanced vs flattened: %d of %d pixels (%d on bunnies) differ by more than 1/255, max %g\n", off,
              96 * 72, covered, worst);
  // Tolerance: at most 0.5% of the pixels (rays grazing silhouettes, whose hit/miss depends on
  // float rounding of the transformed ray) differ by more than 1/255.
  EXPECT_LE(off, 96 * 72 / 200) << "worst " << worst;
}

}  // namespace
}  // namespace cgpipe::raytrace
