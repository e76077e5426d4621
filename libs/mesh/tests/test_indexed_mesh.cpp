// IndexedMesh invariants, welding against brute force, triangulation properties, soup and
// seam conversions.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <numbers>
#include <random>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"
#include "cgpipe/mesh/topology.hpp"
#include "shapes.hpp"

namespace cgpipe::mesh {

TEST(IndexedMesh, CheckFindsBrokenInvariants) {
  IndexedMesh m = test::cube();
  EXPECT_NO_THROW(m.check());
  IndexedMesh bad = m;
  bad.face_vertices[3] = 99;
  EXPECT_THROW(bad.check(), Error);
  bad = m;
  bad.normals.binding = Binding::PerVertex;
  bad.normals.values.resize(3);
  EXPECT_THROW(bad.check(), Error);
  bad = m;
  bad.uvs.binding = Binding::PerCorner;
  bad.uvs.values.resize(1);
  bad.uvs.indices.assign(bad.num_corners(), 1);
  EXPECT_THROW(bad.check(), Error);
  bad = m;
  bad.positions[0].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(bad.check(), Error);
}

TEST(Weld, ExactMatchesBruteForce) {
  std::mt19937 rng(7);
  for (int iter = 0; iter < 200; ++iter) {
    std::vector<glm::vec3> pts(1 + rng() % 300);
    for (auto& p : pts) p = {float(rng() % 4), float(rng() % 4) * (rng() % 2 ? 1.0f : -1.0f), float(rng() % 3)};
    pts[0] = {0.0f, -0.0f, 0.0f};
    std::vector<uint32_t> remap;
    uint32_t n = weld_points(pts, {}, remap);
    std::vector<uint32_t> rep;
    for (size_t i = 0; i < pts.size(); ++i) {
      uint32_t found = kInvalidIndex;
      for (uint32_t r = 0; r < rep.size() && found == kInvalidIndex; ++r)
        if (pts[rep[r]] == pts[i]) found = r;  // == treats -0 and +0 as equal
      if (found == kInvalidIndex) found = uint32_t(rep.size()), rep.push_back(uint32_t(i));
      ASSERT_EQ(remap[i], found);
    }
    ASSERT_EQ(n, rep.size());
  }
}

TEST(Weld, ToleranceMatchesBruteForceFirstRepresentative) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int iter = 0; iter < 200; ++iter) {
    const float tol = 0.02f + 0.2f * float(rng() % 5);
    std::vector<glm::vec3> pts(1 + rng() % 400);
    for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
    std::vector<uint32_t> remap;
    uint32_t n = weld_points(pts, {.tolerance = tol}, remap);
    std::vector<uint32_t> rep;
    for (size_t i = 0; i < pts.size(); ++i) {
      uint32_t found = kInvalidIndex;
      for (uint32_t r = 0; r < rep.size() && found == kInvalidIndex; ++r) {
        glm::dvec3 d = glm::dvec3(pts[rep[r]]) - glm::dvec3(pts[i]);
        if (glm::dot(d, d) <= double(tol) * tol) found = r;
      }
      if (found == kInvalidIndex) found = uint32_t(rep.size()), rep.push_back(uint32_t(i));
      ASSERT_EQ(remap[i], found) << "iter " << iter << " point " << i;
    }
    ASSERT_EQ(n, rep.size());
  }
}

double polygon_area_2d(const std::vector<glm::vec3>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const glm::vec3 &s = p[i], &t = p[(i + 1) % p.size()];
    a += double(s.x) * t.y - double(t.x) * s.y;
  }
  return a / 2;
}

TEST(Triangulate, EarClippingOnRandomStarPolygonsCoversTheArea) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> r(0.2f, 1.0f);
  int fan_wrong = 0;
  for (int iter = 0; iter < 2000; ++iter) {
    // A star-shaped simple polygon: sorted angles, random radii (often non-convex).
    int n = 3 + int(rng() % 20);
    std::vector<float> ang(static_cast<size_t>(n));
    for (auto& a : ang) a = std::uniform_real_distribution<float>(0.0f, 2 * std::numbers::pi_v<float>)(rng);
    std::sort(ang.begin(), ang.end());
    // Gaps below pi keep the origin in the kernel: the polygon is star-shaped, hence simple.
    bool simple = ang.front() + 2 * std::numbers::pi_v<float> - ang.back() < std::numbers::pi_v<float>;
    for (size_t i = 1; i < ang.size(); ++i) simple &= ang[i] - ang[i - 1] < std::numbers::pi_v<float>;
    if (!simple) continue;
    std::vector<glm::vec3> p;
    for (float a : ang) {
      float rr = r(rng);
      p.push_back({rr * std::cos(a), rr * std::sin(a), 0.0f});
    }
    double area = polygon_area_2d(p);
    if (area < 1e-3) continue;
    std::vector<uint32_t> tris;
    triangulate_polygon(p, {.method = Triangulation::EarClipping}, tris);
    ASSERT_EQ(tris.size(), size_t(3 * (n - 2)));
    double sum = 0;
    for (size_t t = 0; t < tris.size(); t += 3) {
      double a = polygon_area_2d({p[tris[t]], p[tris[t + 1]], p[tris[t + 2]]});
      ASSERT_GE(a, -1e-7) << "clockwise ear in iteration " << iter;
      sum += std::abs(a);
    }
    // Counter-clockwise ears that sum to the polygon's area tile it without overlap.
    ASSERT_NEAR(sum, area, 1e-5 * std::max(1.0, area)) << "iteration " << iter;
    std::vector<uint32_t> fan;
    triangulate_polygon(p, {.method = Triangulation::Fan}, fan);
    double fsum = 0;
    for (size_t t = 0; t < fan.size(); t += 3)
      fsum += std::abs(polygon_area_2d({p[fan[t]], p[fan[t + 1]], p[fan[t + 2]]}));
    fan_wrong += std::abs(fsum - area) > 1e-4;
  }
  EXPECT_GT(fan_wrong, 100);  // the test polygons are non-convex enough to break fans
}

