// HalfEdgeMesh against brute-force definitions computed from face lists: round trips,
// counts, circulator order, refusals and repair, Euler operators with check() and Euler
// characteristic after every operation, and the link condition against a set-based one.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/half_edge.hpp"
#include "test_meshes_structures.hpp"

namespace cgpipe::mesh {
namespace {

using test::canonical_faces;

std::vector<std::pair<std::string, IndexedMesh>> good_meshes() {
  std::vector<std::pair<std::string, IndexedMesh>> v;
  v.emplace_back("grid quads", test::grid_mesh(7, 5, false));
  v.emplace_back("grid triangles", test::grid_mesh(6, 6, true, 3));
  v.emplace_back("sphere quads", test::sphere_mesh(12, 8, false));
  v.emplace_back("sphere triangles", test::sphere_mesh(9, 7, true));
  v.emplace_back("torus", test::torus_mesh(10, 7, true));
  v.emplace_back("torus quads", test::torus_mesh(6, 5, false));
  v.emplace_back("random triangulation", test::random_triangulation(200, 11));
  v.emplace_back("mixed polygons", test::mixed_polygon_mesh(7));
  v.emplace_back("tetrahedron", test::tetrahedron_mesh());
  v.emplace_back("cube", test::cube_mesh());
  IndexedMesh several = test::grid_mesh(3, 3, true);
  test::append_mesh(several, test::torus_mesh(5, 4, false));
  test::append_mesh(several, test::random_triangulation(30, 5));
  several.add_vertex({9, 9, 9});  // an isolated vertex
  v.emplace_back("several components", several);
  return v;
}

TEST(HalfEdge, RoundTripKeepsFacesInOrder) {
  for (auto& [name, m] : good_meshes()) {
    SCOPED_TRACE(name);
    HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m);
    ASSERT_NO_THROW(he.check());
    IndexedMesh back = he.to_indexed();
    EXPECT_EQ(back.positions, m.positions);
    EXPECT_EQ(back.face_offsets, m.face_offsets);
    EXPECT_EQ(back.face_vertices, m.face_vertices);
    EXPECT_EQ(canonical_faces(back), canonical_faces(m));
  }
}

TEST(HalfEdge, CountsMatchBruteForce) {
  for (auto& [name, m] : good_meshes()) {
    SCOPED_TRACE(name);
    HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m);
    uint32_t nb = 0;
    uint32_t loops = test::count_boundary_loops(m, &nb);
    EXPECT_EQ(he.n_vertices(), m.num_vertices());
    EXPECT_EQ(he.n_faces(), m.num_faces());
    EXPECT_EQ(he.n_edges(), test::count_edges(m));
    EXPECT_EQ(he.boundary_loops().size(), loops);
    uint32_t boundary_halfedges = 0;
    for (HalfedgeHandle h : he.halfedges()) boundary_halfedges += he.is_boundary(h);
    EXPECT_EQ(boundary_halfedges, nb);
    // every boundary loop has only boundary half-edges and the lengths add up
    uint32_t total = 0;
    for (HalfedgeHandle h0 : he.boundary_loops()) {
      HalfedgeHandle h = h0;
      do {
        EXPECT_TRUE(he.is_boundary(h));
        ++total;
        h = he.next(h);
      } while (h != h0);
    }
    EXPECT_EQ(total, nb);
  }
}

