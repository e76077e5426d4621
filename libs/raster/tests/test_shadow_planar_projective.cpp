// Planar projected shadows and projective shadow textures (shadows.hpp) against independent
// definitions: the planar matrix against its geometric meaning (a point on the plane and on
// the light's line), the planar masks against ray casting from the receiver point toward the
// light, the projective test against the footprints of boxes and against ray casting.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include <array>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "raster_test_scenes.hpp"

namespace cgpipe::raster {
namespace {

using testing::base_scene;
using testing::geodesic_sphere;
using testing::object_of;
using testing::quad_mesh;

// A closed box, faces counter-clockwise from outside.
mesh::IndexedMesh box_mesh(glm::vec3 lo, glm::vec3 hi) {
  mesh::IndexedMesh m;
  for (int k = 0; k < 8; ++k)
    m.positions.push_back({(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z});
  const uint32_t q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (auto& f : q) {
    m.add_face({f[0], f[1], f[2]});
    m.add_face({f[0], f[2], f[3]});
  }
  return m;
}

// Appends b's triangles to a (one object made of both).
mesh::IndexedMesh merged(mesh::IndexedMesh a, const mesh::IndexedMesh& b) {
  const uint32_t base = uint32_t(a.positions.size());
  for (auto& p : b.positions) a.positions.push_back(p);
  // Per-vertex attributes follow their vertices (quad_mesh gives both meshes normals and uvs).
  for (auto& n : b.normals.values) a.normals.values.push_back(n);
  for (auto& t : b.uvs.values) a.uvs.values.push_back(t);
  for (uint32_t f = 0; f < b.num_faces(); ++f) {
    auto face = b.face(mesh::FaceHandle(f));
    std::vector<uint32_t> v;
    for (uint32_t i : face) v.push_back(i + base);
    a.add_face(v);
  }
  return a;
}

// The ground: y = 0 over [-4, 4]^2, facing +y.
mesh::IndexedMesh ground() { return quad_mesh({-4, 0, 4}, {4, 0, 4}, {4, 0, -4}, {-4, 0, -4}); }

scene::Light point_light(glm::vec3 p) { return {.type = scene::LightType::Point, .position = p}; }
scene::Light directional_light(glm::vec3 d) {
  return {.type = scene::LightType::Directional, .direction = glm::normalize(d)};
}
scene::Light ambient_light() {
  return {
      .type = scene::LightType::Ambient, .ambient = glm::vec3(0.2f), .diffuse = glm::vec3(0), .specular = glm::vec3(0)};
}

// Marks the meshes of `object` as plane receivers (as the scene builder does for `plane`s).
void mark_plane(RasterScene& rs, uint32_t object, glm::vec4 plane) {
  for (RasterMesh& m : rs.meshes)
    if (m.object == object) m.plane = plane;
}

// Möller-Trumbore in double: the ray o + t d hits the triangle for some t in (tmin, tmax).
bool ray_hits(glm::dvec3 o, glm::dvec3 d, double tmin, double tmax, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::fabs(det) < 1e-14) return false;
  const glm::dvec3 s = o - a;
  const double u = glm::dot(s, p) / det;
  if (u < 0 || u > 1) return false;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) / det;
  if (v < 0 || u + v > 1) return false;
  const double t = glm::dot(e2, q) / det;
  return t > tmin && t < tmax;
}

struct WorldTriangle {
  std::array<glm::dvec3, 3> v;
  uint32_t object;
};
// Every triangle of the scene's meshes (without the plane receivers if skip_planes), in world space.
std::vector<WorldTriangle> world_triangles(const RasterScene& rs, bool skip_planes) {
  std::vector<WorldTriangle> out;
  for (const RasterMesh& m : rs.meshes) {
    if (skip_planes && m.is_plane()) continue;
    for (uint32_t t = 0; t < m.num_triangles(); ++t) {
      WorldTriangle tri{{}, m.object};
      for (int k = 0; k < 3; ++k)
        tri.v[size_t(k)] =
            glm::dvec3(m.world_from_object * glm::vec4(m.positions[m.indices[3 * t + uint32_t(k)]], 1.0f));
      out.push_back(tri);
    }
  }
  return out;
}

// Is the world point x shadowed from the light: any of `tris` (but those of object `skip`)
// between x and the light (the segment for point lights, the ray toward -direction for
// directional ones).
bool occluded(glm::dvec3 x, const LightSource& light, const std::vector<WorldTriangle>& tris, int64_t skip = -1) {
  const bool point = light.type != LightType::Directional;
  const glm::dvec3 d = point ? glm::dvec3(light.position) - x : -glm::dvec3(light.direction);
  const double tmax = point ? 1.0 : 1e30;
  for (auto& t : tris)
    if (int64_t(t.object) != skip && ray_hits(x, d, 1e-9, tmax, t.v[0], t.v[1], t.v[2])) return true;
  return false;
}

struct Frame {
  glm::mat4 clip_from_world;
  DepthImage depth;
};
Frame camera_frame(const RasterScene& rs, int w, int h) {
  Frame f;
  f.clip_from_world = rs.camera.clip_from_world(float(w) / float(h));
  f.depth = render_depth(rs, f.clip_from_world, w, h, {.want_object = true});
  return f;
}

// The point of the plane y = 0 seen through pixel (x, y)'s center (ray from the unprojected
// near and far points, in double).
std::optional<glm::dvec3> ground_point(const glm::mat4& clip_from_world, int w, int h, int x, int y) {
  const glm::dmat4 inv = glm::inverse(glm::dmat4(clip_from_world));
  const double nx = (x + 0.5) / w * 2 - 1, ny = (y + 0.5) / h * 2 - 1;
  glm::dvec4 a = inv * glm::dvec4(nx, ny, -1, 1), b = inv * glm::dvec4(nx, ny, 1, 1);
  const glm::dvec3 p = glm::dvec3(a) / a.w, q = glm::dvec3(b) / b.w;
  if (q.y == p.y) return std::nullopt;
  const double t = p.y / (p.y - q.y);
  return p + t * (q - p);
}

// ---- planar_shadow_matrix -------------------------------------------------------------------

TEST(PlanarShadowMatrix, ProjectsOntoThePlaneAlongTheLightsLine) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rvec = [&] { return glm::dvec3(u(rng), u(rng), u(rng)); };
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const glm::dvec3 n = glm::normalize(rvec());
    const double d = 2.0 * u(rng);
    const bool point = trial % 2 == 0;
    // A light 1..5 above the plane, or a direction travelling toward it.
    glm::dvec3 lp = 3.0 * rvec();
    lp -= (glm::dot(n, lp) + d - (3.0 + 2.0 * u(rng))) * n;
    glm::dvec3 dir = glm::normalize(rvec());
    if (glm::dot(dir, n) > -0.2) dir = glm::normalize(dir - (glm::dot(dir, n) + 0.6) * n);
    const glm::mat4 M = planar_shadow_matrix(glm::vec4(glm::vec3(n), float(d)),
                                             point ? glm::vec4(glm::vec3(lp), 1.0f) : glm::vec4(glm::vec3(-dir), 0.0f));
    for (int k = 0; k < 10; ++k) {
      const glm::dvec3 x = 3.0 * rvec();
      const glm::vec4 h = M * glm::vec4(glm::vec3(x), 1.0f);
      if (std::fabs(h.w) < 0.05f) continue;  // (nearly) as high as the light: its shadow is at infinity
      ++checked;
      const glm::dvec3 y = glm::dvec3(h) / double(h.w);
      // On the plane.
      EXPECT_NEAR(glm::dot(n, y) + d, 0.0, 2e-4 * (1 + glm::length(y))) << trial;
      // On the line through the light and x.
      const glm::dvec3 a = point ? lp - x : dir;
      const glm::dvec3 b = y - x;
      if (glm::length(b) < 1e-3 * (1 + glm::length(x))) continue;  // x is on the plane: y = x
      EXPECT_LT(glm::length(glm::cross(a, b)) / (glm::length(a) * glm::length(b)), 2e-4 * (1 + glm::length(y)))
          << trial;
    }
    // A point on the plane is its own shadow.
    glm::dvec3 onp = 3.0 * rvec();
    onp -= (glm::dot(n, onp) + d) * n;
    const glm::vec4 h = M * glm::vec4(glm::vec3(onp), 1.0f);
    EXPECT_NEAR(glm::length(glm::dvec3(h) / double(h.w) - onp), 0.0, 1e-4 * (1 + glm::length(onp)));
  }
  EXPECT_GT(checked, 3000);
}

