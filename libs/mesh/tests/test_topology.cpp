// Topology counts on meshes with known answers, and against brute-force definitions on
// random meshes.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <map>
#include <random>
#include <set>

#include "cgpipe/mesh/topology.hpp"
#include "shapes.hpp"

namespace cgpipe::mesh {

namespace test {
IndexedMesh icosphere(int levels, float radius) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  IndexedMesh m;
  for (glm::vec3 p : {glm::vec3(-1, t, 0), glm::vec3(1, t, 0), glm::vec3(-1, -t, 0), glm::vec3(1, -t, 0),
                      glm::vec3(0, -1, t), glm::vec3(0, 1, t), glm::vec3(0, -1, -t), glm::vec3(0, 1, -t),
                      glm::vec3(t, 0, -1), glm::vec3(t, 0, 1), glm::vec3(-t, 0, -1), glm::vec3(-t, 0, 1)})
    m.add_vertex(glm::normalize(p) * radius);
  const uint32_t f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                             {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& tri : f) m.add_face({tri[0], tri[1], tri[2]});
  for (int l = 0; l < levels; ++l) {
    IndexedMesh n;
    n.positions = m.positions;
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      uint32_t v = n.add_vertex(glm::normalize(n.positions[a] + n.positions[b]) * radius).idx;
      mid.emplace(key, v);
      return v;
    };
    for (uint32_t fi = 0; fi < m.num_faces(); ++fi) {
      auto vs = m.face(FaceHandle(fi));
      uint32_t a = vs[0], b = vs[1], c = vs[2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      n.add_face({a, ab, ca});
      n.add_face({b, bc, ab});
      n.add_face({c, ca, bc});
      n.add_face({ab, bc, ca});
    }
    m = std::move(n);
  }
  return m;
}
}  // namespace test

using namespace test;

TEST(Topology, CubeCountsAreaVolume) {
  MeshInfo i = mesh_info(cube(1.0f));
  EXPECT_EQ(i.vertices, 8u);
  EXPECT_EQ(i.faces, 6u);
  EXPECT_EQ(i.edges, 12u);
  EXPECT_EQ(i.euler_characteristic, 2);
  EXPECT_EQ(i.genus, 0);
  EXPECT_TRUE(i.closed && i.oriented && i.manifold && i.orientable);
  EXPECT_EQ(i.components, 1u);
  EXPECT_EQ(i.boundary_loops, 0u);
  EXPECT_DOUBLE_EQ(i.area, 24.0);
  ASSERT_TRUE(i.volume.has_value());
  EXPECT_NEAR(*i.volume, 8.0, 1e-12);
  EXPECT_EQ(i.bbox_min, glm::vec3(-1.0f));
  EXPECT_EQ(i.bbox_max, glm::vec3(1.0f));
}

TEST(Topology, FlippedCubeHasNegativeVolumeAndMixedIsNotOriented) {
  IndexedMesh c = cube(0.5f);
  IndexedMesh flipped = c;
  for (uint32_t f = 0; f < flipped.num_faces(); ++f)
    std::reverse(flipped.face_vertices.begin() + flipped.face_offsets[f],
                 flipped.face_vertices.begin() + flipped.face_offsets[f + 1]);
  MeshInfo fi = mesh_info(flipped);
  ASSERT_TRUE(fi.volume.has_value());
  EXPECT_NEAR(*fi.volume, -1.0, 1e-12);
  IndexedMesh mixed = c;
  std::reverse(mixed.face_vertices.begin(), mixed.face_vertices.begin() + 4);  // one face flipped
  MeshInfo mi = mesh_info(mixed);
  EXPECT_FALSE(mi.oriented);
  EXPECT_TRUE(mi.orientable);
  EXPECT_FALSE(mi.volume.has_value());
  EXPECT_EQ(mi.genus, 0);  // genus needs orientability, not a consistent orientation
}