TEST(HalfEdge, CirculatorsMatchBruteForceAdjacency) {
  for (auto& [name, m] : good_meshes()) {
    SCOPED_TRACE(name);
    HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m);
    std::vector<std::set<uint32_t>> nbrs(m.num_vertices());
    std::vector<std::multiset<uint32_t>> vfaces(m.num_vertices());
    // ccw successor: around v, the neighbour after x (face f = (.., p, v, x, ..)) is p.
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> ccw_after;
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      auto s = m.face(FaceHandle(f));
      for (size_t i = 0; i < s.size(); ++i) {
        uint32_t p = s[(i + s.size() - 1) % s.size()], v = s[i], x = s[(i + 1) % s.size()];
        nbrs[v].insert(x);
        nbrs[v].insert(p);
        vfaces[v].insert(f);
        ccw_after[{v, x}] = p;
      }
    }
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      auto s = m.face(FaceHandle(f));
      for (size_t i = 0; i < s.size(); ++i)
        ++uses[{std::min(s[i], s[(i + 1) % s.size()]), std::max(s[i], s[(i + 1) % s.size()])}];
    }
    std::set<uint32_t> boundary_vertex;
    for (auto& [e, n] : uses)
      if (n == 1) {
        boundary_vertex.insert(e.first);
        boundary_vertex.insert(e.second);
      }
    for (uint32_t v = 0; v < m.num_vertices(); ++v) {
      std::set<uint32_t> got;
      std::vector<uint32_t> order;
      for (VertexHandle w : he.vertices(VertexHandle(v))) {
        got.insert(w.idx);
        order.push_back(w.idx);
      }
      EXPECT_EQ(got, nbrs[v]) << "vertex " << v;
      EXPECT_EQ(order.size(), nbrs[v].size()) << "vertex " << v;
      for (size_t i = 0; i + 1 < order.size(); ++i) {
        auto it = ccw_after.find({v, order[i]});
        if (it != ccw_after.end()) {
          EXPECT_EQ(it->second, order[i + 1]);
        }
      }
      std::multiset<uint32_t> gf;
      for (FaceHandle f : he.faces(VertexHandle(v))) gf.insert(f.idx);
      EXPECT_EQ(gf, vfaces[v]) << "vertex " << v;
      uint32_t n_out = 0;
      for (HalfedgeHandle h : he.outgoing_halfedges(VertexHandle(v))) {
        EXPECT_EQ(he.from_vertex(h).idx, v);
        ++n_out;
      }
      EXPECT_EQ(n_out, he.valence(VertexHandle(v)));
      // on a boundary edge (used once), or isolated
      EXPECT_EQ(he.is_boundary(VertexHandle(v)), nbrs[v].empty() || boundary_vertex.count(v))
          << "vertex " << v;
    }
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      std::vector<uint32_t> got;
      for (VertexHandle v : he.vertices(FaceHandle(f))) got.push_back(v.idx);
      auto s = m.face(FaceHandle(f));
      EXPECT_EQ(got, std::vector<uint32_t>(s.begin(), s.end()));
      for (HalfedgeHandle h : he.halfedges(FaceHandle(f))) EXPECT_EQ(he.face(h).idx, f);
    }
  }
}

TEST(HalfEdge, FindHalfedgeAndBoundaryFlags) {
  IndexedMesh m = test::grid_mesh(2, 1, false);  // vertices 0..5, quads (0,1,4,3), (1,2,5,4)
  HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m);
  HalfedgeHandle h = he.find_halfedge(VertexHandle(1), VertexHandle(4));
  ASSERT_TRUE(h.valid());
  EXPECT_FALSE(he.is_boundary(he.edge(h)));
  EXPECT_TRUE(he.is_boundary(he.edge(he.find_halfedge(VertexHandle(0), VertexHandle(1)))));
  EXPECT_FALSE(he.find_halfedge(VertexHandle(0), VertexHandle(2)).valid());
  for (VertexHandle v : he.vertices()) EXPECT_TRUE(he.is_boundary(v));
  EXPECT_EQ(he.boundary_loops().size(), 1u);
}

std::string error_of(const IndexedMesh& m) {
  try {
    HalfEdgeMesh::from_indexed(m);
  } catch (const Error& e) {
    return e.message();
  }
  return "";
}

TEST(HalfEdge, RefusesNonManifoldInputNamingIt) {
  EXPECT_EQ(error_of(test::bowtie_mesh()),
            "non-manifold vertex 2: its faces form more than one fan (a bowtie)");
  EXPECT_EQ(error_of(test::three_faces_on_edge_mesh()),
            "non-manifold edge (0, 1): used by 3 faces (0, 1, 2)");
  std::string moebius = error_of(test::moebius_mesh(8));
  EXPECT_EQ(moebius.rfind("inconsistent orientation at edge (0, 1): faces 0 and 7 both run 1 -> 0",
                          0),
            0u)
      << moebius;
  IndexedMesh flipped = test::grid_mesh(2, 2, true);
  std::swap(flipped.face_vertices[3 * 3 + 1], flipped.face_vertices[3 * 3 + 2]);
  EXPECT_NE(error_of(flipped).find("inconsistent orientation at edge"), std::string::npos);
  IndexedMesh degenerate = test::grid_mesh(1, 1, true);
  degenerate.add_face({0, 1, 0});
  EXPECT_EQ(error_of(degenerate), "face 2 uses vertex 0 twice");
  IndexedMesh two = test::grid_mesh(1, 1, true);
  two.add_face({0, 1});
  EXPECT_EQ(error_of(two), "face 2 has fewer than 3 vertices (2)");
  IndexedMesh bad_index = test::grid_mesh(1, 1, true);
  bad_index.face_vertices[0] = 99;
  EXPECT_THROW(HalfEdgeMesh::from_indexed(bad_index), Error);
  // two cones touching at their apex: closed fans, no boundary at the vertex
  IndexedMesh cones = test::tetrahedron_mesh();
  test::append_mesh(cones, test::tetrahedron_mesh());
  for (uint32_t& v : cones.face_vertices)
    if (v == 4 + 3) v = 3;
  remove_unreferenced_vertices(cones);
  EXPECT_EQ(error_of(cones),
            "non-manifold vertex 3: its faces form more than one fan (a bowtie)");
}

