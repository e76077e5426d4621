// WingedEdgeMesh: round trips, the eight edge-table fields against a brute-force reading of
// the face list, and wing-only traversals against face-list adjacency.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/winged_edge.hpp"
#include "test_meshes_structures.hpp"

namespace cgpipe::mesh {
namespace {

std::vector<IndexedMesh> meshes() {
  IndexedMesh several = test::grid_mesh(3, 2, false);
  test::append_mesh(several, test::sphere_mesh(6, 4, false));
  return {test::grid_mesh(4, 3, false),     test::grid_mesh(4, 4, true, 7),
          test::sphere_mesh(8, 5, false),   test::torus_mesh(7, 5, true),
          test::random_triangulation(80, 2), test::mixed_polygon_mesh(6),
          test::cube_mesh(),                several};
}

TEST(WingedEdge, RoundTripAndCheck) {
  for (const IndexedMesh& m : meshes()) {
    WingedEdgeMesh w = WingedEdgeMesh::from_indexed(m);
    ASSERT_NO_THROW(w.check());
    IndexedMesh back = w.to_indexed();
    EXPECT_EQ(back.face_vertices, m.face_vertices);
    EXPECT_EQ(back.face_offsets, m.face_offsets);
    EXPECT_EQ(test::canonical_faces(back), test::canonical_faces(m));
    EXPECT_EQ(w.num_edges(), test::count_edges(m));
  }
}

TEST(WingedEdge, WingsMatchBruteForce) {
  for (const IndexedMesh& m : meshes()) {
    WingedEdgeMesh w = WingedEdgeMesh::from_indexed(m);
    // directed edge -> (face, previous vertex, next vertex) from the face list
    struct Side {
      uint32_t face, before, after;
    };
    std::map<std::pair<uint32_t, uint32_t>, Side> side;
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      auto s = m.face(FaceHandle(f));
      size_t n = s.size();
      for (size_t i = 0; i < n; ++i)
        side[{s[i], s[(i + 1) % n]}] = {f, s[(i + n - 1) % n], s[(i + 2) % n]};
    }
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> edge_of;
    for (uint32_t e = 0; e < w.num_edges(); ++e) {
      auto& x = w.edges[e];
      edge_of[{std::min(x.vertex_start, x.vertex_end), std::max(x.vertex_start, x.vertex_end)}] = e;
    }
    auto E = [&](uint32_t a, uint32_t b) { return edge_of.at({std::min(a, b), std::max(a, b)}); };
    for (uint32_t e = 0; e < w.num_edges(); ++e) {
      auto& x = w.edges[e];
      uint32_t s = x.vertex_start, t = x.vertex_end;
      auto l = side.find({s, t}), r = side.find({t, s});
      ASSERT_TRUE(l != side.end() || r != side.end());
      if (l != side.end()) {
        EXPECT_EQ(x.face_left, l->second.face);
        EXPECT_EQ(x.left_succ, E(t, l->second.after));
        EXPECT_EQ(x.left_pred, E(l->second.before, s));
      } else {
        EXPECT_EQ(x.face_left, kInvalidIndex);
      }
      if (r != side.end()) {
        EXPECT_EQ(x.face_right, r->second.face);
        EXPECT_EQ(x.right_succ, E(s, r->second.after));
        EXPECT_EQ(x.right_pred, E(r->second.before, t));
      } else {
        EXPECT_EQ(x.face_right, kInvalidIndex);
      }
    }
    // traversals with the wings vs adjacency from the face list
    std::vector<std::set<uint32_t>> v_edges(m.num_vertices()), v_faces(m.num_vertices());
    for (auto& [de, sd] : side) {
      v_edges[de.first].insert(E(de.first, de.second));
      v_edges[de.second].insert(E(de.first, de.second));
      v_faces[de.first].insert(sd.face);
    }
    for (uint32_t v = 0; v < m.num_vertices(); ++v) {
      auto ve = w.vertex_edges(v);
      EXPECT_EQ(std::set<uint32_t>(ve.begin(), ve.end()), v_edges[v]);
      EXPECT_EQ(ve.size(), v_edges[v].size());
      auto vf = w.vertex_faces(v);
      EXPECT_EQ(std::set<uint32_t>(vf.begin(), vf.end()), v_faces[v]);
      // counter-clockwise: after the face left of edge (v, x), the next face is the one of
      // (v, p) where p precedes v in that face
      for (size_t i = 0; i + 1 < ve.size(); ++i) {
        auto& x = w.edges[ve[i]];
        uint32_t other = x.vertex_start == v ? x.vertex_end : x.vertex_start;
        auto it = side.find({v, other});
        if (it == side.end()) continue;
        EXPECT_EQ(ve[i + 1], E(v, it->second.before));
      }
    }
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      auto fe = w.face_edges(f);
      auto s = m.face(FaceHandle(f));
      ASSERT_EQ(fe.size(), s.size());
      for (size_t i = 0; i < s.size(); ++i)
        EXPECT_EQ(fe[i], E(s[(i + s.size() - 1) % s.size()], s[i]));
    }
  }
}

TEST(WingedEdge, RefusesAndRepairsLikeHalfEdge) {
  EXPECT_THROW(WingedEdgeMesh::from_indexed(test::bowtie_mesh()), Error);
  EXPECT_THROW(WingedEdgeMesh::from_indexed(test::moebius_mesh(6)), Error);
  WingedEdgeMesh w = WingedEdgeMesh::from_indexed(test::three_faces_on_edge_mesh(), {.repair = true});
  EXPECT_NO_THROW(w.check());
  EXPECT_EQ(w.num_faces(), 3u);
}

TEST(WingedEdge, CheckCatchesBrokenWings) {
  WingedEdgeMesh w = WingedEdgeMesh::from_indexed(test::cube_mesh());
  ASSERT_NO_THROW(w.check());
  for (int field = 0; field < 4; ++field) {
    WingedEdgeMesh bad = w;
    uint32_t* f[] = {&bad.edges[3].left_pred, &bad.edges[3].left_succ, &bad.edges[3].right_pred,
                     &bad.edges[3].right_succ};
    *f[field] = (*f[field] + 1) % bad.num_edges();
    EXPECT_THROW(bad.check(), Error) << field;
  }
  WingedEdgeMesh bad = w;
  std::swap(bad.edges[0].face_left, bad.edges[0].face_right);
  EXPECT_THROW(bad.check(), Error);
}

}  // namespace
}  // namespace cgpipe::mesh
