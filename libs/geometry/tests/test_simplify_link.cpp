// The tag-based link test of QEM collapse (src/simplify_link.hpp) against the general
// HalfEdgeMesh::is_collapse_ok (nested one-ring walks) on every half-edge of small closed,
// open and degenerate-prone meshes, after every one of a seeded random sequence of collapses
// (so tetrahedra, boundary fans and valence-3 vertices appear on the way).
#include <gtest/gtest.h>

#include "../src/simplify_link.hpp"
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

}  // namespace
}  // namespace cgpipe::geometry::detail
