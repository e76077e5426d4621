// CSG by ray intervals against point membership (the tree's inside tests evaluated directly):
// every reported boundary separates outside from inside along the ray; the first hit agrees
// with a brute-force march of the membership function; normals (also on subtracted surfaces)
// point from inside to outside; spans are inside and gaps outside; bounds hold the solid.
// Scene level: BVH traversal against brute force, per-leaf materials, shadow rays through a
// box-minus-sphere, nothing for the rasterizer; a golden image of the three operations.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raytrace/csg.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "golden.hpp"
#include "test_scene_helpers.hpp"

namespace cgpipe::raytrace {
namespace {

using scene::CsgNode;
using scene::CsgOp;

int add_leaf(scene::Csg& c, scene::CsgLeafShape s, glm::mat4 m = glm::mat4(1.0f), int material = -1) {
  CsgNode n;
  n.shape = s;
  n.parent_from_node = m;
  n.material = material;
  c.nodes.push_back(n);
  return int(c.nodes.size()) - 1;
}
// Appends an operation node whose children are filled by the callbacks (appended after it).
template <class A, class B>
int add_op(scene::Csg& c, CsgOp op, A a, B b, glm::mat4 m = glm::mat4(1.0f)) {
  CsgNode n;
  n.leaf = false;
  n.op = op;
  n.parent_from_node = m;
  c.nodes.push_back(n);
  const int i = int(c.nodes.size()) - 1;
  const int ia = a(c);
  const int ib = b(c);
  c.nodes[size_t(i)].a = ia;
  c.nodes[size_t(i)].b = ib;
  return i;
}

const scene::Box kUnitBox{glm::vec3(-1), glm::vec3(1)};

// The trees the membership tests walk: each operation, nesting with transforms, every leaf
// type (torus: two spans; a plane as a half-space inside an intersection).
std::vector<scene::Csg> test_trees() {
  std::vector<scene::Csg> out;
  auto leaf = [](scene::CsgLeafShape s, glm::mat4 m = glm::mat4(1.0f)) {
    return [=](scene::Csg& c) { return add_leaf(c, s, m); };
  };
  {
    scene::Csg c;  // box minus sphere (SPEC's example, with the sphere poking out of the faces)
    add_op(c, CsgOp::Difference, leaf(kUnitBox), leaf(scene::Sphere{{0, 0, 0}, 1.3f}));
    out.push_back(c);
  }
  {
    scene::Csg c;  // sphere and box
    add_op(c, CsgOp::Intersection, leaf(scene::Sphere{{0.2f, 0, 0}, 1.25f}), leaf(kUnitBox));
    out.push_back(c);
  }
  {
    scene::Csg c;  // a union of a torus and a tilted cylinder through its hole
    add_op(c, CsgOp::Union, leaf(scene::Torus{{0, 0, 0}, {0, 1, 0}, 1.0f, 0.35f}),
           leaf(scene::Cylinder{{0, -1.2f, 0}, glm::normalize(glm::vec3(0.3f, 1, 0)), 0.4f, 2.4f}));
    out.push_back(c);
  }
  {
    scene::Csg c;  // (rotated box - (cylinder u torus)) n half-space: nested, flips twice
    const glm::mat4 rot = glm::rotate(glm::mat4(1.0f), 0.6f, glm::normalize(glm::vec3(1, 2, 0.5f)));
    add_op(
        c, CsgOp::Intersection,
        [&](scene::Csg& cc) {
          return add_op(cc, CsgOp::Difference, leaf(scene::Box{glm::vec3(-1.1f), glm::vec3(1.1f)}, rot),
                        [&](scene::Csg& c3) {
                          return add_op(c3, CsgOp::Union,
                                        leaf(scene::Cylinder{{0, 0, -2}, {0, 0, 1}, 0.5f, 4.0f}),
                                        leaf(scene::Torus{{0, 0, 0}, {1, 0, 0}, 0.9f, 0.3f},
                                             glm::scale(glm::mat4(1.0f), glm::vec3(1.2f, 1.0f, 1.0f))));
                        });
        },
        leaf(scene::Plane{{0, 0.4f, 0}, glm::normalize(glm::vec3(0.2f, 1, 0.1f))}));
    out.push_back(c);
  }
  {
    scene::Csg c;  // a - (b - c): c's surface is an outer surface again
    add_op(c, CsgOp::Difference, leaf(scene::Sphere{{0, 0, 0}, 1.2f}), [&](scene::Csg& cc) {
      return add_op(cc, CsgOp::Difference, leaf(scene::Box{glm::vec3(-2, -0.4f, -2), glm::vec3(2, 0.4f, 2)}),
                    leaf(scene::Sphere{{0, 0, 0}, 0.6f}));
    });
    out.push_back(c);
  }
  return out;
}

// A ray from a random point on a sphere of radius 4 toward a random point near the origin.
void random_ray(Pcg32& rng, glm::dvec3& o, glm::dvec3& d) {
  auto unit = [&] {
    for (;;) {
      glm::dvec3 v(2 * rng.uniform_double() - 1, 2 * rng.uniform_double() - 1, 2 * rng.uniform_double() - 1);
      double l = glm::length(v);
      if (l > 1e-3 && l <= 1) return v / l;
    }
  };
  o = 4.0 * unit();
  const glm::dvec3 target = 1.2 * rng.uniform_double() * unit();
  d = glm::normalize(target - o);
}

TEST(Csg, EveryBoundarySeparatesOutsideFromInside) {
  Pcg32 rng(7);
  const double eps = 1e-6;
  int tree_index = 0, carved = 0;
  for (const scene::Csg& tree : test_trees()) {
    CsgSolid solid(tree);
    int boundaries = 0, entries = 0;
    for (int r = 0; r < 1500; ++r) {
      glm::dvec3 o, d;
      random_ray(rng, o, d);
      double t_min = 0;
      CsgHit h;
      for (int k = 0; k < 64 && solid.intersect(o, d, t_min, 1e30, h); ++k) {
        const bool before = solid.inside(o + (h.t - eps) * d), after = solid.inside(o + (h.t + eps) * d);
        EXPECT_NE(before, after) << "t " << h.t;
        EXPECT_EQ(after, h.entering) << "t " << h.t;
        // The normal points out of the solid: the entry side faces the ray.
        EXPECT_EQ(glm::dot(h.normal, d) < 0, h.entering) << "t " << h.t;
        EXPECT_FALSE(solid.inside(h.point + 1e-5 * h.normal));
        EXPECT_TRUE(solid.inside(h.point - 1e-5 * h.normal));
        EXPECT_LT(glm::length(h.point - (o + h.t * d)), 1e-9);
        ++boundaries;
        entries += h.entering;
        // Tree 0's subtracted sphere (radius 1.3): its normals point to the center, into the hole.
        if (tree_index == 0 && std::abs(glm::length(h.point) - 1.3) < 1e-6) {
          ++carved;
          EXPECT_GT(glm::dot(h.normal, -glm::normalize(h.point)), 1 - 1e-9);
        }
        t_min = h.t;
      }
    }
    EXPECT_GT(boundaries, 1000);
    EXPECT_EQ(2 * entries, boundaries);  // closed solids: every entry has its exit
    ++tree_index;
  }
  EXPECT_GT(carved, 200);
}

// The march reference: membership at steps of h from t = 0; the first change is the first
// boundary to within a step. A sliver thinner than a step can be stepped over: then the
// intervals' first span must be that thin.
TEST(Csg, FirstHitAgreesWithAMembershipMarch) {
  Pcg32 rng(11);
  const double h = 1e-3;
  for (const scene::Csg& tree : test_trees()) {
    CsgSolid solid(tree);
    int hits = 0;
    for (int r = 0; r < 300; ++r) {
      glm::dvec3 o, d;
      random_ray(rng, o, d);
      double t_march = -1;
      const bool start = solid.inside(o);
      for (double t = h; t < 8.0; t += h)
        if (solid.inside(o + t * d) != start) {
          t_march = t;
          break;
        }
      CsgHit hit;
      const bool found = solid.intersect(o, d, 0, 8.0, hit);
      if (t_march < 0) {
        if (found) {  // stepped over: the solid there is thinner than a step
          CsgHit next;
          ASSERT_TRUE(solid.intersect(o, d, hit.t, 8.0, next));
          EXPECT_LT(next.t - hit.t, h);
        }
        continue;
      }
      ASSERT_TRUE(found) << "march crossed at " << t_march;
      ++hits;
      if (!(hit.t <= t_march && hit.t > t_march - h)) {
        CsgHit next;
        ASSERT_TRUE(solid.intersect(o, d, hit.t, 8.0, next));
        EXPECT_LT(next.t - hit.t, h) << "interval hit " << hit.t << " march " << t_march;
      }
    }
    EXPECT_GT(hits, 100);
  }
}

TEST(Csg, SpansAreInsideAndGapsOutside) {
  Pcg32 rng(3);
  for (const scene::Csg& tree : test_trees()) {
    CsgSolid solid(tree);
    CsgSpan spans[kMaxCsgSpans];
    for (int r = 0; r < 500; ++r) {
      glm::dvec3 o, d;
      random_ray(rng, o, d);
      const int n = solid.spans(o, d, spans);
      for (int i = 0; i < n; ++i) {
        ASSERT_LT(spans[i].in.t, spans[i].out.t);
        if (i > 0) { ASSERT_LT(spans[i - 1].out.t, spans[i].in.t); }
        const double lo = std::max(spans[i].in.t, -10.0), hi = std::min(spans[i].out.t, 10.0);
        for (double f : {0.1, 0.5, 0.9}) EXPECT_TRUE(solid.inside(o + (lo + f * (hi - lo)) * d));
        const double gap_end = i + 1 < n ? spans[i + 1].in.t : hi + 1.0;
        if (hi < 10.0) { EXPECT_FALSE(solid.inside(o + 0.5 * (hi + gap_end) * d)); }
      }
      if (n > 0 && spans[0].in.t > -10.0) { EXPECT_FALSE(solid.inside(o + (spans[0].in.t - 0.5) * d)); }
      if (n == 0) { EXPECT_FALSE(solid.inside(o + 4.0 * d)); }
    }
  }
}

// Bounds: union both boxes, intersection the overlap, difference a's; every inside grid point
// lies in them, and the half-space tree is bounded only through its intersection.
TEST(Csg, BoundsHoldTheSolid) {
  const std::vector<scene::Csg> trees = test_trees();
  for (const scene::Csg& tree : trees) {
    CsgSolid solid(tree);
    ASSERT_TRUE(solid.bounded());
    const Bbox3f b = solid.bounds();
    int inside = 0;
    for (double x = -2; x <= 2; x += 0.05)
      for (double y = -2; y <= 2; y += 0.05)
        for (double z = -2; z <= 2; z += 0.1)
          if (solid.inside({x, y, z})) {
            ++inside;
            EXPECT_TRUE(b.contains(glm::vec3(x, y, z))) << x << " " << y << " " << z;
          }
    EXPECT_GT(inside, 100);
  }
  // Box minus sphere: the box's bounds; sphere and box: the box (inside the sphere's).
  EXPECT_NEAR(CsgSolid(trees[0]).bounds().max.x, 1.0f, 1e-4f);
  EXPECT_NEAR(CsgSolid(trees[1]).bounds().min.x, -1.0f, 1e-4f);
  scene::Csg open;
  add_op(open, CsgOp::Union, [](scene::Csg& c) { return add_leaf(c, kUnitBox); },
         [](scene::Csg& c) { return add_leaf(c, scene::Plane{}); });
  EXPECT_FALSE(CsgSolid(open).bounded());
}

// Spans are merged by the tie rule: touching boxes make one span, equal boxes subtract to none.
TEST(Csg, CoincidentEndsMergeOrCancel) {
  scene::Csg touching, same;
  add_op(touching, CsgOp::Union, [](scene::Csg& c) { return add_leaf(c, scene::Box{{-1, -1, -1}, {0, 1, 1}}); },
         [](scene::Csg& c) { return add_leaf(c, scene::Box{{0, -1, -1}, {1, 1, 1}}); });
  add_op(same, CsgOp::Difference, [](scene::Csg& c) { return add_leaf(c, kUnitBox); },
         [](scene::Csg& c) { return add_leaf(c, kUnitBox); });
  CsgSpan s[kMaxCsgSpans];
  ASSERT_EQ(CsgSolid(touching).spans({-5, 0.1, 0.2}, {1, 0, 0}, s), 1);
  EXPECT_DOUBLE_EQ(s[0].in.t, 4.0);
  EXPECT_DOUBLE_EQ(s[0].out.t, 6.0);
  EXPECT_EQ(CsgSolid(same).spans({-5, 0.1, 0.2}, {1, 0, 0}, s), 0);
}

TEST(Csg, BadTreesAreRefused) {
  scene::Csg empty;
  EXPECT_THROW(CsgSolid{empty}, Error);
  scene::Csg cyc;
  CsgNode op;
  op.leaf = false;
  op.a = 0;
  op.b = 1;
  cyc.nodes = {op, CsgNode{}};
  EXPECT_THROW(CsgSolid{cyc}, Error);
  scene::Csg singular;
  add_leaf(singular, kUnitBox, glm::scale(glm::mat4(1.0f), glm::vec3(1, 0, 1)));
  EXPECT_THROW(CsgSolid{singular}, Error);
}

const char* kScene = R"({
  "image": {"width": 160, "height": 96, "background": [0.2, 0.25, 0.35]},
  "camera": {"eye": [0, 2.6, 6.2], "target": [0, 0.5, 0], "fov_y": 40},
  "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]},
             {"type": "point", "position": [-3, 6, 5], "color": [0.9, 0.9, 0.85]}],
  "materials": {"floor": {"kd": [0.7, 0.7, 0.7]},
                "clay": {"kd": [0.8, 0.6, 0.4], "ks": [0.3, 0.3, 0.3], "shininess": 30},
                "red": {"kd": [0.85, 0.15, 0.1], "ks": [0.3, 0.3, 0.3], "shininess": 30},
                "teal": {"kd": [0.1, 0.6, 0.6], "ks": [0.4, 0.4, 0.4], "shininess": 60}},
  "objects": [
    {"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"},
    {"csg": {"op": "difference", "a": {"box": {"min": [-0.7, 0, -0.7], "max": [0.7, 1.4, 0.7]}},
             "b": {"sphere": {"center": [0, 0.7, 0], "radius": 0.9}, "material": "red"}},
     "material": "clay", "transform": [{"translate": [-1.9, 0, 0]}, {"rotate": {"axis": [0, 1, 0], "angle": 30}}]},
    {"csg": {"op": "intersection", "a": {"sphere": {"center": [0, 0.7, 0], "radius": 0.9}},
             "b": {"box": {"min": [-0.7, 0, -0.7], "max": [0.7, 1.4, 0.7]}}},
     "material": "teal", "transform": {"rotate": {"axis": [0, 1, 0], "angle": 30}}},
    {"csg": {"op": "union", "a": {"torus": {"center": [0, 0.3, 0], "major": 0.6, "minor": 0.22}},
             "b": {"cylinder": {"base": [0, 0, 0], "radius": 0.25, "height": 1.5}, "material": "red"}},
     "material": "clay", "transform": {"translate": [1.9, 0, 0]}}]})";

