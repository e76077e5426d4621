// Shadow maps (shadow_map.cpp) against independent definitions: brute-force shadow rays
// (Möller-Trumbore against the scene's world-space triangles) for every light type away
// from shadow boundaries; self-shadowing and acne on spheres and tilted planes (a surface
// facing the light is never shadowed by itself); PCF values at a straight shadow edge
// against the analytic count of taps whose texel centers lie on the occluded side; the cube
// faces against scene::cube_face's table; the map's volume against the scene's vertices
// and the camera's view.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include <cmath>
#include <limits>
#include <numbers>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "cgpipe/scene/primitives.hpp"
#include "cgpipe/scene/texture.hpp"
#include "raster_test_scenes.hpp"

namespace cgpipe::raster {
namespace {

using testing::geodesic_sphere;
using testing::object_of;
using testing::quad_mesh;

constexpr double kPi = std::numbers::pi;

struct Tri {
  glm::dvec3 a, b, c;
};

// The world-space triangles of the scene objects for which keep(object) holds.
template <typename Keep>
std::vector<Tri> world_triangles(const RasterScene& rs, Keep keep) {
  std::vector<Tri> out;
  for (const RasterMesh& m : rs.meshes) {
    if (!keep(m.object)) continue;
    auto w = [&](uint32_t i) { return glm::dvec3(xform3d::apply_point(m.world_from_object, m.positions[i])); };
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
      out.push_back({w(m.indices[t]), w(m.indices[t + 1]), w(m.indices[t + 2])});
  }
  return out;
}

// Möller-Trumbore: does the ray o + t d, t in (tmin, tmax), cross any triangle?
bool ray_hits(const std::vector<Tri>& tris, glm::dvec3 o, glm::dvec3 d, double tmin, double tmax) {
  for (const Tri& t : tris) {
    glm::dvec3 e1 = t.b - t.a, e2 = t.c - t.a, pv = glm::cross(d, e2);
    double det = glm::dot(e1, pv);
    if (std::fabs(det) < 1e-300) continue;
    double inv = 1.0 / det;
    glm::dvec3 s = o - t.a;
    double u = glm::dot(s, pv) * inv;
    if (u < 0 || u > 1) continue;
    glm::dvec3 qv = glm::cross(s, e1);
    double v = glm::dot(d, qv) * inv;
    if (v < 0 || u + v > 1) continue;
    double tt = glm::dot(e2, qv) * inv;
    if (tt > tmin && tt < tmax) return true;
  }
  return false;
}

// Unit vector from p toward the light (directional: -direction).
glm::dvec3 toward_light(const LightSource& l, glm::dvec3 p) {
  return l.type == LightType::Directional ? -glm::dvec3(l.direction) : glm::normalize(glm::dvec3(l.position) - p);
}

// The brute-force answer: the shadow ray from p + offset (offset across the ray) to the light.
bool ray_lit(const std::vector<Tri>& occluders, const LightSource& l, glm::dvec3 p, glm::dvec3 offset = {}) {
  glm::dvec3 o = p + offset;
  if (l.type == LightType::Directional) return !ray_hits(occluders, o, -glm::dvec3(l.direction), 1e-9, 1e300);
  glm::dvec3 to = glm::dvec3(l.position) - o;
  double dist = glm::length(to);
  return !ray_hits(occluders, o, to / dist, 1e-9, dist * (1 - 1e-9));
}

const ShadowMapFace& face_for(const LightShadowMap& m, const LightSource& l, glm::dvec3 p) {
  if (m.faces.size() == 1) return m.faces[0];
  return m.faces[size_t(scene::cube_face(glm::vec3(p - glm::dvec3(l.position))).face)];
}

glm::dvec3 window_of(const ShadowMapFace& f, glm::dvec3 p) {
  glm::dvec4 c = glm::dmat4(f.clip_from_world) * glm::dvec4(p, 1.0);
  return {(c.x / c.w + 1) * 0.5 * f.depth.width, (c.y / c.w + 1) * 0.5 * f.depth.height, c.z / c.w * 0.5 + 0.5};
}

// Two unit vectors across the direction d.
std::pair<glm::dvec3, glm::dvec3> across(glm::dvec3 d) {
  glm::dvec3 a = std::fabs(d.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  glm::dvec3 u = glm::normalize(glm::cross(d, a));
  return {u, glm::cross(d, u)};
}

// World size of one texel of the map at p, across the ray to the light (the larger of two).
double texel_world(const ShadowMapFace& f, const LightSource& l, glm::dvec3 p) {
  auto [u, v] = across(toward_light(l, p));
  double h = 1e-3 * std::max(1.0, l.type == LightType::Directional ? 1.0 : glm::length(glm::dvec3(l.position) - p));
  glm::dvec3 w0 = window_of(f, p);
  double tu = glm::length(glm::dvec2(window_of(f, p + h * u) - w0)) / h;
  double tv = glm::length(glm::dvec2(window_of(f, p + h * v) - w0)) / h;
  return 1.0 / std::min(tu, tv);
}

// True when every shadow ray within `radius` texels of p's (rings of 12 at 1/3, 2/3, 1 of it)
// agrees with p's own: p is not near a shadow boundary.
bool clear_of_boundary(const std::vector<Tri>& occ, const LightSource& l, const ShadowMapFace& f, glm::dvec3 p,
                       double radius_texels, bool lit) {
  auto [u, v] = across(toward_light(l, p));
  double r = radius_texels * texel_world(f, l, p);
  for (int ring = 1; ring <= 3; ++ring)
    for (int k = 0; k < 12; ++k) {
      double a = 2 * kPi * (k + 0.5 * ring) / 12;
      glm::dvec3 o = (r * ring / 3) * (std::cos(a) * u + std::sin(a) * v);
      if (ray_lit(occ, l, p, o) != lit) return false;
    }
  return true;
}

scene::Scene base(scene::Light light) {
  scene::Scene s;
  s.camera.eye = {0, 9, 9};
  s.camera.target = {0, 0, 0};
  s.camera.fov_y = 75;
  s.camera.far = 40;
  s.lights.push_back({.type = scene::LightType::Ambient, .ambient = glm::vec3(0.2f), .diffuse = glm::vec3(0),
                      .specular = glm::vec3(0)});
  s.lights.push_back(light);
  return s;
}

// A ground quad (object 0, 16 x 16 at y = 0) under a box and a sphere (objects 1, 2).
scene::Scene occluder_scene(scene::Light light) {
  scene::Scene s = base(light);
  s.objects.push_back(object_of(quad_mesh({-8, 0, 8}, {8, 0, 8}, {8, 0, -8}, {-8, 0, -8})));
  s.objects.push_back(object_of(scene::tessellate(scene::Box{{-1, 1.5f, -1}, {1, 2.5f, 1}}, 8)));
  s.objects.push_back(object_of(geodesic_sphere(3, 0.8f), 0, xform3d::translate({2.5f, 1.8f, -1.5f})));
  return s;
}

scene::Light directional(glm::vec3 d) {
  return {.type = scene::LightType::Directional, .direction = glm::normalize(d)};
}
scene::Light point(glm::vec3 p) { return {.type = scene::LightType::Point, .position = p}; }
scene::Light spot(glm::vec3 p, glm::vec3 d, float cutoff) {
  return {.type = scene::LightType::Spot, .position = p, .direction = glm::normalize(d), .cutoff = cutoff};
}

bool in_camera(const scene::Scene& s, glm::dvec3 p) {
  glm::dvec4 c = glm::dmat4(s.camera.clip_from_world(1.0f)) * glm::dvec4(p, 1);
  return c.w > 0 && std::fabs(c.x) < c.w && std::fabs(c.y) < c.w && std::fabs(c.z) < c.w;
}
bool in_cone(const LightSource& l, glm::dvec3 p, double margin_deg = 1) {
  if (l.type != LightType::Spot || l.cos_cutoff <= -1) return true;
  double c = glm::dot(glm::normalize(p - glm::dvec3(l.position)), glm::dvec3(l.direction));
  return c > std::cos(std::acos(double(l.cos_cutoff)) - margin_deg * kPi / 180);
}

// Where the ray from the light through c meets the ground y = 0.
glm::dvec3 ground_shadow_of(const LightSource& l, glm::dvec3 c) {
  if (l.type == LightType::Directional) {
    glm::dvec3 d(l.direction);
    return c + d * (c.y / -d.y);
  }
  glm::dvec3 L(l.position);
  return L + (c - L) * (L.y / (L.y - c.y));
}

struct AgreementCase {
  const char* name;
  scene::Light light;
  size_t faces;
};

TEST(ShadowMaps, AgreesWithShadowRaysAwayFromBoundaries) {
  const AgreementCase cases[] = {
      {"directional", directional({0.35f, -1, 0.25f}), 1},
      {"spot", spot({0.3f, 7, 0.4f}, {-0.05f, -1, 0.02f}, 40), 1},
      {"point", point({0.4f, 6, -0.3f}), 6},
      {"wide spot (cube)", spot({0.4f, 6, -0.3f}, {0, -1, 0.1f}, 75), 6},
  };
  for (const AgreementCase& tc : cases) {
    SCOPED_TRACE(tc.name);
    scene::Scene s = occluder_scene(tc.light);
    RasterScene rs(s);
    scene::ShadowMapSettings st;
    st.size = 1024;
    ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
    ASSERT_EQ(sm.maps().size(), 1u);
    ASSERT_EQ(sm.maps()[0].light, 1);
    ASSERT_EQ(sm.maps()[0].faces.size(), tc.faces);
    const LightSource& l = rs.lights[1];
    const std::vector<Tri> occ = world_triangles(rs, [](uint32_t o) { return o != 0; });

    // Deep in the umbra under the box's and the sphere's centers; far from both.
    for (glm::dvec3 c : {glm::dvec3(0, 2, 0), glm::dvec3(2.5, 1.8, -1.5)}) {
      glm::dvec3 p = ground_shadow_of(l, c);
      EXPECT_FALSE(ray_lit(occ, l, p));
      EXPECT_EQ(sm.visibility(1, glm::vec3(p), {0, 1, 0}), 0.0f) << p.x << " " << p.z;
    }
    for (glm::dvec3 p : {glm::dvec3(-3.5, 0, 3.5), glm::dvec3(3.5, 0, 3), glm::dvec3(-3.5, 0, -3)}) {
      ASSERT_TRUE(ray_lit(occ, l, p) && in_camera(s, p) && in_cone(l, p));
      EXPECT_EQ(sm.visibility(1, glm::vec3(p), {0, 1, 0}), 1.0f) << p.x << " " << p.z;
    }

    // Random receivers: half anywhere on the visible ground, half around the two shadows.
    Pcg32 rng(7);
    const glm::dvec3 shadows[2] = {ground_shadow_of(l, {0, 2, 0}), ground_shadow_of(l, {2.5, 1.8, -1.5})};
    int checked = 0, shadowed = 0, lit = 0, mismatches = 0;
    for (int i = 0; i < 400; ++i) {
      glm::dvec3 p;
      if (i % 2 == 0) {
        p = {-7 + 14 * rng.uniform_double(), 0, -7 + 14 * rng.uniform_double()};
      } else {
        const glm::dvec3& c = shadows[(i / 2) % 2];
        p = c + glm::dvec3(-2.5 + 5 * rng.uniform_double(), 0, -2.5 + 5 * rng.uniform_double());
      }
      if (!in_camera(s, p) || !in_cone(l, p, 2) || std::fabs(p.x) > 7.5 || std::fabs(p.z) > 7.5) continue;
      const bool truth = ray_lit(occ, l, p);
      if (!clear_of_boundary(occ, l, face_for(sm.maps()[0], l, p), p, 3.0, truth)) continue;
      ++checked;
      (truth ? lit : shadowed)++;
      float vis = sm.visibility(1, glm::vec3(p), {0, 1, 0});
      if (vis != (truth ? 1.0f : 0.0f)) {
        ++mismatches;
        ADD_FAILURE() << "at " << p.x << " " << p.z << ": map " << vis << ", ray " << truth;
      }
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(checked, 250);
    EXPECT_GT(shadowed, 40);
    EXPECT_GT(lit, 100);
  }
}

// A sphere over the ground: every point of the sphere facing the light (n·l > 0.2) is lit
// (no acne), every point facing away (n·l < -0.3) is shadowed by the sphere itself.
TEST(ShadowMaps, SelfShadowingWithoutAcneOnASphere) {
  const scene::Light lights[] = {directional({-1, -2, -0.5f}), spot({3, 5, 2}, {-3, -3.5f, -2}, 30), point({3, 5, 2})};
  for (const scene::Light& light : lights) {
    for (int pcf : {1, 3, 7}) {
      SCOPED_TRACE(::testing::Message() << "light " << int(light.type) << " pcf " << pcf);
      scene::Scene s = base(light);
      s.objects.push_back(object_of(quad_mesh({-8, 0, 8}, {8, 0, 8}, {8, 0, -8}, {-8, 0, -8})));
      s.objects.push_back(object_of(scene::tessellate(scene::Sphere{{0, 1.5f, 0}, 1.0f}, 48)));
      RasterScene rs(s);
      scene::ShadowMapSettings st;
      st.size = 1024;
      st.pcf = pcf;
      ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
      const LightSource& l = rs.lights[1];
      const std::vector<Tri> sphere = world_triangles(rs, [](uint32_t o) { return o == 1; });
      Pcg32 rng(11);
      int front = 0, back = 0;
      for (const RasterMesh& m : rs.meshes) {
        if (m.object != 1) continue;
        for (int i = 0; i < 1500; ++i) {
          // A point on a random triangle with the interpolated (Phong) normal; every tenth a vertex.
          uint32_t t = uint32_t(rng.uniform_int(0, int64_t(m.num_triangles()) - 1));
          double b1 = rng.uniform_double(), b2 = rng.uniform_double();
          if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
          if (i % 10 == 0) b1 = 0, b2 = 0;
          const uint32_t* idx = &m.indices[3 * size_t(t)];
          glm::dvec3 po = (1 - b1 - b2) * glm::dvec3(m.positions[idx[0]]) + b1 * glm::dvec3(m.positions[idx[1]]) +
                          b2 * glm::dvec3(m.positions[idx[2]]);
          glm::dvec3 no = (1 - b1 - b2) * glm::dvec3(m.normals[idx[0]]) + b1 * glm::dvec3(m.normals[idx[1]]) +
                          b2 * glm::dvec3(m.normals[idx[2]]);
          glm::dvec3 p(xform3d::apply_point(m.world_from_object, glm::vec3(po)));
          glm::dvec3 n = glm::normalize(glm::dvec3(m.normal_from_object * glm::vec3(no)));
          if (!in_cone(l, p)) continue;
          double nl = glm::dot(n, toward_light(l, p));
          float vis = sm.visibility(1, glm::vec3(p), glm::vec3(n));
          if (nl > 0.2) {
            ++front;
            EXPECT_EQ(vis, 1.0f) << "acne at " << p.x << " " << p.y << " " << p.z << " n.l " << nl;
          } else if (nl < -0.3) {
            // PCF rightly softens the terminator over its kernel: a partly lit point must be
            // that close to the sphere's shadow boundary (shadow rays within the kernel differ).
            if (vis == 0.0f) ++back;
            else EXPECT_FALSE(clear_of_boundary(sphere, l, face_for(sm.maps()[0], l, p), p, pcf / 2 + 2, false))
                << "lit back at " << p.x << " " << p.y << " " << p.z << " n.l " << nl << ": " << vis;
          }
        }
      }
      EXPECT_GT(front, 300);
      EXPECT_GT(back, 300);
    }
  }
}

// A lone quad turned 0..75 degrees away from the light, and spun about its normal so the
// slope runs diagonally across the texels: never shadowed by itself, for every PCF size.
TEST(ShadowMaps, NoAcneOnPlanesTiltedUpTo75Degrees) {
  const glm::dvec3 to_light = glm::normalize(glm::dvec3(0.3, 1, -0.2));
  auto [u0, v0] = across(to_light);
  for (double tilt : {0.0, 30.0, 60.0, 75.0}) {
    const double a = tilt * kPi / 180, spin = 0.6;
    const glm::dvec3 axis = std::cos(spin) * u0 + std::sin(spin) * v0;  // tilt away from the light about this
    const glm::dvec3 n = std::cos(a) * to_light + std::sin(a) * glm::cross(axis, to_light);
    const glm::dvec3 e1 = glm::normalize(glm::cross(n, glm::dvec3(0.2, 0.5, 0.9)));
    const glm::dvec3 e2 = glm::cross(n, e1);
    auto corner = [&](double x, double y) { return glm::vec3(2.0 * x * e1 + 2.0 * y * e2); };
    const scene::Light lights[] = {directional(-glm::vec3(to_light)), spot(glm::vec3(to_light * 6.0), -glm::vec3(to_light), 45),
                                   point(glm::vec3(to_light * 6.0))};
    for (const scene::Light& light : lights)
      for (int pcf : {1, 3, 7}) {
        SCOPED_TRACE(::testing::Message() << "tilt " << tilt << " light " << int(light.type) << " pcf " << pcf);
        scene::Scene s = base(light);
        s.camera.eye = glm::vec3(n * 6.0 + e1 * 0.5);
        s.objects.push_back(object_of(quad_mesh(corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1))));
        RasterScene rs(s);
        scene::ShadowMapSettings st;
        st.size = 512;
        st.pcf = pcf;
        ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
        ASSERT_EQ(sm.maps().size(), 1u);
        const LightSource& l = rs.lights[1];
        Pcg32 rng(3);
        int bad = 0;
        double worst_angle = 0;
        for (int i = 0; i < 600; ++i) {
          glm::dvec3 p = 1.9 * (2 * rng.uniform_double() - 1) * e1 + 1.9 * (2 * rng.uniform_double() - 1) * e2;
          worst_angle = std::max(worst_angle, std::acos(glm::dot(n, toward_light(l, p))) * 180 / kPi);
          if (sm.visibility(1, glm::vec3(p), glm::vec3(n)) != 1.0f) ++bad;
        }
        EXPECT_EQ(bad, 0);
        EXPECT_GT(worst_angle, tilt - 15);  // the positional lights see about the tilt too
      }
  }
}

// PCF across the straight shadow edge of a roof: each value is the fraction of the pcf x pcf
// taps whose texel centers lie on the roof's side of the edge as seen in the map (the edge
// and its shadow project to the same window line), and it grows monotonically outward.
TEST(ShadowMaps, PcfCountsTapsAcrossAStraightEdge) {
  const scene::Light lights[] = {directional({0.3f, -1, 0.45f}), spot({0.5f, 6, 0.2f}, {0.1f, -1, 0}, 45)};
  for (const scene::Light& light : lights)
    for (int pcf : {3, 5}) {
      SCOPED_TRACE(::testing::Message() << "light " << int(light.type) << " pcf " << pcf);
      scene::Scene s = base(light);
      s.objects.push_back(object_of(quad_mesh({-8, 0, 8}, {8, 0, 8}, {8, 0, -8}, {-8, 0, -8})));
      s.objects.push_back(object_of(quad_mesh({-2, 1, 2}, {2, 1, 2}, {2, 1, -2}, {-2, 1, -2})));
      RasterScene rs(s);
      scene::ShadowMapSettings st;
      st.size = 1024;
      st.pcf = pcf;
      ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
      const ShadowMapFace& f = sm.maps()[0].faces[0];
      // The roof's edge x = 2 in the window, oriented so that +normal points out of the roof.
      glm::dvec2 w0(window_of(f, {2, 1, -0.7})), w1(window_of(f, {2, 1, 0.6})), inside(window_of(f, {0, 1, 0}));
      glm::dvec2 t = glm::normalize(w1 - w0), out(-t.y, t.x);
      if (glm::dot(inside - w0, out) > 0) out = -out;
      const glm::dmat4 inv = glm::inverse(glm::dmat4(f.clip_from_world));
      auto ground_at = [&](glm::dvec2 w) {  // the ground point seen at window point w
        glm::dvec2 ndc = w / double(f.depth.width) * 2.0 - 1.0;
        glm::dvec4 a = inv * glm::dvec4(ndc, -1, 1), b = inv * glm::dvec4(ndc, 1, 1);
        glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
        return pa + (pb - pa) * (pa.y / (pa.y - pb.y));
      };
      const int r = pcf / 2;
      float prev = -1;
      int fractional = 0, checked = 0;
      const glm::dvec2 mid = 0.5 * (w0 + w1);
      for (double k = -(r + 3); k <= r + 3; k += 0.0625) {
        glm::dvec2 w = mid + k * out + 0.37 * t;
        glm::dvec3 p = ground_at(w);
        float vis = sm.visibility(1, glm::vec3(p), {0, 1, 0});
        // The analytic count (skipping points with a tap center within 0.01 texel of the edge).
        int lit = 0;
        bool near_edge = false;
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            glm::dvec2 c(std::floor(w.x) + dx + 0.5, std::floor(w.y) + dy + 0.5);
            double side = glm::dot(c - w0, out);
            near_edge = near_edge || std::fabs(side) < 0.01;
            lit += side > 0;
          }
        EXPECT_GE(vis, prev) << "not monotone at " << k;
        prev = vis;
        if (vis > 0 && vis < 1) ++fractional;
        if (near_edge) continue;
        ++checked;
        EXPECT_FLOAT_EQ(vis, float(lit) / float(pcf * pcf)) << "at " << k << " texels from the edge";
      }
      EXPECT_EQ(sm.visibility(1, glm::vec3(ground_at(mid - double(r + 3) * out)), {0, 1, 0}), 0.0f);
      EXPECT_EQ(prev, 1.0f);
      EXPECT_GT(fractional, 8 * (pcf - 1));
      EXPECT_GT(checked, 0.8 * (2 * (r + 3) * 16 + 1));
    }
}

// The cube's faces are scene::cube_face's: the point light + r lands in the face cube_face(r)
// picks, at its (s, t) times the size, with window depth in [0, 1] between near and far.
TEST(ShadowMaps, CubeFacesFollowTheCubeMapTable) {
  scene::Scene s = occluder_scene(point({0.4f, 6, -0.3f}));
  RasterScene rs(s);
  scene::ShadowMapSettings st;
  st.size = 64;
  ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
  ASSERT_EQ(sm.maps()[0].faces.size(), 6u);
  Pcg32 rng(5);
  int seen[6] = {};
  for (int i = 0; i < 600; ++i) {
    glm::dvec3 r(2 * rng.uniform_double() - 1, 2 * rng.uniform_double() - 1, 2 * rng.uniform_double() - 1);
    if (glm::length(r) < 0.1) continue;
    r = glm::normalize(r) * 6.0;  // beyond the scene's box (from 3.5 away), inside its far corner
    scene::CubeCoord cc = scene::cube_face(glm::vec3(r));
    ++seen[int(cc.face)];
    glm::dvec3 w = window_of(sm.maps()[0].faces[size_t(cc.face)], glm::dvec3(rs.lights[1].position) + r);
    EXPECT_NEAR(w.x / 64, cc.st.x, 1e-5);
    EXPECT_NEAR(w.y / 64, cc.st.y, 1e-5);
    EXPECT_GT(w.z, 0.0);
    EXPECT_LT(w.z, 1.0);
  }
  for (int f = 0; f < 6; ++f) EXPECT_GT(seen[f], 40);
}

// Every vertex of the scene is inside the depth range of the map (all casters drawn), and a
// directional map covers what the camera sees but, clipped to its view, not a huge ground.
TEST(ShadowMaps, MapVolumesHoldTheSceneAndTheCameraView) {
  const scene::Light lights[] = {directional({0.35f, -1, 0.25f}), spot({0.3f, 7, 0.4f}, {0, -1, 0}, 50),
                                 point({0.4f, 6, -0.3f})};
  for (const scene::Light& light : lights) {
    SCOPED_TRACE(int(light.type));
    scene::Scene s = occluder_scene(light);
    s.objects.push_back(object_of(quad_mesh({-100, -0.5f, 100}, {100, -0.5f, 100}, {100, -0.5f, -100}, {-100, -0.5f, -100})));
    s.camera.far = 15;
    RasterScene rs(s);
    scene::ShadowMapSettings st;
    st.size = 256;
    ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
    const LightSource& l = rs.lights[1];
    for (const Tri& t : world_triangles(rs, [](uint32_t) { return true; }))
      for (glm::dvec3 p : {t.a, t.b, t.c}) {
        if (l.type == LightType::Spot && !in_cone(l, p, -1)) continue;
        glm::dvec3 w = window_of(face_for(sm.maps()[0], l, p), p);
        EXPECT_GT(w.z, 0.0);
        EXPECT_LT(w.z, 1.0);
        if (l.type != LightType::Directional) {  // inside the cone, inside the map
          EXPECT_GE(w.x, 0.0);
          EXPECT_LE(w.x, 256.0);
        }
      }
    if (l.type != LightType::Directional) continue;
    const ShadowMapFace& f = sm.maps()[0].faces[0];
    Pcg32 rng(9);
    int visible = 0;
    for (int i = 0; i < 2000; ++i) {
      glm::dvec3 p(-100 + 200 * rng.uniform_double(), -0.5, -100 + 200 * rng.uniform_double());
      if (!in_camera(s, p)) continue;
      ++visible;
      glm::dvec3 w = window_of(f, p);
      EXPECT_TRUE(w.x >= 0 && w.x <= 256 && w.y >= 0 && w.y <= 256) << p.x << " " << p.z;
    }
    EXPECT_GT(visible, 5);
    for (glm::dvec3 c : {glm::dvec3(-100, -0.5, -100), glm::dvec3(100, -0.5, 100)}) {
      glm::dvec3 w = window_of(f, c);
      EXPECT_FALSE(w.x >= 0 && w.x <= 256 && w.y >= 0 && w.y <= 256);
    }
  }
}

// Spots up to 60° get one perspective map holding their whole cone (every direction inside
// the cone lands inside the map, with room for the PCF taps); wider spots get a cube.
TEST(ShadowMaps, SpotMapsCoverTheConeAndWideSpotsGetCubes) {
  for (float cutoff : {5.0f, 30.0f, 60.0f, 61.0f, 90.0f, 180.0f}) {
    SCOPED_TRACE(cutoff);
    const glm::vec3 dir = glm::normalize(glm::vec3(0.2f, -1, 0.3f));
    scene::Scene s = occluder_scene(spot({0.3f, 7, 0.4f}, dir, cutoff));
    RasterScene rs(s);
    scene::ShadowMapSettings st;
    st.size = 64;
    st.pcf = 5;
    ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
    ASSERT_EQ(sm.maps()[0].faces.size(), cutoff <= 60 ? 1u : 6u);
    if (cutoff > 60) continue;
    auto [u, v] = across(glm::dvec3(dir));
    Pcg32 rng(2);
    for (int i = 0; i < 500; ++i) {
      double a = double(cutoff) * kPi / 180 * std::sqrt(rng.uniform_double()), phi = 2 * kPi * rng.uniform_double();
      glm::dvec3 d = std::cos(a) * glm::dvec3(dir) + std::sin(a) * (std::cos(phi) * u + std::sin(phi) * v);
      glm::dvec3 w = window_of(sm.maps()[0].faces[0], glm::dvec3(rs.lights[1].position) + 5.0 * d);
      EXPECT_TRUE(w.x >= 3 && w.x <= 61 && w.y >= 3 && w.y <= 61) << w.x << " " << w.y;  // pcf 5 taps inside
    }
  }
}

TEST(ShadowMaps, DebugImageLaysOutTheFirstMap) {
  {
    scene::Scene s = occluder_scene(directional({0.35f, -1, 0.25f}));
    s.lights.push_back(point({0, 5, 0}));
    RasterScene rs(s);
    scene::ShadowMapSettings st;
    st.size = 128;
    ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
    ASSERT_EQ(sm.maps().size(), 2u);
    ImageF img = sm.debug_image();
    ASSERT_EQ(img.width(), 128);
    ASSERT_EQ(img.height(), 128);
    ASSERT_EQ(img.channels(), 1);
    const DepthImage& d = sm.maps()[0].faces[0].depth;
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) ASSERT_EQ(img.at(x, y), d.at(x, y));
  }
  {
    // A point light over the ground alone: nothing above it (+y face empty), the ground below.
    scene::Scene s = base(point({0, 3, 0}));
    s.objects.push_back(object_of(quad_mesh({-8, 0, 8}, {8, 0, 8}, {8, 0, -8}, {-8, 0, -8})));
    RasterScene rs(s);
    scene::ShadowMapSettings st;
    st.size = 64;
    ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
    ImageF img = sm.debug_image();
    ASSERT_EQ(img.width(), 6 * 64);
    ASSERT_EQ(img.height(), 64);
    for (int f = 0; f < 6; ++f) {  // each face upside down: t = 0 on the image's top row
      const DepthImage& d = sm.maps()[0].faces[size_t(f)].depth;
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) ASSERT_EQ(img.at(f * 64 + x, 63 - y), d.at(x, y));
    }
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        EXPECT_EQ(img.at(2 * 64 + x, y), 1.0f);  // +y: sky
        EXPECT_LT(img.at(3 * 64 + x, y), 1.0f);  // -y: the ground fills the face
      }
    // +x: tc = -ry, t grows downward, so the side faces stand upright in the image as in a
    // skybox file: the ground in the bottom rows, the sky in the top rows.
    for (int f : {0, 1, 4, 5}) {
      EXPECT_LT(img.at(f * 64 + 32, 10), 1.0f);
      EXPECT_EQ(img.at(f * 64 + 32, 54), 1.0f);
    }
  }
  scene::Scene empty = base(point({0, 3, 0}));
  RasterScene rs(empty);
  ShadowMaps sm = ShadowMaps::build(rs, glm::mat4(1.0f), {});
  EXPECT_TRUE(sm.debug_image().empty());
  EXPECT_EQ(sm.visibility(1, {0, 0, 0}, {0, 1, 0}), 1.0f);
}