// Faces of the repaired mesh mapped back to input vertices by position.
std::vector<std::vector<uint32_t>> faces_by_position(const IndexedMesh& in,
                                                     const IndexedMesh& out) {
  std::map<std::tuple<float, float, float>, uint32_t> id;
  for (uint32_t v = 0; v < in.num_vertices(); ++v)
    id.emplace(std::make_tuple(in.positions[v].x, in.positions[v].y, in.positions[v].z), v);
  IndexedMesh mapped = out;
  for (uint32_t& v : mapped.face_vertices) {
    auto p = out.positions[v];
    v = id.at({p.x, p.y, p.z});
  }
  mapped.positions = in.positions;
  return canonical_faces(mapped);
}

TEST(HalfEdge, RepairSplitsAndDetachesExactlyAsDocumented) {
  HalfEdgeFromIndexedOptions repair{.repair = true};
  {
    IndexedMesh m = test::bowtie_mesh();
    HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m, repair);
    ASSERT_NO_THROW(he.check());
    EXPECT_EQ(he.n_vertices(), 6u);  // vertex 2 split in two
    IndexedMesh out = he.to_indexed();
    EXPECT_EQ(out.face(FaceHandle(0))[2], 2u);  // the first fan keeps vertex 2
    EXPECT_EQ(out.face(FaceHandle(1))[0], 5u);  // the second gets the new vertex 5
    EXPECT_EQ(out.positions[5], m.positions[2]);
    EXPECT_EQ(faces_by_position(m, out), canonical_faces(m));
    EXPECT_EQ(he.boundary_loops().size(), 2u);
  }
  {
    IndexedMesh m = test::three_faces_on_edge_mesh();
    HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m, repair);
    ASSERT_NO_THROW(he.check());
    IndexedMesh out = he.to_indexed();
    EXPECT_EQ(out.num_vertices(), 7u);  // face 2 gets copies of 0 and 1
    EXPECT_EQ(canonical_faces(out)[0], (std::vector<uint32_t>{0, 1, 2}));
    std::vector<uint32_t> f2(out.face(FaceHandle(2)).begin(), out.face(FaceHandle(2)).end());
    EXPECT_EQ(f2, (std::vector<uint32_t>{5, 6, 4}));
    EXPECT_EQ(faces_by_position(m, out), canonical_faces(m));
  }
  {
    IndexedMesh m = test::moebius_mesh(8);
    HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m, repair);
    ASSERT_NO_THROW(he.check());
    EXPECT_EQ(he.n_faces(), 8u);
    EXPECT_EQ(he.n_vertices(), 18u);  // the last quad is cut off along (0, 1)
    EXPECT_EQ(faces_by_position(m, he.to_indexed()), canonical_faces(m));
  }
  {
    IndexedMesh m = test::grid_mesh(2, 2, false);
    m.add_face({0, 1, 0});
    m.add_face({3, 4});
    HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m, repair);
    ASSERT_NO_THROW(he.check());
    EXPECT_EQ(he.n_faces(), 4u);  // degenerate faces dropped
  }
  // Random soups of triangles on few vertices: repair always yields a valid structure
  // whose faces are the input's non-degenerate faces.
  Pcg32 rng(77);
  for (int trial = 0; trial < 300; ++trial) {
    IndexedMesh m;
    uint32_t nv = 4 + rng.next_u32() % 8;
    for (uint32_t v = 0; v < nv; ++v) m.add_vertex({float(v), float(v * v % 7), float(trial)});
    uint32_t nf = 1 + rng.next_u32() % 20;
    IndexedMesh kept = m;
    for (uint32_t f = 0; f < nf; ++f) {
      uint32_t a = rng.next_u32() % nv, b = rng.next_u32() % nv, c = rng.next_u32() % nv;
      m.add_face({a, b, c});
      if (a != b && b != c && a != c) kept.add_face({a, b, c});
    }
    HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m, repair);
    ASSERT_NO_THROW(he.check()) << "trial " << trial;
    EXPECT_EQ(faces_by_position(m, he.to_indexed()), canonical_faces(kept)) << trial;
  }
}