TEST(Topology, SpheresAreGenusZeroAndConvergeToAnalyticAreaVolume) {
  MeshInfo uv = mesh_info(uv_sphere(24, 12));
  EXPECT_EQ(uv.euler_characteristic, 2);
  EXPECT_EQ(uv.genus, 0);
  EXPECT_TRUE(uv.closed && uv.oriented);
  const double pi = std::numbers::pi;
  double prev_err = 1e9;
  for (int level : {3, 4, 5}) {
    MeshInfo ico = mesh_info(icosphere(level, 2.0f));
    EXPECT_EQ(ico.euler_characteristic, 2);
    EXPECT_EQ(ico.genus, 0);
    ASSERT_TRUE(ico.volume.has_value());
    // An inscribed polyhedron: below the sphere's area and volume, converging as 1/faces.
    double a = 4 * pi * 4, v = 4.0 / 3.0 * pi * 8;
    EXPECT_LT(ico.area, a);
    EXPECT_LT(*ico.volume, v);
    double err = (a - ico.area) / a;
    EXPECT_LT(err, prev_err / 3.0);
    prev_err = err;
    if (level == 5) {
      EXPECT_LT(err, 2e-3);
      EXPECT_LT((v - *ico.volume) / v, 3e-3);
    }
  }
}

TEST(Topology, TorusGenusOneDoubleTorusGenusTwo) {
  MeshInfo t = mesh_info(torus(16, 8));
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.genus, 1);
  EXPECT_TRUE(t.closed && t.manifold && t.oriented);
  EXPECT_GT(*t.volume, 0.0);
  // Torus volume 2π²Rr², approached from below by the inscribed polyhedron.
  MeshInfo fine = mesh_info(torus(256, 128));
  double v = 2 * std::numbers::pi * std::numbers::pi * 2.0 * 0.25;
  EXPECT_NEAR(*fine.volume, v, v * 2e-3);
  MeshInfo d = mesh_info(double_torus());
  EXPECT_EQ(d.euler_characteristic, -2);
  EXPECT_EQ(d.genus, 2);
  EXPECT_TRUE(d.closed && d.manifold && d.oriented);
  EXPECT_EQ(d.components, 1u);
}

TEST(Topology, OpenGridOneBoundaryLoop) {
  MeshInfo g = mesh_info(grid(5, 3));
  EXPECT_EQ(g.vertices, 24u);
  EXPECT_EQ(g.faces, 15u);
  EXPECT_EQ(g.edges, 5u * 4 + 6u * 3);
  EXPECT_EQ(g.boundary_edges, 16u);
  EXPECT_EQ(g.boundary_loops, 1u);
  EXPECT_EQ(g.euler_characteristic, 1);
  EXPECT_EQ(g.genus, 0);
  EXPECT_FALSE(g.closed);
  EXPECT_FALSE(g.volume.has_value());
}

TEST(Topology, MoebiusIsNotOrientable) {
  MeshInfo m = mesh_info(moebius(20));
  EXPECT_FALSE(m.orientable);
  EXPECT_FALSE(m.oriented);
  EXPECT_TRUE(m.manifold);
  EXPECT_EQ(m.boundary_loops, 1u);
  EXPECT_EQ(m.boundary_edges, 40u);
  EXPECT_EQ(m.euler_characteristic, 0);
  EXPECT_FALSE(m.genus.has_value());
}

TEST(Topology, TwoComponents) {
  IndexedMesh two = cube();
  append(two, torus(8, 6, 2.0f, 0.5f, {10, 0, 0}));
  MeshInfo i = mesh_info(two);
  EXPECT_EQ(i.components, 2u);
  EXPECT_EQ(i.euler_characteristic, 2);
  EXPECT_EQ(i.genus, 1);
  EXPECT_NEAR(*i.volume, 8.0 + *mesh_info(torus(8, 6)).volume, 1e-4);
}

TEST(Topology, BowtieVertexIsNotVertexManifold) {
  IndexedMesh b;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 1, 0), glm::vec3(-1, 1, 0), glm::vec3(1, -1, 0),
                      glm::vec3(-1, -1, 0)})
    b.add_vertex(p);
  b.add_face({0, 1, 2});
  b.add_face({0, 4, 3});
  MeshInfo i = mesh_info(b);
  EXPECT_TRUE(i.edge_manifold);
  EXPECT_FALSE(i.vertex_manifold);
  EXPECT_FALSE(i.manifold);
  EXPECT_EQ(i.boundary_loops, 2u);
  EXPECT_EQ(i.components, 2u);  // connected through edges only
  EXPECT_FALSE(i.genus.has_value());
}