TEST(Triangulate, ClockwiseAndTiltedPolygonsKeepTheirOrientation) {
  // An L shape in a tilted plane, both orientations: triangle normals agree with the polygon's.
  std::vector<glm::vec3> l = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  for (auto& p : l) p = glm::vec3(p.x, p.y * 0.6f, p.y * 0.8f);
  for (int flip = 0; flip < 2; ++flip) {
    std::vector<glm::vec3> q = l;
    if (flip) std::reverse(q.begin(), q.end());
    IndexedMesh m;
    m.positions = q;
    m.add_face({0, 1, 2, 3, 4, 5});
    glm::vec3 n = face_normal(m, FaceHandle(0));
    IndexedMesh t = triangulate(m, {.method = Triangulation::EarClipping});
    ASSERT_EQ(t.num_faces(), 4u);
    for (uint32_t f = 0; f < 4; ++f) EXPECT_GT(glm::dot(face_normal(t, FaceHandle(f)), n), 0.999f);
    EXPECT_NEAR(mesh_info(t).area, 3.0, 1e-5);
  }
}

TEST(Triangulate, CarriesPerCornerAttributesAndMaterials) {
  IndexedMesh m = test::cube();
  m.uvs.binding = Binding::PerCorner;
  for (uint32_t c = 0; c < m.num_corners(); ++c) {
    m.uvs.values.push_back({float(c), 0.0f});
    m.uvs.indices.push_back(c);
  }
  m.materials.push_back({.name = "a"});
  m.face_materials.assign(6, 0);
  m.face_materials[2] = -1;
  IndexedMesh t = triangulate(m);
  t.check();
  ASSERT_EQ(t.num_faces(), 12u);
  for (uint32_t c = 0; c < t.num_corners(); ++c) {
    uint32_t src = uint32_t(t.uvs.at(c, 0).x);
    EXPECT_EQ(m.face_vertices[src], t.face_vertices[c]);
  }
  EXPECT_EQ(t.face_materials[4], -1);
  EXPECT_EQ(t.face_materials[5], -1);
  EXPECT_EQ(t.face_materials[0], 0);
}

TEST(Soup, RoundTripThroughWelding) {
  IndexedMesh m = test::torus(10, 6);
  TriangleSoup s = to_soup(m);
  ASSERT_EQ(s.num_triangles(), 120u);
  IndexedMesh back = from_soup(s);
  back.check();
  EXPECT_EQ(back.num_vertices(), m.num_vertices());
  MeshInfo a = mesh_info(back);
  EXPECT_EQ(a.genus, 1);
  EXPECT_TRUE(a.closed && a.oriented);
  // Same triangles corner by corner.
  TriangleSoup s2 = to_soup(back);
  EXPECT_EQ(s2.positions, s.positions);
  // Tolerance welding closes cracks from jittered copies.
  TriangleSoup jitter = s;
  std::mt19937 rng(3);
  for (auto& p : jitter.positions) p += glm::vec3(float(rng() % 100) * 1e-7f);
  IndexedMesh welded = from_soup(jitter, {.tolerance = 1e-4f});
  EXPECT_EQ(welded.num_vertices(), m.num_vertices());
  EXPECT_TRUE(mesh_info(welded).closed);
  EXPECT_GT(from_soup(jitter).num_vertices(), m.num_vertices());
}

TEST(Seams, SplitAndRejoinKeepCornerValues) {
  // A grid with per-corner UVs that differ per face: a seam everywhere.
  IndexedMesh g = test::grid(4, 3);
  g.uvs.binding = Binding::PerCorner;
  for (uint32_t f = 0; f < g.num_faces(); ++f)
    for (uint32_t c = g.face_offsets[f]; c < g.face_offsets[f + 1]; ++c) {
      g.uvs.indices.push_back(uint32_t(g.uvs.values.size()));
      g.uvs.values.push_back({float(f), float(c - g.face_offsets[f])});
    }
  std::vector<uint32_t> orig;
  IndexedMesh s = split_attribute_seams(g, &orig);
  s.check();
  EXPECT_EQ(s.uvs.binding, Binding::PerVertex);
  EXPECT_EQ(s.num_vertices(), g.num_corners());
  for (uint32_t c = 0; c < g.num_corners(); ++c) {
    EXPECT_EQ(s.uvs.at(c, s.face_vertices[c]), g.uvs.at(c, g.face_vertices[c]));
    EXPECT_EQ(orig[s.face_vertices[c]], g.face_vertices[c]);
    EXPECT_EQ(s.positions[s.face_vertices[c]], g.positions[g.face_vertices[c]]);
  }
  // Per-vertex data survive simplification untouched; per-corner data that agree collapse.
  IndexedMesh h = test::grid(3, 3, true);
  IndexedMesh same = split_attribute_seams(h);
  EXPECT_EQ(same.positions, h.positions);
  EXPECT_EQ(same.face_vertices, h.face_vertices);
  IndexedMesh pc = h;
  pc.normals.binding = Binding::PerCorner;
  pc.normals.indices = pc.face_vertices;
  simplify_attribute_bindings(pc);
  EXPECT_EQ(pc.normals.binding, Binding::PerVertex);
  EXPECT_EQ(pc.normals.values, h.normals.values);
}

}  // namespace cgpipe::mesh