// ---- planar_shadow_masks --------------------------------------------------------------------

// Plane, a floating box, a sphere, a box straddling the plane (only its upper part casts), a
// quad above the point light (casts for the directional light only) and a box under the plane.
scene::Scene planar_scene(int w, int h) {
  scene::Scene s = base_scene(w, h);
  s.lights = {ambient_light(), point_light({1, 4, 2}), directional_light({-0.3f, -1, -0.2f})};
  s.camera.eye = {0, 5, 6};
  s.camera.target = {0, 0.5f, 0};
  s.objects.push_back(object_of(ground()));
  s.objects.push_back(object_of(box_mesh({-0.5f, 0.5f, -0.5f}, {0.5f, 1.5f, 0.5f})));
  s.objects.push_back(
      object_of(geodesic_sphere(2, 0.5f), 0, glm::translate(glm::mat4(1), glm::vec3(-1.6f, 1.0f, -1.0f))));
  s.objects.push_back(object_of(box_mesh({1.4f, -0.6f, -1.4f}, {2.0f, 0.6f, -0.8f})));
  s.objects.push_back(object_of(quad_mesh({0.7f, 6, 1.7f}, {1.3f, 6, 1.7f}, {1.3f, 6, 2.3f}, {0.7f, 6, 2.3f})));
  s.objects.push_back(object_of(box_mesh({-2.5f, -1.5f, 1.0f}, {-1.5f, -0.5f, 2.0f})));
  return s;
}

