// Strips and fans decode to exactly the input's oriented triangles (as a multiset, each
// triangle rotated to start at its smallest index), for every output form and option, on
// regular, random, closed, non-manifold and degenerate inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/strips.hpp"
#include "test_meshes_structures.hpp"

namespace cgpipe::mesh {
namespace {

std::vector<std::array<uint32_t, 3>> oriented_set(std::span<const uint32_t> t) {
  std::vector<std::array<uint32_t, 3>> out;
  for (size_t i = 0; i + 2 < t.size(); i += 3) {
    std::array<uint32_t, 3> x{t[i], t[i + 1], t[i + 2]};
    if (x[0] == x[1] || x[1] == x[2] || x[0] == x[2]) continue;
    std::rotate(x.begin(), std::min_element(x.begin(), x.end()), x.end());
    out.push_back(x);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<uint32_t> triangle_list(const IndexedMesh& m) {
  IndexedMesh t = triangulate(m);
  return t.face_vertices;
}

std::vector<std::pair<std::string, std::vector<uint32_t>>> inputs() {
  std::vector<std::pair<std::string, std::vector<uint32_t>>> v;
  v.emplace_back("grid", triangle_list(test::grid_mesh(20, 15, true)));
  v.emplace_back("random grid", triangle_list(test::grid_mesh(12, 9, true, 4)));
  v.emplace_back("sphere", triangle_list(test::sphere_mesh(16, 9, true)));
  v.emplace_back("torus", triangle_list(test::torus_mesh(12, 8, true)));
  v.emplace_back("random triangulation", triangle_list(test::random_triangulation(300, 6)));
  v.emplace_back("mixed", triangle_list(test::mixed_polygon_mesh(9)));
  v.emplace_back("tetrahedron", triangle_list(test::tetrahedron_mesh()));
  v.emplace_back("non-manifold", triangle_list(test::three_faces_on_edge_mesh()));
  v.emplace_back("single", std::vector<uint32_t>{0, 1, 2});
  v.emplace_back("empty", std::vector<uint32_t>{});
  Pcg32 rng(5);
  for (int k = 0; k < 40; ++k) {  // random soups with duplicates and degenerates
    std::vector<uint32_t> t;
    uint32_t nv = 3 + rng.next_u32() % 10, nt = 1 + rng.next_u32() % 40;
    for (uint32_t i = 0; i < 3 * nt; ++i) t.push_back(rng.next_u32() % nv);
    v.emplace_back("soup " + std::to_string(k), t);
  }
  return v;
}

TEST(Strips, DecodeToExactlyTheInputTriangles) {
  for (auto& [name, t] : inputs()) {
    SCOPED_TRACE(name);
    auto expect = oriented_set(t);
    for (bool swaps : {true, false})
      for (bool look : {true, false}) {
        IndexSequences s = stripify(t, {.swaps = swaps, .lookahead = look});
        uint32_t tris = 0;
        for (uint32_t i = 0; i < s.size(); ++i) {
          EXPECT_GE(s[i].size(), 3u);
          tris += uint32_t(decode_strips(s[i]).size() / 3);
        }
        EXPECT_EQ(tris, expect.size());
        EXPECT_EQ(oriented_set(decode_strips(with_restarts(s))), expect);
        EXPECT_EQ(oriented_set(decode_strips(join_strips(s))), expect);
        EXPECT_EQ(oriented_set(decode_strips(with_restarts(s, 7777), 7777)), expect);
        if (!swaps) {  // without swaps a strip of n indices holds n - 2 triangles
          for (uint32_t i = 0; i < s.size(); ++i)
            EXPECT_EQ(decode_strips(s[i]).size() / 3, s[i].size() - 2);
        }
      }
    IndexSequences f = fan_cover(t);
    EXPECT_EQ(oriented_set(decode_fans(with_restarts(f))), expect);
  }
}

TEST(Strips, PolygonFansAreTheFanTriangulation) {
  IndexedMesh m = test::mixed_polygon_mesh(7);
  IndexSequences f = polygon_fans(m);
  EXPECT_EQ(f.size(), m.num_faces());
  EXPECT_EQ(oriented_set(decode_fans(with_restarts(f))),
            oriented_set(triangulate(m).face_vertices));
}

TEST(Strips, HandWorkedStripAndSwap) {
  // a strip of four triangles (0 1 2), (2 1 3), (2 3 4), (4 3 5)
  std::vector<uint32_t> s{0, 1, 2, 3, 4, 5};
  EXPECT_EQ(decode_strips(s), (std::vector<uint32_t>{0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5}));
  // a swap (repeated vertex) keeps the winding of the following triangles
  std::vector<uint32_t> w{0, 1, 0, 2, 3};
  EXPECT_EQ(decode_strips(w), (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  std::vector<uint32_t> fan{0, 1, 2, 3};
  EXPECT_EQ(decode_fans(fan), (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(decode_strips(std::vector<uint32_t>{0, 1, 2, kRestartIndex, 3, 4, 5}),
            (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
}

double restart_ipt(std::span<const uint32_t> t, const StripifyOptions& opt = {}) {
  IndexSequences s = stripify(t, opt);
  return indices_per_triangle(with_restarts(s).size(), oriented_set(t).size());
}

TEST(Strips, QualityOnRegularGridsAndTheBunny) {
  // Measured, with margins: long snake strips on grids, near one index per triangle.
  for (uint32_t n : {10u, 50u, 200u}) {
    auto t = triangle_list(test::grid_mesh(n, n, true));
    double ipt = restart_ipt(t);
    std::printf("grid %ux%u: %.3f indices/triangle (no swaps %.3f, no lookahead %.3f)\n", n, n,
                ipt, restart_ipt(t, {.swaps = false}), restart_ipt(t, {.lookahead = false}));
    EXPECT_LT(ipt, n >= 50 ? 1.1 : 1.3);
  }
  IndexedMesh bunny = read_mesh(std::string(CGPIPE_DATA_DIR) + "/bunny.obj");
  auto t = triangle_list(bunny);
  double ipt = restart_ipt(t);
  IndexSequences f = fan_cover(t);
  std::printf("bunny (%zu triangles): strips %.3f indices/triangle (no swaps %.3f), fans %.3f\n",
              t.size() / 3, ipt, restart_ipt(t, {.swaps = false}), indices_per_triangle(with_restarts(f).size(), t.size() / 3));
  EXPECT_LT(ipt, 1.9);
  EXPECT_LT(ipt, indices_per_triangle(with_restarts(f).size(), t.size() / 3));
}

}  // namespace
}  // namespace cgpipe::mesh