TEST(Csg, SceneTraversalMatchesBruteForceAndCarriesLeafMaterials) {
  scene::Scene s = testing::scene_from_json(kScene);
  TraceScene ts(s);
  Pcg32 rng(5);
  int csg_hits = 0, red = 0;
  for (int i = 0; i < 4000; ++i) {
    Ray ray = camera_ray(s.camera, 160, 96, 160 * rng.uniform_double(), 96 * rng.uniform_double());
    Hit a, b;
    const bool fa = ts.intersect(ray, 1e30f, a), fb = ts.intersect_brute_force(ray, 1e30f, b);
    ASSERT_EQ(fa, fb);
    if (!fa) continue;
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.object, b.object);
    if (a.object == 0) continue;
    ++csg_hits;
    EXPECT_LT(glm::dot(a.geometric_normal, ray.direction), 0);  // camera rays enter
    // The hit against the tree itself, in its object frame.
    const scene::Object& ob = s.objects[size_t(a.object)];
    CsgSolid solid(std::get<scene::Csg>(ob.shape));
    const glm::dmat4 ow = glm::inverse(glm::dmat4(ob.world_from_object));
    CsgHit ch;
    ASSERT_TRUE(solid.intersect(glm::dvec3(ow * glm::dvec4(glm::dvec3(ray.origin), 1)),
                                glm::dvec3(ow * glm::dvec4(glm::dvec3(ray.direction), 0)), 0, 1e30, ch));
    EXPECT_NEAR(a.t, ch.t, 1e-5 * ch.t);
    // Leaf materials: red on the carved sphere surface (|p - c| = 0.9) and the cylinder.
    const glm::dvec3 p(ow * glm::dvec4(glm::dvec3(a.point), 1));
    const bool on_sphere = a.object == 1 && std::abs(glm::length(p - glm::dvec3(0, 0.7, 0)) - 0.9) < 1e-4;
    const bool on_cylinder = a.object == 3 && std::abs(std::hypot(p.x, p.z) - 0.25) < 1e-4 && p.y > 0.55;
    const int expect = on_sphere || on_cylinder ? s.find_material("red") : ob.material;
    if (on_sphere || on_cylinder || a.object == 2) {
      EXPECT_EQ(a.material, expect) << a.object;
      red += expect == s.find_material("red");
    }
  }
  EXPECT_GT(csg_hits, 500);
  EXPECT_GT(red, 50);
}

