// TriangleNeighborMesh: round trips against the triangulated input, neighbours against
// brute-force edge matching, and one-rings walked through neighbours against face lists.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/triangle_neighbor.hpp"
#include "test_meshes_structures.hpp"

namespace cgpipe::mesh {
namespace {

std::vector<IndexedMesh> meshes() {
  IndexedMesh several = test::grid_mesh(3, 3, true);
  test::append_mesh(several, test::torus_mesh(6, 4, true));
  several.add_vertex({5, 5, 5});
  return {test::grid_mesh(5, 4, true, 3),    test::sphere_mesh(9, 6, true),
          test::torus_mesh(8, 6, true),      test::random_triangulation(150, 8),
          test::mixed_polygon_mesh(8),       test::sphere_mesh(7, 4, false),
          test::tetrahedron_mesh(),          several};
}

TEST(TriangleNeighbor, RoundTripIsTheTriangulation) {
  for (const IndexedMesh& m : meshes()) {
    TriangleNeighborMesh t = TriangleNeighborMesh::from_indexed(m);
    ASSERT_NO_THROW(t.check());
    IndexedMesh expect = triangulate(m);
    EXPECT_EQ(test::canonical_faces(t.to_indexed()), test::canonical_faces(expect));
    EXPECT_EQ(t.to_indexed().face_vertices, expect.face_vertices);
  }
}

TEST(TriangleNeighbor, NeighboursAndOneRingsMatchBruteForce) {
  for (const IndexedMesh& m : meshes()) {
    TriangleNeighborMesh t = TriangleNeighborMesh::from_indexed(m);
    IndexedMesh tri = t.to_indexed();
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> directed;  // edge -> triangle
    for (uint32_t f = 0; f < tri.num_faces(); ++f) {
      auto s = tri.face(FaceHandle(f));
      for (int i = 0; i < 3; ++i) directed[{s[i], s[(i + 1) % 3]}] = f;
    }
    for (uint32_t f = 0; f < t.num_triangles(); ++f) {
      auto& tr = t.triangles[f];
      for (int i = 0; i < 3; ++i) {
        uint32_t a = tr.vertex[(i + 1) % 3], b = tr.vertex[(i + 2) % 3];
        auto it = directed.find({b, a});
        EXPECT_EQ(tr.neighbor[i], it == directed.end() ? kInvalidIndex : it->second);
      }
    }
    std::vector<std::set<uint32_t>> ring(tri.num_vertices()), around(tri.num_vertices());
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> ccw_after;  // (v, x) -> next ccw
    for (uint32_t f = 0; f < tri.num_faces(); ++f) {
      auto s = tri.face(FaceHandle(f));
      for (int i = 0; i < 3; ++i) {
        ring[s[i]].insert(s[(i + 1) % 3]);
        ring[s[i]].insert(s[(i + 2) % 3]);
        around[s[i]].insert(f);
        ccw_after[{s[i], s[(i + 1) % 3]}] = s[(i + 2) % 3];
      }
    }
    for (uint32_t v = 0; v < tri.num_vertices(); ++v) {
      auto r = t.vertex_one_ring(v);
      EXPECT_EQ(std::set<uint32_t>(r.begin(), r.end()), ring[v]);
      EXPECT_EQ(r.size(), ring[v].size());
      for (size_t i = 0; i + 1 < r.size(); ++i) EXPECT_EQ(ccw_after.at({v, r[i]}), r[i + 1]);
      auto a = t.vertex_triangles(v);
      EXPECT_EQ(std::set<uint32_t>(a.begin(), a.end()), around[v]);
    }
  }
}

TEST(TriangleNeighbor, RefusesNonManifoldAndCheckCatchesCorruption) {
  EXPECT_THROW(TriangleNeighborMesh::from_indexed(test::bowtie_mesh()), Error);
  EXPECT_THROW(TriangleNeighborMesh::from_indexed(test::three_faces_on_edge_mesh()), Error);
  TriangleNeighborMesh r =
      TriangleNeighborMesh::from_indexed(test::bowtie_mesh(), {.repair = true});
  EXPECT_NO_THROW(r.check());
  EXPECT_EQ(r.num_vertices(), 6u);
  TriangleNeighborMesh t = TriangleNeighborMesh::from_indexed(test::sphere_mesh(6, 4, true));
  TriangleNeighborMesh bad = t;
  bad.triangles[2].neighbor[1] = bad.triangles[2].neighbor[0];
  EXPECT_THROW(bad.check(), Error);
  bad = t;
  bad.vertex_triangle[3] = (bad.vertex_triangle[3] + 7) % bad.num_triangles();
  if (bad.local_index(bad.vertex_triangle[3], 3) == 3) {
    EXPECT_THROW(bad.check(), Error);
  }
  bad = t;
  std::swap(bad.triangles[0].vertex[0], bad.triangles[0].vertex[1]);
  EXPECT_THROW(bad.check(), Error);
}

}  // namespace
}  // namespace cgpipe::mesh