TEST(HalfEdge, AttributesBecomeProperties) {
  IndexedMesh m = test::grid_mesh(3, 2, false);
  m.normals.binding = Binding::PerVertex;
  for (uint32_t v = 0; v < m.num_vertices(); ++v) m.normals.values.push_back({0, 0, float(v)});
  m.uvs.binding = Binding::PerCorner;
  for (uint32_t c = 0; c < m.num_corners(); ++c) {
    m.uvs.values.push_back({float(c % 5), 0.5f});
    m.uvs.indices.push_back(c);
  }
  m.materials.push_back(Material{.name = "red"});
  m.face_materials.assign(m.num_faces(), 0);
  m.face_materials[1] = -1;
  HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m);
  auto uv = he.get_halfedge_property<glm::vec2>(kHalfedgeUvProperty);
  ASSERT_TRUE(uv);
  EXPECT_FALSE(he.get_halfedge_property<glm::vec3>(kHalfedgeUvProperty));  // wrong type
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    uint32_t c = m.first_corner(FaceHandle(f));
    for (HalfedgeHandle h : he.halfedges(FaceHandle(f))) {
      EXPECT_EQ(he.to_vertex(h).idx, m.face_vertices[c]);
      EXPECT_EQ(uv[h], m.uvs.values[c]);
      ++c;
    }
  }
  IndexedMesh back = he.to_indexed();
  ASSERT_EQ(back.uvs.binding, Binding::PerCorner);
  EXPECT_EQ(back.uvs.values.size(), 5u);  // deduplicated
  for (uint32_t c = 0; c < m.num_corners(); ++c)
    EXPECT_EQ(back.uvs.at(c, back.face_vertices[c]), m.uvs.at(c, m.face_vertices[c]));
  EXPECT_EQ(back.normals.binding, Binding::PerVertex);
  EXPECT_EQ(back.normals.values, m.normals.values);
  EXPECT_EQ(back.face_materials, m.face_materials);
  EXPECT_EQ(back.materials.size(), 1u);
  // user properties, copies and removal
  auto w = he.add_vertex_property<float>("v:weight", 2.5f);
  EXPECT_EQ(w[VertexHandle(3)], 2.5f);
  HalfEdgeMesh copy = he;
  copy.position(VertexHandle(0)) = {7, 7, 7};
  EXPECT_EQ(he.position(VertexHandle(0)), m.positions[0]);
  EXPECT_TRUE(copy.get_vertex_property<float>("v:weight"));
  he.remove_property(w);
  EXPECT_FALSE(he.get_vertex_property<float>("v:weight"));
  EXPECT_FALSE(w);
}

// ---- Euler operators ------------------------------------------------------------------------
struct Counts {
  int64_t v, e, f;
  int64_t chi() const { return v - e + f; }
};
Counts counts(const HalfEdgeMesh& he) { return {he.n_vertices(), he.n_edges(), he.n_faces()}; }