TEST(ShadowMaps, LitWhereTheMapSaysNothing) {
  scene::Scene s = occluder_scene(spot({0.3f, 7, 0.4f}, {0, -1, 0}, 40));
  RasterScene rs(s);
  scene::ShadowMapSettings st;
  st.size = 128;
  ShadowMaps sm = ShadowMaps::build(rs, s.camera.clip_from_world(1.0f), st);
  const glm::vec3 under(0.3f, 0, 0.4f);  // in the box's shadow
  ASSERT_EQ(sm.visibility(1, under, {0, 1, 0}), 0.0f);
  EXPECT_EQ(sm.visibility(0, under, {0, 1, 0}), 1.0f);   // ambient: no map
  EXPECT_EQ(sm.visibility(7, under, {0, 1, 0}), 1.0f);   // no such light
  EXPECT_EQ(sm.visibility(-1, under, {0, 1, 0}), 1.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(sm.visibility(1, {nan, 0, 0}, {0, 1, 0}), 1.0f);
  EXPECT_EQ(sm.visibility(1, under, {nan, nan, nan}), 0.0f);  // no normal: p's own depth
  EXPECT_EQ(sm.visibility(1, under, {0, 0, 0}), 0.0f);
  EXPECT_EQ(sm.visibility(1, {0.3f, 14, 0.4f}, {0, 1, 0}), 1.0f);     // behind the light
  EXPECT_EQ(sm.visibility(1, {0.3f, -500, 0.4f}, {0, 1, 0}), 1.0f);   // beyond the far plane
  EXPECT_EQ(sm.visibility(1, {30, 0, 0.4f}, {0, 1, 0}), 1.0f);        // outside the cone's map

  scene::ShadowMapSettings bad;
  bad.pcf = 4;
  EXPECT_THROW(ShadowMaps::build(rs, glm::mat4(1.0f), bad), Error);
  bad = {};
  bad.size = 8;
  EXPECT_THROW(ShadowMaps::build(rs, glm::mat4(1.0f), bad), Error);
  bad = {};
  bad.bias = -1;
  EXPECT_THROW(ShadowMaps::build(rs, glm::mat4(1.0f), bad), Error);
  rs.lights[1].direction = glm::vec3(0);
  EXPECT_THROW(ShadowMaps::build(rs, glm::mat4(1.0f), st), Error);
}

}  // namespace
}  // namespace cgpipe::raster
