// The tag-based link test of QEM collapse (src/simplify_link.hpp) against the general
// HalfEdgeMesh::is_collapse_ok (nested one-ring walks) on every half-edge of small closed,
// open and degenerate-prone meshes, after every one of a seeded random sequence of collapses
// (so tetrahedra, boundary fans and valence-3 vertices appear on the way); and that such
// collapses leave every neighbour's kind as it was on meshes without seams.
#include <gtest/gtest.h>

#include "../src/simplify_link.hpp"
#include "../src/simplify_support.hpp"
#include "cgpipe/core/rng.hpp"
#include "test_simplify_shapes.hpp"

namespace cgpipe::geometry::detail {
namespace {

using mesh::HalfEdgeMesh;
using mesh::HalfedgeHandle;

void check_sequence(const mesh::IndexedMesh& input, uint64_t seed) {
  HalfEdgeMesh m = HalfEdgeMesh::from_indexed(input);
  LinkTest link(m.vertices_size());
  Pcg32 rng(seed);
  int collapses = 0, compared = 0;
  for (;;) {
    std::vector<HalfedgeHandle> ok;
    for (HalfedgeHandle h : m.halfedges()) {
      bool expect = m.is_collapse_ok(h);
      ASSERT_EQ(link.ok(m, h), expect) << "half-edge " << h.idx << " after " << collapses;
      ++compared;
      if (expect) ok.push_back(h);
    }
    if (ok.empty()) break;
    m.collapse(ok[rng.next_u32() % ok.size()]);
    ++collapses;
  }
  EXPECT_GT(collapses, 0);
  EXPECT_GT(compared, 0);
}

TEST(SimplifyLink, AgreesWithTheGeneralTestThroughRandomCollapses) {
  check_sequence(test::icosphere(1), 1);
  check_sequence(test::icosphere(2), 2);
  check_sequence(test::torus(8, 6), 3);
  check_sequence(test::grid(5), 4);
  check_sequence(test::grid(3, [](float x, float y) { return x * y; }), 5);
  mesh::IndexedMesh fan;  // an open fan around a vertex, and a lone triangle beside it
  fan.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 0, 0}, {5, 5, 0},
                   {6, 5, 0}, {5, 6, 0}};
  fan.add_face({0, 1, 2});
  fan.add_face({0, 2, 3});
  fan.add_face({0, 3, 4});
  fan.add_face({5, 6, 7});
  check_sequence(fan, 6);
}

// QEM re-classifies only the kept vertex after a collapse when the mesh has no attribute
// seams (DecimationMesh::kinds_follow_rings): a neighbour's kind (interior, boundary, locked)
// would come out the same. Checked against classifying every vertex anew after every one of a
// seeded random sequence of allowed collapses, on closed and open meshes and a lone fan.
void check_kinds_stay(const mesh::IndexedMesh& input, bool keep_boundary, uint64_t seed) {
  DecimationMesh dm(input, {.ratio = 0.5, .keep_boundary = keep_boundary});
  ASSERT_FALSE(dm.kinds_follow_rings());
  HalfEdgeMesh& m = dm.mesh;
  Pcg32 rng(seed);
  int collapses = 0;
  for (;;) {
    std::vector<HalfedgeHandle> ok;
    for (HalfedgeHandle h : m.halfedges())
      if (m.is_collapse_ok(h)) ok.push_back(h);
    if (ok.empty()) break;
    HalfedgeHandle h = ok[rng.next_u32() % ok.size()];
    mesh::VertexHandle v1 = m.to_vertex(h);
    m.collapse(h);
    dm.classify(v1);  // what the collapse loop does
    ++collapses;
    std::vector<VertexKind> kept(dm.kind.begin(), dm.kind.end());
    for (mesh::VertexHandle v : m.vertices()) {
      dm.classify(v);
      ASSERT_EQ(int(dm.kind[v.idx]), int(kept[v.idx])) << "vertex " << v.idx << " after " << collapses;
    }
  }
  EXPECT_GT(collapses, 0);
}

TEST(SimplifyLink, NeighbourKindsDoNotChangeWithoutSeams) {
  check_kinds_stay(test::icosphere(2), false, 7);
  check_kinds_stay(test::grid(6), false, 8);
  check_kinds_stay(test::grid(6), true, 9);
  check_kinds_stay(test::torus(8, 6), false, 10);
  mesh::IndexedMesh fan;  // an open fan around a vertex
  fan.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 0, 0}};
  fan.add_face({0, 1, 2});
  fan.add_face({0, 2, 3});
  fan.add_face({0, 3, 4});
  check_kinds_stay(fan, false, 11);
}

}  // namespace
}  // namespace cgpipe::geometry::detail