// Dey et al.'s link condition computed from the face list alone (vertex triples), with the
// boundary coned to a dummy vertex ω.
bool brute_force_link_condition(const HalfEdgeMesh& he, HalfedgeHandle h) {
  constexpr uint32_t kOmega = 0xfffffff0u;
  uint32_t v0 = he.from_vertex(h).idx, v1 = he.to_vertex(h).idx;
  std::vector<std::array<uint32_t, 3>> tris;
  for (FaceHandle f : he.faces()) {
    std::array<uint32_t, 3> t{};
    int k = 0;
    for (VertexHandle v : he.vertices(f)) t[k++] = v.idx;
    tris.push_back(t);
  }
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (auto& t : tris)
    for (int i = 0; i < 3; ++i)
      ++uses[{std::min(t[i], t[(i + 1) % 3]), std::max(t[i], t[(i + 1) % 3])}];
  using Link = std::pair<std::set<uint32_t>, std::set<std::pair<uint32_t, uint32_t>>>;
  auto ordered = [](uint32_t a, uint32_t b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  auto vertex_link = [&](uint32_t v) {
    Link l;
    for (auto& t : tris)
      for (int i = 0; i < 3; ++i)
        if (t[i] == v) {
          uint32_t x = t[(i + 1) % 3], y = t[(i + 2) % 3];
          l.first.insert(x);
          l.first.insert(y);
          l.second.insert(ordered(x, y));
        }
    for (auto& [e, n] : uses)
      if (n == 1 && (e.first == v || e.second == v)) {
        uint32_t x = e.first == v ? e.second : e.first;
        l.first.insert(kOmega);
        l.second.insert(ordered(x, kOmega));
      }
    return l;
  };
  Link l0 = vertex_link(v0), l1 = vertex_link(v1), le;
  for (auto& t : tris) {
    std::set<uint32_t> s(t.begin(), t.end());
    if (s.count(v0) && s.count(v1))
      for (uint32_t x : t)
        if (x != v0 && x != v1) le.first.insert(x);
  }
  if (uses[ordered(v0, v1)] == 1) le.first.insert(kOmega);
  Link inter;
  std::set_intersection(l0.first.begin(), l0.first.end(), l1.first.begin(), l1.first.end(),
                        std::inserter(inter.first, inter.first.end()));
  std::set_intersection(l0.second.begin(), l0.second.end(), l1.second.begin(),
                        l1.second.end(), std::inserter(inter.second, inter.second.end()));
  return inter == le;
}

void random_operations(IndexedMesh m, uint64_t seed, int ops, int* collapses_refused) {
  HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m);
  auto id = he.add_vertex_property<uint32_t>("v:id");
  for (VertexHandle v : he.vertices()) id[v] = v.idx;
  Pcg32 rng(seed);
  size_t loops = he.boundary_loops().size();
  for (int op = 0; op < ops; ++op) {
    SCOPED_TRACE(testing::Message() << "seed " << seed << " op " << op);
    std::vector<EdgeHandle> live;
    for (EdgeHandle e : he.edges()) live.push_back(e);
    ASSERT_FALSE(live.empty());
    EdgeHandle e = live[rng.next_u32() % live.size()];
    Counts before = counts(he);
    bool boundary = he.is_boundary(e);
    uint32_t kind = rng.next_u32() % 3;
    if (he.n_faces() < 12) kind = 0;  // keep the mesh from vanishing
    if (he.n_faces() > 3 * m.num_faces()) kind = 2;
    Counts expect = before;
    if (kind == 0) {
      glm::vec3 p = 0.5f * (he.position(he.from_vertex(he.halfedge(e, 0))) +
                            he.position(he.to_vertex(he.halfedge(e, 0))));
      VertexHandle v = he.split_edge(e, p);
      id[v] = 0xffffffffu;
      expect = boundary ? Counts{before.v + 1, before.e + 2, before.f + 1}
                        : Counts{before.v + 1, before.e + 3, before.f + 2};
    } else if (kind == 1) {
      if (!he.is_flip_ok(e)) continue;
      he.flip_edge(e);
    } else {
      HalfedgeHandle h = he.halfedge(e, int(rng.next_u32() & 1));
      bool ok = he.is_collapse_ok(h);
      ASSERT_EQ(ok, brute_force_link_condition(he, h));
      if (!ok) {
        ++*collapses_refused;
        continue;
      }
      he.collapse(h);
      expect = boundary ? Counts{before.v - 1, before.e - 2, before.f - 1}
                        : Counts{before.v - 1, before.e - 3, before.f - 2};
    }
    ASSERT_NO_THROW(he.check());
    Counts after = counts(he);
    EXPECT_EQ(after.v, expect.v);
    EXPECT_EQ(after.e, expect.e);
    EXPECT_EQ(after.f, expect.f);
    EXPECT_EQ(after.chi(), before.chi());
    EXPECT_EQ(he.boundary_loops().size(), loops);
    EXPECT_TRUE(he.is_triangle_mesh());
    if (op % 50 == 49) {
      std::vector<std::pair<uint32_t, glm::vec3>> pos;
      for (VertexHandle v : he.vertices()) pos.emplace_back(id[v], he.position(v));
      he.garbage_collection();
      ASSERT_FALSE(he.has_garbage());
      ASSERT_NO_THROW(he.check());
      ASSERT_EQ(he.vertices_size(), pos.size());
      for (uint32_t v = 0; v < pos.size(); ++v) {
        EXPECT_EQ(id[VertexHandle(v)], pos[v].first);
        EXPECT_EQ(he.position(VertexHandle(v)), pos[v].second);
      }
      // and the structure rebuilt from its own faces is the same surface
      IndexedMesh im = he.to_indexed();
      HalfEdgeMesh again = HalfEdgeMesh::from_indexed(im);
      ASSERT_NO_THROW(again.check());
      EXPECT_EQ(again.n_edges(), he.n_edges());
      EXPECT_EQ(canonical_faces(again.to_indexed()), canonical_faces(im));
    }
  }
}