TEST(PlanarShadowMasks, AgreeWithRayCastingAwayFromShadowEdges) {
  const int w = 160, h = 120;
  RasterScene rs(planar_scene(w, h));
  mark_plane(rs, 0, {0, 1, 0, 0});
  const Frame f = camera_frame(rs, w, h);
  const std::vector<uint32_t> mask = planar_shadow_masks(rs, f.clip_from_world, f.depth);
  ASSERT_EQ(mask.size(), size_t(w) * size_t(h));
  const auto tris = world_triangles(rs, true);
  const std::vector<int> lights = shadow_lights(rs);
  ASSERT_EQ(lights.size(), 2u);

  // Brute force at every receiver pixel.
  std::vector<int> expect(size_t(w) * size_t(h), -1);  // -1: not a receiver pixel
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * size_t(w) + size_t(x);
      if (f.depth.object[p] != 1) {  // not the receiver
        EXPECT_EQ(mask[p], 0u) << "spill at " << x << "," << y;
        continue;
      }
      auto g = ground_point(f.clip_from_world, w, h, x, y);
      ASSERT_TRUE(g.has_value());
      int bits = 0;
      for (size_t i = 0; i < lights.size(); ++i)
        if (occluded(*g, rs.lights[size_t(lights[i])], tris)) bits |= 1 << i;
      expect[p] = bits;
    }
  for (size_t i = 0; i < lights.size(); ++i) {
    int shadowed = 0, mismatched = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t p = size_t(y) * size_t(w) + size_t(x);
        if (expect[p] < 0) continue;
        // ints: with bools (bool want = (expect[p] >> i) & 1, i a size_t) GCC 12.2 -O2 counted
        // every shadowed pixel as a mismatch although the data agreed (-O1 and ASan builds did not)
        const int want = (expect[p] >> int(i)) & 1;
        const int got = int((mask[p] >> unsigned(i)) & 1u);
        shadowed += want;
        if (want == got) continue;
        ++mismatched;
        // Allowed only next to a shadow edge of the brute force (a neighbour within 1 px
        // differs).
        bool edge = false;
        for (int dy = -1; dy <= 1 && !edge; ++dy)
          for (int dx = -1; dx <= 1 && !edge; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
            const int e = expect[size_t(yy) * size_t(w) + size_t(xx)];
            if (e >= 0 && (((e >> int(i)) & 1) != want)) edge = true;
          }
        EXPECT_TRUE(edge) << "light " << i << " pixel " << x << "," << y << " want " << want << " got " << got;
      }
    EXPECT_GT(shadowed, 300) << "light " << i;  // the test sees real shadows
    EXPECT_LT(mismatched, shadowed / 50 + 5) << "light " << i;
  }
  // No bits beyond the shadowing lights.
  for (uint32_t m : mask) EXPECT_EQ(m & ~3u, 0u);
}