// Box [-1,1]^3 minus a sphere of radius 1.2: the axis through the center is all hole, a line
// along an edge region (|y| = |z| = 0.95, 1.34 from the center) is solid.
TEST(Csg, ShadowRaysSeeTheResultNotTheOperands) {
  scene::Scene s = testing::scene_from_json(R"({"objects": [
    {"csg": {"op": "difference", "a": {"box": {}}, "b": {"sphere": {"radius": 1.2}}}}]})");
  TraceScene ts(s);
  std::vector<int> seen;
  EXPECT_EQ(ts.transmittance({{-5, 0, 0}, {1, 0, 0}}, 10, seen), 1.0f);
  EXPECT_EQ(ts.transmittance({{-5, 0.95f, 0.95f}, {1, 0, 0}}, 10, seen), 0.0f);
  EXPECT_EQ(ts.transmittance({{-5, 0.95f, 0.95f}, {1, 0, 0}}, 3.5f, seen), 1.0f);  // stops short
  Hit h;
  EXPECT_FALSE(ts.intersect({{-5, 0, 0}, {1, 0, 0}}, 1e30f, h));
  // Along a diagonal through the corner region: the box face at x = -1 is hit first.
  ASSERT_TRUE(ts.intersect({{-5, 0.95f, 0.95f}, {1, 0, 0}}, 1e30f, h));
  EXPECT_NEAR(h.t, 4.0f, 1e-5f);
  EXPECT_NEAR(h.geometric_normal.x, -1.0f, 1e-6f);
  // From inside the solid part toward the hole: the exit is on the sphere, normal toward the
  // center (out of the solid, into the hole).
  ASSERT_TRUE(ts.intersect({{0.98f, 0.98f, 0.98f}, glm::normalize(glm::vec3(-1, -1, -1))}, 1e30f, h));
  EXPECT_NEAR(glm::length(h.point), 1.2f, 1e-5f);
  EXPECT_GT(glm::dot(h.geometric_normal, glm::normalize(glm::vec3(-1, -1, -1))), 0.999f);
}

// The rasterizer gets no triangles from a csg object (render_cmd refuses raster + csg).
TEST(Csg, RasterSceneGetsNoMesh) {
  scene::Scene s = testing::scene_from_json(kScene);
  raster::RasterScene rs(s);
  for (const auto& m : rs.meshes) EXPECT_EQ(m.object, 0u);
}

TEST(Csg, GoldenThreeOperations) {
  scene::Scene s = testing::scene_from_json(kScene);
  expect_golden(to_8bit(render_whitted(s, WhittedOptions::from_settings(s.render)).color), "raytrace/csg_operations");
}

}  // namespace
}  // namespace cgpipe::raytrace
