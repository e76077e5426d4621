// Stencil shadow volumes (shadow_volume.cpp) against independent definitions: the volume
// is closed and outward (every edge, points at infinity included, has exactly its two
// opposite triangles; the near cap faces the light), a sphere's silhouette is its equator,
// and the z-fail masks equal brute-force ray casting from each visible point to the light
// against the closed meshes' triangles (point, spot, directional lights; camera inside a
// volume; self-shadowing), except within two pixels of a shadow or object boundary.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <tuple>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "raster_test_scenes.hpp"

namespace cgpipe::raster {
namespace {

using testing::geodesic_sphere;
using testing::object_of;
using testing::quad_mesh;

constexpr double kPi = 3.14159265358979323846;

// A torus around the y axis (ring radius R, tube radius r), vertices shared: closed.
mesh::IndexedMesh torus_mesh(int nu, int nv, float R, float r) {
  mesh::IndexedMesh m;
  m.normals.binding = mesh::Binding::PerVertex;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
      const glm::vec3 c(float(R * std::cos(u)), 0.0f, float(R * std::sin(u)));
      const glm::vec3 n(float(std::cos(v) * std::cos(u)), float(std::sin(v)), float(std::cos(v) * std::sin(u)));
      m.positions.push_back(c + r * n);
      m.normals.values.push_back(n);
    }
  auto id = [&](int i, int j) { return uint32_t(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      // Outward: (d/dv) x (d/du) points along +n, so each triangle runs along v first.
      m.add_face({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      m.add_face({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return m;
}

// An axis-aligned box with one normal per face (per-corner normals: the raster mesh splits
// every corner vertex in three, so closedness needs welding).
mesh::IndexedMesh box_mesh(glm::vec3 lo, glm::vec3 hi) {
  mesh::IndexedMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  const uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  const glm::vec3 normals[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  m.normals.binding = mesh::Binding::PerCorner;
  for (int f = 0; f < 6; ++f) {
    m.add_face({quads[f][0], quads[f][1], quads[f][2]});
    m.add_face({quads[f][0], quads[f][2], quads[f][3]});
    m.normals.values.push_back(normals[f]);
    for (int k = 0; k < 6; ++k) m.normals.indices.push_back(uint32_t(f));
  }
  return m;
}

mesh::IndexedMesh translated(mesh::IndexedMesh m, glm::vec3 d) {
  for (auto& p : m.positions) p += d;
  return m;
}

// Two disjoint spheres in one mesh (closed, two components).
mesh::IndexedMesh two_spheres() {
  mesh::IndexedMesh a = translated(geodesic_sphere(3, 0.5f), {-0.8f, 0, 0});
  mesh::IndexedMesh b = translated(geodesic_sphere(3, 0.4f), {0.8f, 0.2f, 0});
  const uint32_t off = uint32_t(a.positions.size());
  for (auto& p : b.positions) a.positions.push_back(p);
  for (auto& n : b.normals.values) a.normals.values.push_back(n);
  for (uint32_t f = 0; f < b.num_faces(); ++f) {
    auto fv = b.face(mesh::FaceHandle{f});
    a.add_face({fv[0] + off, fv[1] + off, fv[2] + off});
  }
  return a;
}

scene::Light point_light(glm::vec3 p) { return {.type = scene::LightType::Point, .position = p}; }
scene::Light directional_light(glm::vec3 d) {
  return {.type = scene::LightType::Directional, .direction = glm::normalize(d)};
}
scene::Light spot_light(glm::vec3 p, glm::vec3 target, float cutoff) {
  return {.type = scene::LightType::Spot, .position = p, .direction = glm::normalize(target - p), .cutoff = cutoff};
}
scene::Light ambient_light() { return {.type = scene::LightType::Ambient, .ambient = glm::vec3(0.2f)}; }

// ---- (1) the volume's geometry --------------------------------------------------------------

using Key = std::array<uint32_t, 4>;
Key key_of(glm::vec4 v) {
  Key k;
  std::memcpy(k.data(), &v, sizeof k);
  return k;
}

// Every directed edge (by vertex value; points at infinity are their direction with w = 0)
// appears once and its reverse once; returns the number of triangles checked.
size_t expect_closed_and_oriented(const ShadowVolume& v) {
  std::map<std::pair<Key, Key>, int> edges;
  for (size_t t = 0; t + 2 < v.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      Key a = key_of(v.positions[v.indices[t + size_t(k)]]), b = key_of(v.positions[v.indices[t + size_t(k + 1) % 3]]);
      EXPECT_NE(a, b) << "degenerate volume triangle " << t / 3;
      ++edges[{a, b}];
    }
  size_t bad = 0;
  for (const auto& [e, n] : edges) {
    auto rev = edges.find({e.second, e.first});
    if (n != 1 || rev == edges.end() || rev->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0u) << "of " << edges.size() << " directed edges";
  return v.indices.size() / 3;
}

// Light-facing triangles of the raster mesh in world space, counted independently.
size_t facing(const RasterMesh& m, const LightSource& l) {
  size_t n = 0;
  for (size_t t = 0; t < m.indices.size(); t += 3) {
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k)
      p[k] = glm::dvec3(m.world_from_object * glm::vec4(m.positions[m.indices[t + size_t(k)]], 1));
    // A mirroring transform turns the winding: outward is then the other cross product.
    const double mirror = glm::determinant(glm::mat3(m.world_from_object)) < 0 ? -1.0 : 1.0;
    glm::dvec3 nrm = mirror * glm::cross(p[1] - p[0], p[2] - p[0]);
    double s = l.type == LightType::Directional ? -glm::dot(nrm, glm::dvec3(l.direction))
                                                : glm::dot(nrm, glm::dvec3(l.position) - p[0]);
    n += s > 0 ? 1 : 0;
  }
  return n;
}

TEST(ShadowVolume, VolumesAreClosedAndFaceOutward) {
  scene::Scene s = testing::base_scene(8, 8);
  s.lights.clear();
  const glm::mat4 spin = glm::rotate(glm::translate(glm::mat4(1), glm::vec3(0.3f, 1, -0.2f)), 0.7f, glm::vec3(1, 1, 0));
  s.objects.push_back(object_of(geodesic_sphere(3, 0.8f), 0, spin));
  s.objects.push_back(object_of(torus_mesh(24, 12, 1.0f, 0.3f), 0, spin));
  s.objects.push_back(object_of(box_mesh({-1, -0.5f, -0.3f}, {1, 0.5f, 0.3f}), 0, spin));
  s.objects.push_back(object_of(two_spheres(), 0, glm::scale(glm::mat4(1), glm::vec3(-1, 1, 1))));  // mirrored
  RasterScene rs(s);
  const LightSource lights[] = {to_light_source(point_light({2, 5, 3})),
                                to_light_source(directional_light({-1, -2, -0.5f})),
                                to_light_source(spot_light({-3, 4, 2}, {0, 0, 0}, 30))};
  ASSERT_EQ(rs.meshes.size(), 4u);
  for (const RasterMesh& m : rs.meshes)
    for (const LightSource& l : lights) {
      SCOPED_TRACE(::testing::Message() << "object " << m.object << " light type " << int(l.type));
      ShadowVolume v = shadow_volume(m, l);
      ASSERT_FALSE(v.indices.empty());
      EXPECT_GT(v.silhouette_edges, 0u);
      expect_closed_and_oriented(v);
      // The near cap (all three points finite) is the light-facing triangles, each facing
      // the light; with the closedness above, every triangle faces out of the volume.
      size_t near_cap = 0;
      for (size_t t = 0; t < v.indices.size(); t += 3) {
        glm::vec4 a = v.positions[v.indices[t]], b = v.positions[v.indices[t + 1]], c = v.positions[v.indices[t + 2]];
        if (a.w == 0 || b.w == 0 || c.w == 0) continue;
        ++near_cap;
        glm::dvec3 n = glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
        double toward = l.type == LightType::Directional ? -glm::dot(n, glm::dvec3(l.direction))
                                                         : glm::dot(n, glm::dvec3(l.position) - glm::dvec3(a));
        EXPECT_GT(toward, 0.0);
      }
      EXPECT_EQ(near_cap, facing(m, l));
      // Points at infinity: (p - L, 0) of a vertex p, or the directional light's direction.
      for (const glm::vec4& p : v.positions) {
        if (p.w == 0 && l.type == LightType::Directional) {
          EXPECT_EQ(glm::vec3(p), l.direction);
        }
      }
    }
}

TEST(ShadowVolume, SphereSilhouetteIsItsEquator) {
  // The geodesic sphere has the great circle z = 0 as a loop of edges; lit along z from
  // afar, the triangles above it face the light and those below do not.
  scene::Scene s = testing::base_scene(8, 8);
  s.objects.push_back(object_of(geodesic_sphere(4)));
  RasterScene rs(s);
  const RasterMesh& m = rs.meshes[0];
  std::set<std::pair<std::tuple<float, float, float>, std::tuple<float, float, float>>> equator;
  for (size_t t = 0; t < m.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      glm::vec3 a = m.positions[m.indices[t + size_t(k)]], b = m.positions[m.indices[t + size_t(k + 1) % 3]];
      if (a.z != 0 || b.z != 0) continue;
      auto ta = std::make_tuple(a.x, a.y, a.z), tb = std::make_tuple(b.x, b.y, b.z);
      equator.insert({std::min(ta, tb), std::max(ta, tb)});
    }
  EXPECT_EQ(equator.size(), 4u << 4);
  for (const LightSource& l :
       {to_light_source(directional_light({0, 0, -1})), to_light_source(point_light({0, 0, 100}))}) {
    ShadowVolume v = shadow_volume(m, l);
    EXPECT_EQ(v.silhouette_edges, equator.size());
  }
}

TEST(ShadowVolume, OpenMeshesCastNothing) {
  scene::Scene s = testing::base_scene(64, 48);
  s.lights = {point_light({0, 4, 0})};
  s.camera.eye = {0, 3, 3};
  s.camera.target = {0, 0, 0};
  s.objects.push_back(object_of(quad_mesh({-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, {-3, 0, -3})));  // ground
  s.objects.push_back(object_of(quad_mesh({-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1})));  // occluder, open
  mesh::IndexedMesh holed = geodesic_sphere(2, 0.5f);  // a sphere missing one triangle
  mesh::IndexedMesh cut;
  cut.positions = holed.positions;
  cut.normals = holed.normals;
  for (uint32_t f = 1; f < holed.num_faces(); ++f) {
    auto fv = holed.face(mesh::FaceHandle{f});
    cut.add_face({fv[0], fv[1], fv[2]});
  }
  s.objects.push_back(object_of(translated(cut, {1.5f, 1.5f, 0})));
  // A closed box of two materials is two open raster meshes: shadow_volume (one mesh) casts
  // nothing for either; shadow_volume_masks closes them together (tested with ray casting).
  s.materials.push_back(scene::Material{.name = "second"});
  mesh::IndexedMesh box = box_mesh({-2.5f, 0.5f, -2.5f}, {-2.0f, 1.0f, -2.0f});
  for (uint32_t f = 0; f < box.num_faces(); ++f) box.face_materials.push_back(int(f / 6));
  s.objects.push_back(object_of(box));
  RasterScene rs(s);
  ASSERT_EQ(rs.meshes.size(), 5u);
  for (const RasterMesh& m : rs.meshes) {
    ShadowVolume v = shadow_volume(m, rs.lights[0]);
    EXPECT_TRUE(v.indices.empty());
    EXPECT_TRUE(v.positions.empty());
    EXPECT_EQ(v.silhouette_edges, 0u);
  }
  const glm::mat4 clip = rs.camera.clip_from_world(64.0f / 48.0f);
  DepthImage d = render_depth(rs, clip, 64, 48, {});
  s.objects.pop_back();  // the masks of the open meshes alone
  RasterScene open_only(s);
  uint64_t fill = 1;
  std::vector<uint32_t> mask = shadow_volume_masks(open_only, clip, d, &fill);
  ASSERT_EQ(mask.size(), d.depth.size());
  for (uint32_t b : mask) EXPECT_EQ(b, 0u);
  EXPECT_EQ(fill, 0u);
}

// ---- (2)-(4) masks against ray casting ------------------------------------------------------

struct Tri {
  glm::dvec3 a, b, c;
};
struct Occluder {
  std::vector<Tri> tris;
  glm::dvec3 center{0};
  double radius = 0;
};

// Möller-Trumbore: the ray parameter of the hit, or -1.
double intersect(const Tri& t, const glm::dvec3& o, const glm::dvec3& d) {
  const glm::dvec3 e1 = t.b - t.a, e2 = t.c - t.a, p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::fabs(det) < 1e-300) return -1;
  const double inv = 1.0 / det;
  const glm::dvec3 s = o - t.a;
  const double u = glm::dot(s, p) * inv;
  if (u < 0 || u > 1) return -1;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) * inv;
  if (v < 0 || u + v > 1) return -1;
  return glm::dot(e2, q) * inv;
}

struct Truth {
  std::vector<uint8_t> shadowed;  // per pixel, for one light
  std::vector<double> hit;        // distance to the first occluder hit (0 = none)
};

// For each visible pixel, the world point from its depth and the ray toward the light
// (segment to a point/spot light, half-line against a directional light's direction)
// against the triangles of the closed meshes; hits within `eps` of the point are its own.
Truth ray_cast(const RasterScene& rs, const std::vector<uint32_t>& closed_objects, const glm::mat4& clip,
               const DepthImage& d, const LightSource& l, double eps = 2e-3) {
  std::vector<Occluder> occ;
  for (const RasterMesh& m : rs.meshes) {
    if (std::find(closed_objects.begin(), closed_objects.end(), m.object) == closed_objects.end()) continue;
    Occluder o;
    glm::dvec3 lo(1e300), hi(-1e300);
    for (size_t t = 0; t < m.indices.size(); t += 3) {
      glm::dvec3 p[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = glm::dvec3(m.world_from_object * glm::vec4(m.positions[m.indices[t + size_t(k)]], 1));
        lo = glm::min(lo, p[k]);
        hi = glm::max(hi, p[k]);
      }
      o.tris.push_back({p[0], p[1], p[2]});
    }
    o.center = 0.5 * (lo + hi);
    o.radius = 0.5 * glm::length(hi - lo) + 1e-6;
    occ.push_back(std::move(o));
  }
  const glm::dmat4 inv = glm::inverse(glm::dmat4(clip));
  Truth out;
  out.shadowed.assign(d.depth.size(), 0);
  out.hit.assign(d.depth.size(), 0);
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x) {
      const size_t i = size_t(y) * size_t(d.width) + size_t(x);
      if (d.depth[i] >= 1.0f) continue;
      glm::dvec4 ndc(2.0 * (x + 0.5) / d.width - 1.0, 2.0 * (y + 0.5) / d.height - 1.0, 2.0 * d.depth[i] - 1.0, 1.0);
      glm::dvec4 w = inv * ndc;
      const glm::dvec3 p = glm::dvec3(w) / w.w;
      glm::dvec3 dir;
      double tmax;
      if (l.type == LightType::Directional) {
        dir = -glm::dvec3(l.direction);
        tmax = 1e300;
      } else {
        dir = glm::dvec3(l.position) - p;
        tmax = glm::length(dir);
        dir /= tmax;
      }
      double best = 1e300;
      for (const Occluder& o : occ) {
        // Skip occluders whose bounding sphere the ray misses.
        const glm::dvec3 oc = o.center - p;
        const double along = glm::dot(oc, dir);
        if (glm::dot(oc, oc) - along * along > o.radius * o.radius) continue;
        if (along + o.radius < 0) continue;
        for (const Tri& t : o.tris) {
          double h = intersect(t, p, dir);
          if (h > eps && h < tmax && h < best) best = h;
        }
      }
      if (best < 1e300) {
        out.shadowed[i] = 1;
        out.hit[i] = best;
      }
    }
  return out;
}

struct Comparison {
  size_t shadowed = 0, mismatched = 0, excused = 0, compared = 0;
};

// Pixels within 2 of a change in the ray-cast truth or in the visible object (or empty)
// are excused; everywhere else the mask bit must equal the truth.
Comparison compare(const std::vector<uint32_t>& mask, uint32_t bit, const Truth& truth, const DepthImage& d) {
  Comparison c;
  const int W = d.width, H = d.height;
  auto id = [&](int x, int y) {
    const size_t i = size_t(y) * size_t(W) + size_t(x);
    return d.depth[i] < 1.0f ? d.object[i] : 0u;
  };
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * size_t(W) + size_t(x);
      const bool v = (mask[i] & bit) != 0;
      if (d.depth[i] >= 1.0f) {
        EXPECT_FALSE(v) << "empty pixel " << x << "," << y << " shadowed";
        continue;
      }
      c.shadowed += truth.shadowed[i];
      bool edge = false;
      for (int dy = -2; dy <= 2 && !edge; ++dy)
        for (int dx = -2; dx <= 2 && !edge; ++dx) {
          const int xx = std::clamp(x + dx, 0, W - 1), yy = std::clamp(y + dy, 0, H - 1);
          const size_t j = size_t(yy) * size_t(W) + size_t(xx);
          edge = truth.shadowed[j] != truth.shadowed[i] || id(xx, yy) != id(x, y);
        }
      if (edge) {
        ++c.excused;
        continue;
      }
      ++c.compared;
      if (v != (truth.shadowed[i] != 0)) {
        if (c.mismatched < 5)
          ADD_FAILURE() << "pixel " << x << "," << y << " mask " << v << " truth " << int(truth.shadowed[i]);
        ++c.mismatched;
      }
    }
  return c;
}

// Ground (open: receives, casts nothing), a sphere, a tilted torus and a box; an ambient
// light first (never a shadow bit), then point, spot and directional lights.
void expect_masks_match_ray_casting(bool orthographic) {
  const int W = 160, H = 120;
  scene::Scene s = testing::base_scene(W, H);
  s.lights = {ambient_light(), point_light({1.5f, 4.5f, 1.5f}), spot_light({-2.5f, 3.5f, 1}, {0, 0, 0}, 40),
              directional_light({0.35f, -1, -0.25f})};
  s.camera.eye = {0.5f, 3.2f, 5.0f};
  s.camera.target = {0, 0.4f, 0};
  if (orthographic) {
    s.camera.projection = scene::Projection::Orthographic;
    s.camera.ortho_height = 4.5f;
    s.camera.near = 1;
    s.camera.far = 12;
  }
  s.objects.push_back(object_of(quad_mesh({-5, 0, 5}, {5, 0, 5}, {5, 0, -5}, {-5, 0, -5})));
  s.objects.push_back(object_of(translated(geodesic_sphere(3, 0.7f), {-0.6f, 1.1f, 0})));
  const glm::mat4 torus_frame =
      glm::rotate(glm::translate(glm::mat4(1), glm::vec3(1.1f, 0.7f, 0.4f)), 1.0f, glm::vec3(1, 0, 0.3f));
  s.objects.push_back(object_of(torus_mesh(32, 16, 0.6f, 0.2f), 0, torus_frame));
  // The box has two materials: two raster meshes, each open, closed together.
  s.materials.push_back(scene::Material{.name = "second"});
  mesh::IndexedMesh box = box_mesh({-2.0f, 0.0f, -1.6f}, {-1.4f, 0.9f, -1.0f});
  for (uint32_t f = 0; f < box.num_faces(); ++f) box.face_materials.push_back(int(f % 2));
  s.objects.push_back(object_of(box));
  RasterScene rs(s);
  ASSERT_EQ(rs.meshes.size(), 5u);
  const glm::mat4 clip = rs.camera.clip_from_world(float(W) / float(H));
  DepthImage d = render_depth(rs, clip, W, H, {.want_object = true});
  uint64_t fill = 0;
  std::vector<uint32_t> mask = shadow_volume_masks(rs, clip, d, &fill);
  ASSERT_EQ(mask.size(), size_t(W) * size_t(H));
  EXPECT_GT(fill, uint64_t(W) * uint64_t(H));
  const std::vector<int> sl = shadow_lights(rs);
  ASSERT_EQ(sl.size(), 3u);
  for (size_t i = 0; i < sl.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "light " << sl[i]);
    Truth t = ray_cast(rs, {1, 2, 3}, clip, d, rs.lights[size_t(sl[i])]);
    Comparison c = compare(mask, 1u << i, t, d);
    EXPECT_EQ(c.mismatched, 0u);
    EXPECT_GT(c.shadowed, size_t(W * H) / 20);  // a real test: plenty of shadow
    EXPECT_LT(c.excused, size_t(W * H) / 4);
    EXPECT_GT(c.compared, size_t(W * H) / 2);
  }
  for (uint32_t m : mask) EXPECT_EQ(m >> 3, 0u);  // only three shadowing lights
}

TEST(ShadowVolume, MasksMatchRayCastingForPointSpotAndDirectionalLights) { expect_masks_match_ray_casting(false); }

// Orthographic: every point at infinity has w = 0 (cut at w = 2^-60 far past the far plane).
TEST(ShadowVolume, MasksMatchRayCastingThroughAnOrthographicCamera) { expect_masks_match_ray_casting(true); }

TEST(ShadowVolume, CameraInsideAVolume) {
  // The camera stands under a large slab, inside its shadow volume, looking at the ground in
  // the umbra and past the slab's edge into the light; z-pass counting would invert here.
  const int W = 128, H = 96;
  scene::Scene s = testing::base_scene(W, H);
  s.lights = {directional_light({0.15f, -1, 0.1f}), point_light({0.5f, 6, -0.5f})};
  s.camera.eye = {0, 1.2f, 1.5f};
  s.camera.target = {0.8f, 0, -2.5f};
  s.camera.fov_y = 70;
  s.objects.push_back(object_of(quad_mesh({-20, 0, 20}, {20, 0, 20}, {20, 0, -20}, {-20, 0, -20})));
  s.objects.push_back(object_of(box_mesh({-3, 2, -3}, {3, 2.3f, 3})));
  RasterScene rs(s);
  const glm::mat4 clip = rs.camera.clip_from_world(float(W) / float(H));
  DepthImage d = render_depth(rs, clip, W, H, {.want_object = true});
  std::vector<uint32_t> mask = shadow_volume_masks(rs, clip, d);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(::testing::Message() << "light " << i);
    // Both lights are above the slab: the eye itself is in its shadow.
    Truth t = ray_cast(rs, {1}, clip, d, rs.lights[size_t(i)]);
    Comparison c = compare(mask, 1u << i, t, d);
    EXPECT_EQ(c.mismatched, 0u);
    EXPECT_GT(c.shadowed, size_t(W * H) / 3);
    EXPECT_LT(c.shadowed, size_t(W * H) * 9 / 10);  // some ground in the light, too
    EXPECT_GT(c.compared, size_t(W * H) / 2);
  }
}

TEST(ShadowVolume, ClosedMeshesShadowThemselves) {
  // A flat torus lit at a low angle: the near side of the ring shadows the inner wall of the
  // far side, which faces the light (a cast shadow, hit farther than the tube is thick). And
  // one mesh of two spheres, the first shadowing the second.
  const int W = 160, H = 120;
  scene::Scene s = testing::base_scene(W, H);
  s.lights = {directional_light({1, -0.12f, 0.05f}), point_light({-4, 0.6f, 0.2f})};
  s.camera.eye = {-1.5f, 2.8f, 2.5f};
  s.camera.target = {0.3f, 0, 0};
  s.objects.push_back(object_of(torus_mesh(36, 18, 1.0f, 0.3f)));
  s.objects.push_back(object_of(two_spheres(), 0, glm::translate(glm::mat4(1), glm::vec3(0, 0.2f, -1.6f))));
  RasterScene rs(s);
  const glm::mat4 clip = rs.camera.clip_from_world(float(W) / float(H));
  DepthImage d = render_depth(rs, clip, W, H, {.want_object = true});
  std::vector<uint32_t> mask = shadow_volume_masks(rs, clip, d);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(::testing::Message() << "light " << i);
    Truth t = ray_cast(rs, {0, 1}, clip, d, rs.lights[size_t(i)]);
    Comparison c = compare(mask, 1u << i, t, d);
    EXPECT_EQ(c.mismatched, 0u);
    size_t cast_torus = 0, cast_spheres = 0;
    for (size_t p = 0; p < mask.size(); ++p) {
      if (!(mask[p] & (1u << i)) || t.hit[p] < 0.8) continue;
      cast_torus += d.object[p] == 1 ? 1 : 0;
      cast_spheres += d.object[p] == 2 ? 1 : 0;
    }
    EXPECT_GT(cast_torus, 100u);
    if (i == 0) {
      EXPECT_GT(cast_spheres, 30u);
    }
  }
}

TEST(ShadowVolume, RejectsAMismatchedDepthImage) {
  scene::Scene s = testing::base_scene(8, 8);
  s.objects.push_back(object_of(geodesic_sphere(1)));
  RasterScene rs(s);
  DepthImage d;
  d.width = 8;
  d.height = 8;
  d.depth.assign(10, 1.0f);
  EXPECT_THROW(shadow_volume_masks(rs, glm::mat4(1), d), Error);
}

// The masks and the fill count are the same for any thread count (each tile writes its own
// pixels; the fill is a sum of integers): a 20k-triangle torus over a floor, one thread against
// two and three. (The timing, against OpenGL's stencil volumes, is bench_shadows' case (v).)
TEST(ShadowVolume, MasksAreTheSameForAnyThreadCount) {
  const int W = 640, H = 360;
  scene::Scene s = testing::base_scene(W, H);
  s.lights = {point_light({2, 6, 3})};
  s.camera.eye = {0, 2.5f, 4};
  s.camera.target = {0, 0.3f, 0};
  s.objects.push_back(object_of(quad_mesh({-8, 0, 8}, {8, 0, 8}, {8, 0, -8}, {-8, 0, -8})));
  s.objects.push_back(object_of(torus_mesh(100, 100, 1.2f, 0.4f), 0, glm::translate(glm::mat4(1), glm::vec3(0, 1, 0))));
  RasterScene rs(s);
  ASSERT_EQ(rs.meshes[1].num_triangles(), 20000u);
  const glm::mat4 clip = rs.camera.clip_from_world(float(W) / float(H));
  const DepthImage d = render_depth(rs, clip, W, H, {});
  std::vector<uint32_t> masks[3];
  uint64_t fill[3] = {};
  for (int t = 1; t <= 3; ++t) {
    ThreadLimit limit(t);
    masks[t - 1] = shadow_volume_masks(rs, clip, d, &fill[t - 1]);
  }
  for (int t = 2; t <= 3; ++t) {
    EXPECT_TRUE(masks[t - 1] == masks[0]) << t << " threads";
    EXPECT_EQ(fill[t - 1], fill[0]) << t << " threads";
  }
  size_t shadowed = 0;
  for (uint32_t m : masks[0]) shadowed += m & 1u;
  // The torus shadows part of the floor and of itself: neither no pixel nor every pixel.
  EXPECT_GT(shadowed, size_t(W) * H / 50) << shadowed;
  EXPECT_LT(shadowed, size_t(W) * H / 2) << shadowed;
}

}  // namespace
}  // namespace cgpipe::raster