TEST(PlanarShadowMasks, OverlappingOccludersGiveTheMaskOfTheirUnion) {
  const int w = 128, h = 96;
  const mesh::IndexedMesh a = box_mesh({-0.8f, 0.5f, -0.5f}, {0.3f, 1.2f, 0.5f});
  const mesh::IndexedMesh b = box_mesh({-0.2f, 0.9f, -0.3f}, {0.9f, 1.6f, 0.7f});  // overlaps a (and its shadow)
  scene::Scene s1 = planar_scene(w, h), s2 = planar_scene(w, h);
  s1.objects.resize(1);
  s2.objects.resize(1);
  s1.objects.push_back(object_of(a));
  s1.objects.push_back(object_of(b));
  s2.objects.push_back(object_of(merged(a, b)));
  RasterScene r1(s1), r2(s2);
  mark_plane(r1, 0, {0, 1, 0, 0});
  mark_plane(r2, 0, {0, 1, 0, 0});
  const Frame f1 = camera_frame(r1, w, h), f2 = camera_frame(r2, w, h);
  // Precondition: the receiver's pixels are the same in both frames.
  for (size_t p = 0; p < f1.depth.object.size(); ++p) ASSERT_EQ(f1.depth.object[p] == 1, f2.depth.object[p] == 1);
  const auto m1 = planar_shadow_masks(r1, f1.clip_from_world, f1.depth);
  const auto m2 = planar_shadow_masks(r2, f2.clip_from_world, f2.depth);
  EXPECT_EQ(m1, m2);
  // And the union really is bigger than either part: the mask with `a` alone lacks bits.
  scene::Scene s3 = planar_scene(w, h);
  s3.objects.resize(1);
  s3.objects.push_back(object_of(a));
  RasterScene r3(s3);
  mark_plane(r3, 0, {0, 1, 0, 0});
  const Frame f3 = camera_frame(r3, w, h);
  const auto m3 = planar_shadow_masks(r3, f3.clip_from_world, f3.depth);
  int only_union = 0, both = 0;
  for (size_t p = 0; p < m1.size(); ++p) {
    if (f3.depth.object[p] != 1 || f1.depth.object[p] != 1) continue;
    EXPECT_EQ(m3[p] & ~m1[p], 0u);  // a's shadow is inside the union's
    only_union += (m1[p] & ~m3[p]) != 0;
    both += (m1[p] & m3[p]) != 0;
  }
  EXPECT_GT(only_union, 50);
  EXPECT_GT(both, 200);
}