TEST(Topology, ThreeFacesOnOneEdgeIsNotEdgeManifold) {
  IndexedMesh m;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, -1, 0),
                      glm::vec3(0, 0, 1)})
    m.add_vertex(p);
  m.add_face({0, 1, 2});
  m.add_face({1, 0, 3});
  m.add_face({0, 1, 4});
  MeshInfo i = mesh_info(m);
  EXPECT_FALSE(i.edge_manifold);
  EXPECT_TRUE(i.vertex_manifold);
  EXPECT_FALSE(i.manifold);
  EXPECT_FALSE(i.oriented);
  EXPECT_EQ(i.edges, 7u);
  EXPECT_FALSE(i.genus.has_value());
}

TEST(Topology, DegenerateFaces) {
  IndexedMesh m;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(2, 0, 0), glm::vec3(0, 1, 0)})
    m.add_vertex(p);
  m.add_face({0, 1, 3});  // fine
  m.add_face({0, 1, 2});  // collinear
  m.add_face({0, 0, 3});  // repeated vertex
  EXPECT_EQ(mesh_info(m).degenerate_faces, 2u);
}

// Brute-force definitions on random meshes: edges via std::map, components via BFS over
// faces sharing an edge, boundary edges, oriented by direction counts.
TEST(Topology, RandomMeshesMatchBruteForce) {
  std::mt19937 rng(1234);
  for (int iter = 0; iter < 2000; ++iter) {
    IndexedMesh m;
    uint32_t nv = 3 + rng() % 12;
    for (uint32_t v = 0; v < nv; ++v) m.add_vertex({float(rng() % 100), float(rng() % 100), float(rng() % 100)});
    uint32_t nf = 1 + rng() % 14;
    for (uint32_t f = 0; f < nf; ++f) {
      uint32_t n = std::min(nv, 3 + uint32_t(rng() % 3));
      std::vector<uint32_t> vs;
      while (vs.size() < n) {
        uint32_t v = rng() % nv;
        if (std::find(vs.begin(), vs.end(), v) == vs.end()) vs.push_back(v);
      }
      m.add_face(vs);
    }
    MeshInfo info = mesh_info(m);
    std::map<std::pair<uint32_t, uint32_t>, std::vector<std::pair<uint32_t, bool>>> edges;
    for (uint32_t f = 0; f < nf; ++f) {
      auto vs = m.face(FaceHandle(f));
      for (size_t k = 0; k < vs.size(); ++k) {
        uint32_t a = vs[k], b = vs[(k + 1) % vs.size()];
        edges[std::minmax(a, b)].push_back({f, a < b});
      }
    }
    uint32_t boundary = 0;
    bool manifold_edges = true, oriented = true;
    for (auto& [e, uses] : edges) {
      boundary += uses.size() == 1;
      manifold_edges &= uses.size() <= 2;
      int fwd = 0, bwd = 0;
      for (auto& u : uses) (u.second ? fwd : bwd)++;
      oriented &= fwd <= 1 && bwd <= 1;
    }
    std::vector<int> comp(nf, -1);
    int ncomp = 0;
    for (uint32_t s = 0; s < nf; ++s) {
      if (comp[s] >= 0) continue;
      std::vector<uint32_t> stack{s};
      comp[s] = ncomp;
      while (!stack.empty()) {
        uint32_t f = stack.back();
        stack.pop_back();
        for (auto& [e, uses] : edges) {
          bool has = false;
          for (auto& u : uses) has |= u.first == f;
          if (!has) continue;
          for (auto& u : uses)
            if (comp[u.first] < 0) comp[u.first] = ncomp, stack.push_back(u.first);
        }
      }
      ++ncomp;
    }
    std::set<uint32_t> used(m.face_vertices.begin(), m.face_vertices.end());
    ASSERT_EQ(info.edges, edges.size());
    ASSERT_EQ(info.boundary_edges, boundary);
    ASSERT_EQ(info.edge_manifold, manifold_edges);
    ASSERT_EQ(info.oriented, oriented);
    ASSERT_EQ(info.components, uint32_t(ncomp));
    ASSERT_EQ(info.euler_characteristic, int64_t(used.size()) - int64_t(edges.size()) + int64_t(nf));
    if (info.genus) {
      ASSERT_GE(*info.genus, 0);
    }
  }
}