TEST(HalfEdge, RandomSplitFlipCollapseKeepInvariants) {
  int refused = 0;
  random_operations(test::sphere_mesh(8, 6, true), 1, 700, &refused);
  random_operations(test::torus_mesh(8, 6, true), 2, 700, &refused);
  random_operations(test::random_triangulation(60, 3), 3, 700, &refused);
  random_operations(test::grid_mesh(5, 4, true, 9), 4, 700, &refused);
  random_operations(test::tetrahedron_mesh(), 5, 300, &refused);
  EXPECT_GT(refused, 20);  // the link condition was exercised both ways
}

TEST(HalfEdge, LinkConditionCases) {
  HalfEdgeMesh tet = HalfEdgeMesh::from_indexed(test::tetrahedron_mesh());
  for (HalfedgeHandle h : tet.halfedges()) EXPECT_FALSE(tet.is_collapse_ok(h));
  IndexedMesh tri;
  tri.add_vertex({0, 0, 0});
  tri.add_vertex({1, 0, 0});
  tri.add_vertex({0, 1, 0});
  tri.add_face({0, 1, 2});
  HalfEdgeMesh one = HalfEdgeMesh::from_indexed(tri);
  for (HalfedgeHandle h : one.halfedges()) EXPECT_FALSE(one.is_collapse_ok(h));
  // an interior edge joining two boundary vertices: the strip of two triangles
  HalfEdgeMesh quad = HalfEdgeMesh::from_indexed(test::grid_mesh(1, 1, true));
  HalfedgeHandle diag = quad.find_halfedge(VertexHandle(0), VertexHandle(3));
  ASSERT_TRUE(diag.valid());
  EXPECT_FALSE(quad.is_collapse_ok(diag));
  HalfedgeHandle side = quad.find_halfedge(VertexHandle(0), VertexHandle(1));
  EXPECT_TRUE(quad.is_collapse_ok(side));
  quad.collapse(side);
  EXPECT_NO_THROW(quad.check());
  EXPECT_EQ(quad.n_faces(), 1u);
}

TEST(HalfEdge, SplitOnPolygonsJustInsertsTheVertex) {
  HalfEdgeMesh he = HalfEdgeMesh::from_indexed(test::cube_mesh());
  Counts before = counts(he);
  he.split_edge(EdgeHandle(0), {0.5f, 0.5f, 0.5f});
  EXPECT_NO_THROW(he.check());
  Counts after = counts(he);
  EXPECT_EQ(after.v, before.v + 1);
  EXPECT_EQ(after.e, before.e + 1);
  EXPECT_EQ(after.f, before.f);
  uint32_t pentagons = 0;
  for (FaceHandle f : he.faces()) pentagons += he.valence(f) == 5;
  EXPECT_EQ(pentagons, 2u);
}

TEST(HalfEdge, LargeGridBuildsValid) {
  IndexedMesh m = test::grid_mesh(300, 200, true, 5);
  HalfEdgeMesh he = HalfEdgeMesh::from_indexed(m);
  ASSERT_NO_THROW(he.check());
  EXPECT_EQ(he.boundary_loops().size(), 1u);
  EXPECT_EQ(int64_t(he.n_vertices()) - he.n_edges() + he.n_faces(), 1);
  EXPECT_EQ(he.to_indexed().face_vertices, m.face_vertices);
}

}  // namespace
}  // namespace cgpipe::mesh