TEST(PlanarShadowMasks, NothingBelowThePlaneBeyondTheLightOrFacingAway) {
  const int w = 96, h = 72;
  auto masks_of = [&](std::vector<scene::Object> objs, std::vector<scene::Light> lights) {
    scene::Scene s = planar_scene(w, h);
    s.objects.resize(1);
    for (auto& o : objs) s.objects.push_back(std::move(o));
    s.lights = std::move(lights);
    RasterScene rs(s);
    mark_plane(rs, 0, {0, 1, 0, 0});
    const Frame f = camera_frame(rs, w, h);
    return planar_shadow_masks(rs, f.clip_from_world, f.depth);
  };
  auto count = [](const std::vector<uint32_t>& m) {
    int n = 0;
    for (uint32_t v : m) n += v != 0;
    return n;
  };
  const glm::vec3 lp(0.3f, 4, 0.5f);
  // Sanity: the box above the plane casts.
  EXPECT_GT(count(masks_of({object_of(box_mesh({-0.5f, 0.5f, -0.5f}, {0.5f, 1.5f, 0.5f}))}, {point_light(lp)})), 50);
  // Below the plane: nothing, for point and directional lights.
  EXPECT_EQ(count(masks_of({object_of(box_mesh({-0.5f, -1.5f, -0.5f}, {0.5f, -0.5f, 0.5f}))},
                           {point_light(lp), directional_light({0.2f, -1, 0.1f})})),
            0);
  // A face lying in the plane casts nothing either (strictly the light's side).
  EXPECT_EQ(count(masks_of({object_of(quad_mesh({-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}))}, {point_light(lp)})),
            0);
  // Beyond the point light (farther from the plane than the light): nothing.
  EXPECT_EQ(count(masks_of({object_of(box_mesh({-0.5f, 4.5f, -0.5f}, {0.5f, 5.0f, 0.5f}))}, {point_light(lp)})), 0);
  // A wide roof above the light (and the camera, which does not see it): projected through the
  // light its false shadow would land all around, some of it behind the camera, where the
  // camera's clipper alone would not remove it (the projection's w < 0 flips the clip point).
  EXPECT_EQ(count(masks_of({object_of(quad_mesh({-8, 5.5f, 8}, {8, 5.5f, 8}, {8, 5.5f, -8}, {-8, 5.5f, -8}))},
                           {point_light(lp)})),
            0);
  // Light behind the receiver (below the plane): no shadow although the box is between.
  EXPECT_EQ(count(masks_of({object_of(box_mesh({-0.5f, 0.5f, -0.5f}, {0.5f, 1.5f, 0.5f}))},
                           {point_light({0, -3, 0}), directional_light({0, 1, 0})})),
            0);
}

TEST(PlanarShadowMasks, SameForAnyThreadCount) {
  const int w = 128, h = 96;
  RasterScene rs(planar_scene(w, h));
  mark_plane(rs, 0, {0, 1, 0, 0});
  const Frame f = camera_frame(rs, w, h);
  const std::vector<uint32_t> many = planar_shadow_masks(rs, f.clip_from_world, f.depth);
  std::vector<uint32_t> one;
  {
    ThreadLimit limit(1);
    one = planar_shadow_masks(rs, f.clip_from_world, f.depth);
  }
  EXPECT_EQ(one, many);
}

TEST(PlanarShadowMasks, WithoutObjectIdsIsAnError) {
  RasterScene rs(planar_scene(16, 16));
  mark_plane(rs, 0, {0, 1, 0, 0});
  const glm::mat4 c = rs.camera.clip_from_world(1.0f);
  DepthImage d = render_depth(rs, c, 16, 16, {});
  EXPECT_THROW(planar_shadow_masks(rs, c, d), Error);
}

// ---- ShadowTextures -------------------------------------------------------------------------