// Metamorphic: relabeling vertices and rotating each face's corner list changes nothing.
TEST(Topology, InvariantUnderRelabeling) {
  std::mt19937 rng(99);
  for (const IndexedMesh& m0 : {double_torus(), moebius(9), grid(4, 4), uv_sphere(8, 5)}) {
    MeshInfo a = mesh_info(m0);
    std::vector<uint32_t> perm(m0.num_vertices());
    std::iota(perm.begin(), perm.end(), 0u);
    std::shuffle(perm.begin(), perm.end(), rng);
    IndexedMesh m1;
    m1.positions.resize(m0.num_vertices());
    for (uint32_t v = 0; v < m0.num_vertices(); ++v) m1.positions[perm[v]] = m0.positions[v];
    for (uint32_t f = 0; f < m0.num_faces(); ++f) {
      std::vector<uint32_t> vs;
      for (uint32_t v : m0.face(FaceHandle(f))) vs.push_back(perm[v]);
      std::rotate(vs.begin(), vs.begin() + ptrdiff_t(rng() % vs.size()), vs.end());
      m1.add_face(vs);
    }
    MeshInfo b = mesh_info(m1);
    EXPECT_EQ(a.edges, b.edges);
    EXPECT_EQ(a.boundary_loops, b.boundary_loops);
    EXPECT_EQ(a.genus, b.genus);
    EXPECT_EQ(a.orientable, b.orientable);
    EXPECT_EQ(a.oriented, b.oriented);
    // (area is not compared: the fan of a non-planar quad depends on its first corner)
  }
}

TEST(Normals, WeightingsOnACubeCornerAndASphere) {
  IndexedMesh c = cube();
  for (NormalWeighting w : {NormalWeighting::Uniform, NormalWeighting::Angle, NormalWeighting::Area}) {
    auto n = vertex_normals(c, {.weighting = w});
    for (uint32_t v = 0; v < 8; ++v) {
      glm::vec3 expect = glm::normalize(c.positions[v]);  // symmetric corner
      EXPECT_NEAR(glm::dot(n[v], expect), 1.0f, 1e-6f);
    }
  }
  // Uniform vs area weighting differ where face sizes differ: a vertex shared by one big
  // and one small triangle.
  IndexedMesh t;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(4, 0, 0), glm::vec3(0, 4, 0), glm::vec3(0, 0, 1)})
    t.add_vertex(p);
  t.add_face({0, 1, 2});  // normal +z, area 8
  t.add_face({0, 3, 1});  // normal +y... (0,0,0),(0,0,1),(4,0,0): normal -y? area 2
  glm::vec3 n1 = face_normal(t, FaceHandle(0)), n2 = face_normal(t, FaceHandle(1));
  auto u = vertex_normals(t)[0];
  auto a = vertex_normals(t, {.weighting = NormalWeighting::Area})[0];
  EXPECT_NEAR(glm::length(u - glm::normalize(n1 + n2)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(a - glm::normalize(8.0f * n1 + 2.0f * n2)), 0.0f, 1e-6f);
  auto s = icosphere(3, 1.0f);
  for (NormalWeighting w : {NormalWeighting::Uniform, NormalWeighting::Angle, NormalWeighting::Area}) {
    auto n = vertex_normals(s, {.weighting = w});
    for (uint32_t v = 0; v < s.num_vertices(); ++v) EXPECT_GT(glm::dot(n[v], s.positions[v]), 0.999f);
  }
}

}  // namespace cgpipe::mesh