// Ground (object 0) and a box over [-0.5, 0.5] x [1, 2] x [-0.5, 0.5] (object 1).
scene::Scene projective_scene(std::vector<scene::Light> lights) {
  scene::Scene s = base_scene(64, 64);
  s.lights = std::move(lights);
  s.objects.push_back(object_of(ground()));
  s.objects.push_back(object_of(box_mesh({-0.5f, 1, -0.5f}, {0.5f, 2, 0.5f})));
  return s;
}

scene::ShadowMapSettings texture_settings(int size, int pcf = 1) {
  scene::ShadowMapSettings st;
  st.size = size;
  st.pcf = pcf;
  return st;
}

TEST(ShadowTextures, UnderTheOccluderDarkOutsideLitNeverSelfShadowed) {
  scene::Light spot{.type = scene::LightType::Spot, .position = {0, 5, 0}, .direction = {0, -1, 0}, .cutoff = 35};
  scene::Light wide_spot = spot;
  wide_spot.cutoff = 80;
  const std::vector<scene::Light> lights = {ambient_light(), directional_light({0.1f, -1, 0.05f}),
                                            point_light({0.2f, 5, 0.1f}), spot, wide_spot};
  RasterScene rs(projective_scene(lights));
  mark_plane(rs, 0, {0, 1, 0, 0});
  const ShadowTextures st = ShadowTextures::build(rs, rs.camera.clip_from_world(1.0f), texture_settings(256));
  ASSERT_EQ(st.maps().size(), 4u);
  EXPECT_EQ(st.maps()[0].faces.size(), 1u);         // directional
  EXPECT_EQ(st.maps()[1].faces.size(), 6u);         // point: a cube
  EXPECT_EQ(st.maps()[2].faces.size(), 1u);         // spot 35°
  EXPECT_EQ(st.maps()[3].faces.size(), 6u);         // spot 80°
  EXPECT_EQ(st.visibility(0, {0, 0, 0}, 0), 1.0f);  // ambient: never shadowed

  const auto tris = world_triangles(rs, false);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int li = 1; li <= 4; ++li) {
    const LightSource& light = rs.lights[size_t(li)];
    const bool point = light.type != LightType::Directional;
    int dark = 0, lit = 0;
    for (int k = 0; k < 2000; ++k) {
      const glm::vec3 p(1.6f * u(rng), 0.0f, 1.6f * u(rng));
      // The box's shadow on the ground (analytic): p's line to the light passes through
      // [-0.5, 0.5]^2 at some height in [1, 2].
      const glm::vec3 to = point ? light.position - p : -light.direction;
      float m = 1e30f;  // min over the box's height of the line's distance (max norm) from the y axis
      for (int j = 0; j <= 100; ++j) {
        const glm::vec3 q = p + ((1.0f + 0.01f * float(j)) / to.y) * to;
        m = std::min(m, std::max(std::fabs(q.x), std::fabs(q.z)));
      }
      const float s = st.visibility(li, p, 0);
      if (std::fabs(m - 0.5f) < 0.04f) continue;  // within a few texels of the edge
      EXPECT_EQ(s, m < 0.5f ? 0.0f : 1.0f) << "light " << li << " at " << p.x << "," << p.z;
      // The same against ray casting (any other object between p and the light).
      EXPECT_EQ(s == 0.0f, occluded(glm::dvec3(p), light, tris, 0)) << li;
      (m < 0.5f ? dark : lit) += 1;
    }
    EXPECT_GT(dark, 50);
    EXPECT_GT(lit, 50);
    // Far outside the footprint: lit (off the directional/spot maps; an empty texel of the cube).
    EXPECT_EQ(st.visibility(li, {3.5f, 0, -3.5f}, 0), 1.0f);
    // The occluder itself: its top, its bottom (facing away from the light) and its inside
    // are never shadowed by itself.
    for (int k = 0; k < 200; ++k) {
      const float x = 0.45f * u(rng), z = 0.45f * u(rng);
      EXPECT_EQ(st.visibility(li, {x, 2.0f, z}, 1), 1.0f);
      EXPECT_EQ(st.visibility(li, {x, 1.0f, z}, 1), 1.0f);
      EXPECT_EQ(st.visibility(li, {x, 1.5f + 0.4f * u(rng), z}, 1), 1.0f);
    }
    // Behind the light (w <= 0 for the spot): lit.
    if (light.type == LightType::Spot && light.cos_cutoff > 0.5f) {
      EXPECT_EQ(st.visibility(li, {0, 8, 0}, 0), 1.0f);
    }
  }
}

TEST(ShadowTextures, CubeFacesAgreeWithTheirProjection) {
  // A point light, a small box beside it on +x, a wall at x = 3 facing the light: the wall's
  // points are looked up in the +x face; a second box below the light for the -y face.
  scene::Scene s = base_scene(64, 64);
  s.lights = {point_light({0, 5, 0})};
  s.objects.push_back(object_of(quad_mesh({3, 2, -3}, {3, 2, 3}, {3, 8, 3}, {3, 8, -3})));  // object 0, faces -x
  s.objects.push_back(object_of(box_mesh({1.5f, 4.8f, -0.2f}, {1.8f, 5.2f, 0.2f})));        // object 1
  s.objects.push_back(object_of(box_mesh({-0.2f, 2.0f, -0.2f}, {0.2f, 2.4f, 0.2f})));       // object 2
  s.objects.push_back(object_of(ground()));                                                 // object 3
  RasterScene rs(s);
  const ShadowTextures st = ShadowTextures::build(rs, glm::mat4(1.0f), texture_settings(256));
  const auto tris = world_triangles(rs, false);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int dark = 0, checked = 0;
  for (int k = 0; k < 3000; ++k) {
    // Wall points and ground points, each tested against ray casting away from the boxes'
    // shadow edges (the projections of the boxes' corners from the light).
    const bool wall = k % 2 == 0;
    const glm::vec3 p =
        wall ? glm::vec3(3.0f, 5.0f + 1.2f * u(rng), 1.2f * u(rng)) : glm::vec3(1.0f * u(rng), 0.0f, 1.0f * u(rng));
    const uint32_t obj = wall ? 0 : 3;
    const bool ray = occluded(glm::dvec3(p), rs.lights[0], tris, obj);
    // Skip points near the edge: a jitter of 0.1 (2 texels) changes the ray's answer.
    bool near_edge = false;
    for (int j = 0; j < 8 && !near_edge; ++j) {
      glm::vec3 q = p + 0.1f * glm::vec3(wall ? 0.0f : u(rng), wall ? u(rng) : 0.0f, u(rng));
      near_edge = occluded(glm::dvec3(q), rs.lights[0], tris, obj) != ray;
    }
    if (near_edge) continue;
    ++checked;
    dark += ray;
    EXPECT_EQ(st.visibility(0, p, obj), ray ? 0.0f : 1.0f)
        << (wall ? "wall " : "ground ") << p.x << "," << p.y << "," << p.z;
  }
  EXPECT_GT(dark, 200);
  EXPECT_GT(checked, 2000);
}

TEST(ShadowTextures, NoSelfShadowingAndTheDrawbackOfTheIdTest) {
  // Directional light straight down. Object 1: two horizontal quads, one 1 above the other
  // (one object: the lower is not shadowed by the upper, no self-shadowing). Object 2: a box.
  // Object 3: a vertical card above the box, edge-on to the light: between the light and the
  // box, yet darkened (it owns no texel of its own: the technique's documented drawback).
  // Object 4: a flat card above the box facing the light: it owns its texels, so it is lit
  // and shadows the box.
  scene::Scene s = base_scene(64, 64);
  s.lights = {directional_light({0, -1, 0})};
  s.objects.push_back(object_of(ground()));
  s.objects.push_back(object_of(merged(quad_mesh({-3, 1, -2}, {-3, 1, -3}, {-2, 1, -3}, {-2, 1, -2}),
                                       quad_mesh({-3, 2, -2}, {-3, 2, -3}, {-2, 2, -3}, {-2, 2, -2}))));
  s.objects.push_back(object_of(box_mesh({1, 0.5f, 1}, {2, 1.5f, 2})));
  s.objects.push_back(
      object_of(quad_mesh({1.5f, 2.5f, 1.2f}, {1.5f, 2.5f, 1.8f}, {1.5f, 3.5f, 1.8f}, {1.5f, 3.5f, 1.2f})));
  s.objects.push_back(object_of(quad_mesh({1.2f, 3, 1.8f}, {1.4f, 3, 1.8f}, {1.4f, 3, 1.2f}, {1.2f, 3, 1.2f})));
  RasterScene rs(s);
  mark_plane(rs, 0, {0, 1, 0, 0});
  const ShadowTextures st = ShadowTextures::build(rs, glm::mat4(1.0f), texture_settings(256));
  // No self-shadowing: the lower quad of object 1 is lit under the upper one...
  EXPECT_EQ(st.visibility(0, {-2.5f, 1, -2.5f}, 1), 1.0f);
  // ...while the ground under both is shadowed (by object 1).
  EXPECT_EQ(st.visibility(0, {-2.5f, 0, -2.5f}, 0), 0.0f);
  // The edge-on card between the light and the box: darkened.
  for (float y : {2.6f, 3.0f, 3.4f})
    for (float z : {1.25f, 1.5f, 1.75f}) EXPECT_EQ(st.visibility(0, {1.5f, y, z}, 3), 0.0f) << y << "," << z;
  // The flat card owns its texels: lit; the box under it is shadowed by it, elsewhere lit.
  EXPECT_EQ(st.visibility(0, {1.3f, 3, 1.5f}, 4), 1.0f);
  EXPECT_EQ(st.visibility(0, {1.3f, 1.5f, 1.5f}, 2), 0.0f);
  EXPECT_EQ(st.visibility(0, {1.8f, 1.5f, 1.3f}, 2), 1.0f);
}

TEST(ShadowTextures, PcfGivesTheFractionOfLitTaps) {
  RasterScene rs(projective_scene({directional_light({0, -1, 0})}));
  mark_plane(rs, 0, {0, 1, 0, 0});
  const ShadowTextures st1 = ShadowTextures::build(rs, glm::mat4(1.0f), texture_settings(64, 1));
  const ShadowTextures st5 = ShadowTextures::build(rs, glm::mat4(1.0f), texture_settings(64, 5));
  // The 5x5 fraction is the mean of the nearest-texel test over the 25 texels around p.
  const ShadowMapFace& face = st1.maps()[0].faces[0];
  int fractional = 0;
  for (int k = 0; k <= 100; ++k) {
    const glm::vec3 p(-0.7f + 0.014f * float(k), 0.0f, 0.1f);
    const glm::vec4 c = face.clip_from_world * glm::vec4(p, 1.0f);
    const glm::vec2 t = (glm::vec2(c) / c.w * 0.5f + 0.5f) * 64.0f;
    float sum = 0;
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        // The nearest-texel answer at the tap's texel centre.
        const glm::vec2 tc = glm::floor(t) + glm::vec2(dx, dy) + 0.5f;
        const glm::vec4 back = glm::inverse(face.clip_from_world) * glm::vec4(tc / 32.0f - 1.0f, c.z / c.w, 1.0f);
        sum += st1.visibility(0, glm::vec3(back) / back.w, 0);
      }
    const float v = st5.visibility(0, p, 0);
    EXPECT_NEAR(v, sum / 25.0f, 1e-6f) << k;
    fractional += v > 0 && v < 1;
  }
  EXPECT_GT(fractional, 2);
}

}  // namespace
}  // namespace cgpipe::raster
