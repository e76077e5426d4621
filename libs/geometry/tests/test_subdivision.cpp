// Subdivision: topology counts, B-spline reproduction (tensor-product curve subdivision and
// the basis functions, computed here independently), boundary curves, interpolation,
// manifoldness and genus, symmetry, UVs and error reporting.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/geometry/subdivision.hpp"
#include "test_subdivision_support.hpp"

namespace {

using cgpipe::geometry::SubdivideOptions;
using cgpipe::geometry::SubdivisionScheme;
using cgpipe::geometry::subdivide;
using cgpipe::mesh::IndexedMesh;
using namespace subdiv_test;

const SubdivisionScheme kAll[] = {SubdivisionScheme::Loop, SubdivisionScheme::CatmullClark,
                                  SubdivisionScheme::Butterfly};

IndexedMesh sub(const IndexedMesh& m, SubdivisionScheme s, int levels) {
  return subdivide(m, SubdivideOptions{.scheme = s, .levels = levels});
}

std::string error_of(const IndexedMesh& m, SubdivisionScheme s, int levels = 1) {
  try {
    sub(m, s, levels);
  } catch (const cgpipe::Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Subdivision, TopologyCountsPerLevel) {
  for (bool tri : {true, false}) {
    IndexedMesh m = tri ? torus(7, 5, true) : grid(4, 3, false, [](int, int) { return 0.0; });
    for (SubdivisionScheme s : kAll) {
      if (!tri && s != SubdivisionScheme::CatmullClark) continue;
      IndexedMesh cur = m;
      for (int l = 1; l <= 3; ++l) {
        EdgeCounts ec = count_edges(cur);
        IndexedMesh next = sub(cur, s, 1);
        if (s == SubdivisionScheme::CatmullClark) {
          EXPECT_EQ(next.num_vertices(), cur.num_vertices() + ec.edges + cur.num_faces());
          EXPECT_EQ(next.num_faces(), cur.num_corners());
          for (uint32_t f = 0; f < next.num_faces(); ++f)
            ASSERT_EQ(next.face_size(cgpipe::mesh::FaceHandle(f)), 4u);
        } else {
          EXPECT_EQ(next.num_vertices(), cur.num_vertices() + ec.edges);
          EXPECT_EQ(next.num_faces(), 4 * cur.num_faces());
          EXPECT_TRUE(next.is_triangle_mesh());
        }
        EXPECT_EQ(count_edges(next).boundary, 2 * ec.boundary);
        EXPECT_EQ(cgpipe::geometry::subdivided_face_count(m, s, l), sub(m, s, l).num_faces());
        next.check();
        cur = std::move(next);
      }
    }
  }
}

TEST(Subdivision, CatmullClarkOfPolygonsGivesQuads) {
  IndexedMesh m;  // a pentagon beside a triangle, sharing an edge
  for (int i = 0; i < 5; ++i)
    m.add_vertex({float(std::cos(2 * std::numbers::pi * i / 5)), float(std::sin(2 * std::numbers::pi * i / 5)), 0.f});
  m.add_vertex({2.f, -1.f, 0.3f});
  m.add_face({0, 1, 2, 3, 4});
  m.add_face({5, 1, 0});
  IndexedMesh r = sub(m, SubdivisionScheme::CatmullClark, 2);
  EXPECT_EQ(r.num_faces(), 4u * 8u);
  for (uint32_t f = 0; f < r.num_faces(); ++f) EXPECT_EQ(r.face_size(cgpipe::mesh::FaceHandle(f)), 4u);
}

TEST(Subdivision, FlatGridStaysFlat) {
  for (SubdivisionScheme s : kAll) {
    bool tri = s != SubdivisionScheme::CatmullClark;
    // A tilted plane z = 0.3 x - 0.2 y + 1: every point of every level stays on it.
    IndexedMesh m = grid(5, 4, tri, [](int i, int j) { return 0.3 * i - 0.2 * j + 1; });
    IndexedMesh r = sub(m, s, 3);
    for (const glm::vec3& p : r.positions) ASSERT_NEAR(p.z, 0.3 * p.x - 0.2 * p.y + 1, 1e-5);
  }
}

// 1D cubic B-spline subdivision of an open polygon whose ends stay fixed.
std::vector<double> refine_open(const std::vector<double>& h) {
  size_t n = h.size();
  std::vector<double> r(2 * n - 1);
  for (size_t i = 0; i < n; ++i) {
    r[2 * i] = (i == 0 || i + 1 == n) ? h[i] : (h[i - 1] + 6 * h[i] + h[i + 1]) / 8;
    if (i + 1 < n) r[2 * i + 1] = (h[i] + h[i + 1]) / 2;
  }
  return r;
}

// Uniform cubic B-spline basis centred at 0 (support [-2, 2]).
double bspline3(double t) {
  t = std::abs(t);
  if (t >= 2) return 0;
  if (t >= 1) return (2 - t) * (2 - t) * (2 - t) / 6;
  return (4 - 6 * t * t + 3 * t * t * t) / 6;
}

TEST(Subdivision, CatmullClarkOnRegularGridIsBicubicBSpline) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1, 1);
  const int n = 8, levels = 3;
  std::vector<std::vector<double>> h(n + 1, std::vector<double>(n + 1));
  for (auto& row : h)
    for (double& x : row) x = d(rng);
  IndexedMesh m = grid(n, n, false, [&](int i, int j) { return h[j][i]; });
  IndexedMesh r = sub(m, SubdivisionScheme::CatmullClark, levels);
  // Tensor product of curve subdivision: rows, then columns.
  std::vector<std::vector<double>> g = h;
  for (int l = 0; l < levels; ++l) {
    for (auto& row : g) row = refine_open(row);
    std::vector<std::vector<double>> t(2 * g.size() - 1, std::vector<double>(g[0].size()));
    for (size_t i = 0; i < g[0].size(); ++i) {
      std::vector<double> col(g.size());
      for (size_t j = 0; j < g.size(); ++j) col[j] = g[j][i];
      col = refine_open(col);
      for (size_t j = 0; j < col.size(); ++j) t[j][i] = col[j];
    }
    g = t;
  }
  const int k = 1 << levels, side = n * k + 1;
  ASSERT_EQ(r.num_vertices(), uint32_t(side * side));
  std::vector<int> at(side * side, -1);
  for (uint32_t v = 0; v < r.num_vertices(); ++v) {
    glm::vec3 p = r.positions[v];
    double I = p.x * k, J = p.y * k;
    int i = int(std::lround(I)), j = int(std::lround(J));
    ASSERT_NEAR(I, i, 1e-4);  // linear precision: x, y on the refined lattice
    ASSERT_NEAR(J, j, 1e-4);
    ASSERT_EQ(at[j * side + i], -1);
    at[j * side + i] = int(v);
    ASSERT_NEAR(p.z, g[j][i], 1e-5) << i << "," << j;
  }
  // Limit positions (1-4-1 tensor stencil of the refined net) against the bicubic B-spline
  // surface of the original net evaluated with its basis functions.
  for (int j = 2 * k; j <= (n - 2) * k; ++j)
    for (int i = 2 * k; i <= (n - 2) * k; ++i) {
      double limit = 0;
      const double w[3] = {1.0 / 6, 4.0 / 6, 1.0 / 6};
      for (int b = -1; b <= 1; ++b)
        for (int a = -1; a <= 1; ++a) limit += w[a + 1] * w[b + 1] * r.positions[at[(j + b) * side + i + a]].z;
      double u = double(i) / k, v = double(j) / k, s = 0;
      for (int q = 0; q <= n; ++q)
        for (int p = 0; p <= n; ++p) s += bspline3(u - p) * bspline3(v - q) * h[q][p];
      ASSERT_NEAR(limit, s, 1e-5);
    }
}

TEST(Subdivision, LoopOnRegularGridIsCubicBSplineAcross) {
  // Heights depending on x only: on the valence-6 grid Loop's masks reduce to cubic B-spline
  // curve subdivision in x (interior vertices 1/8 6/8 1/8, edges midpoints).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1, 1);
  const int n = 10;
  std::vector<double> h(n + 1);
  for (double& x : h) x = d(rng);
  IndexedMesh m = grid(n, 6, true, [&](int i, int) { return h[i]; });
  IndexedMesh r = sub(m, SubdivisionScheme::Loop, 2);
  std::vector<double> g = refine_open(refine_open(h));
  int checked = 0;
  for (const glm::vec3& p : r.positions) {
    // Away from the boundary rows/columns (whose rules differ) the curve law holds.
    if (p.x < 1.5 || p.x > n - 1.5 || p.y < 1.5 || p.y > 6 - 1.5) continue;
    int i = int(std::lround(p.x * 4));
    ASSERT_NEAR(p.x * 4, i, 1e-4);
    ASSERT_NEAR(p.z, g[i], 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Subdivision, ButterflyReproducesCubicsOnRegularGrid) {
  // The ten-point butterfly has cubic precision on the regular lattice (Dyn, Levin & Gregory).
  auto f = [](double x, double y) { return 0.01 * x * x * x - 0.02 * x * y * y + 0.05 * x * y - 0.1 * y; };
  IndexedMesh m = grid(10, 10, true, [&](int i, int j) { return f(i, j); });
  IndexedMesh r = sub(m, SubdivisionScheme::Butterfly, 1);
  int checked = 0;
  for (const glm::vec3& p : r.positions) {
    if (p.x < 2.4 || p.x > 7.6 || p.y < 2.4 || p.y > 7.6) continue;
    ASSERT_NEAR(p.z, f(p.x, p.y), 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Subdivision, ButterflyInterpolatesEveryLevel) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> d(-0.2f, 0.2f);
  for (IndexedMesh m : {torus(9, 5, true), cube(true), grid(5, 4, true, [](int, int) { return 0.0; })}) {
    for (auto& p : m.positions) p += glm::vec3(d(rng), d(rng), d(rng));
    IndexedMesh cur = m;
    for (int l = 0; l < 3; ++l) {
      IndexedMesh next = sub(cur, SubdivisionScheme::Butterfly, 1);
      for (uint32_t v = 0; v < cur.num_vertices(); ++v) ASSERT_EQ(next.positions[v], cur.positions[v]);
      for (uint32_t v = 0; v < m.num_vertices(); ++v) ASSERT_EQ(next.positions[v], m.positions[v]);
      cur = std::move(next);
    }
  }
}

// Ordered boundary loops of m (vertex lists), following the faces' orientation.
std::vector<std::vector<uint32_t>> boundary_loops(const IndexedMesh& m) {
  std::map<uint32_t, uint32_t> next;
  for (auto [a, b] : boundary_edges(m)) next[a] = b;
  std::vector<std::vector<uint32_t>> loops;
  while (!next.empty()) {
    std::vector<uint32_t> loop;
    uint32_t v = next.begin()->first;
    while (next.count(v)) {
      loop.push_back(v);
      uint32_t w = next[v];
      next.erase(v);
      v = w;
    }
    loops.push_back(loop);
  }
  return loops;
}

TEST(Subdivision, BoundaryIsCubicBSplineCurveWithFixedCorners) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1, 1);
  for (SubdivisionScheme s : {SubdivisionScheme::Loop, SubdivisionScheme::CatmullClark}) {
    IndexedMesh m = grid(5, 4, s == SubdivisionScheme::Loop, [&](int, int) { return d(rng); });
    for (auto& p : m.positions) p += glm::vec3(0.2f * float(d(rng)), 0.2f * float(d(rng)), 0.f);
    std::vector<int> faces_at(m.num_vertices(), 0);
    for (uint32_t c = 0; c < m.num_corners(); ++c) ++faces_at[m.face_vertices[c]];
    auto loops = boundary_loops(m);
    ASSERT_EQ(loops.size(), 1u);
    std::vector<glm::dvec3> curve;
    std::vector<bool> fixed;
    for (uint32_t v : loops[0]) {
      curve.push_back(glm::dvec3(m.positions[v]));
      fixed.push_back(faces_at[v] == 1);
    }
    const int levels = 3;
    for (int l = 0; l < levels; ++l) {
      size_t n = curve.size();
      std::vector<glm::dvec3> c2;
      std::vector<bool> f2;
      for (size_t i = 0; i < n; ++i) {
        const glm::dvec3 &a = curve[(i + n - 1) % n], &b = curve[i], &c = curve[(i + 1) % n];
        c2.push_back(fixed[i] ? b : (a + 6.0 * b + c) / 8.0);
        f2.push_back(fixed[i]);
        c2.push_back((b + c) / 2.0);
        f2.push_back(false);
      }
      curve = c2;
      fixed = f2;
    }
    IndexedMesh r = sub(m, s, levels);
    auto rl = boundary_loops(r);
    ASSERT_EQ(rl.size(), 1u);
    ASSERT_EQ(rl[0].size(), curve.size());
    std::vector<glm::vec3> pts;
    for (uint32_t v : rl[0]) pts.push_back(r.positions[v]);
    for (auto& c : curve) ASSERT_LT(nearest(pts, glm::vec3(c)), 1e-5);
    // Corners are exactly where they were.
    std::vector<glm::vec3> all = r.positions;
    for (uint32_t v = 0; v < m.num_vertices(); ++v)
      if (faces_at[v] == 1) {
        ASSERT_EQ(r.positions[v], m.positions[v]);
      }
  }
}

TEST(Subdivision, ClosedStaysClosedManifoldAndKeepsGenus) {
  for (SubdivisionScheme s : kAll) {
    bool tri = s != SubdivisionScheme::CatmullClark;
    for (IndexedMesh m : {torus(6, 4, tri), cube(tri)}) {
      EdgeCounts e0 = count_edges(m);
      long chi0 = long(m.num_vertices()) - long(e0.edges) + long(m.num_faces());
      IndexedMesh r = sub(m, s, 3);
      EdgeCounts e = count_edges(r);
      EXPECT_TRUE(e.manifold);
      EXPECT_EQ(e.boundary, 0u);
      EXPECT_EQ(long(r.num_vertices()) - long(e.edges) + long(r.num_faces()), chi0);
    }
  }
}

TEST(Subdivision, SymmetricInputGivesSymmetricOutput) {
  for (SubdivisionScheme s : kAll) {
    IndexedMesh m = cube(s != SubdivisionScheme::CatmullClark);
    IndexedMesh r = sub(m, s, 2);
    // The quad cube has the full octahedral symmetry; the triangulated one is at least
    // symmetric under the point reflection p -> -p (its diagonals map onto each other).
    for (const glm::vec3& p : r.positions) {
      ASSERT_LT(nearest(r.positions, -p), 1e-5);
      if (s == SubdivisionScheme::CatmullClark) {
        ASSERT_LT(nearest(r.positions, {-p.x, p.y, p.z}), 1e-5);
        ASSERT_LT(nearest(r.positions, {p.y, p.z, p.x}), 1e-5);
        ASSERT_LT(nearest(r.positions, {p.y, p.x, p.z}), 1e-5);
      }
    }
  }
}

TEST(Subdivision, UvsInterpolatedLinearly) {
  // On a flat grid Catmull-Clark keeps x, y affine everywhere (linear precision, corners
  // fixed), the butterfly away from the grid corners (0,0) and (8,8), which have two faces
  // and so are smooth boundary points where the 4-point rule rounds the boundary off; so
  // uv = (x, y) / 8 must hold at those refined corners.
  for (SubdivisionScheme s : {SubdivisionScheme::CatmullClark, SubdivisionScheme::Butterfly}) {
    IndexedMesh m = grid(8, 8, s == SubdivisionScheme::Butterfly, [](int, int) { return 0.0; });
    m.uvs.binding = cgpipe::mesh::Binding::PerCorner;
    for (uint32_t c = 0; c < m.num_corners(); ++c) {
      glm::vec3 p = m.positions[m.face_vertices[c]];
      m.uvs.values.push_back({p.x / 8, p.y / 8});
      m.uvs.indices.push_back(c);
    }
    m.face_materials.assign(m.num_faces(), 0);
    m.materials.resize(1);
    IndexedMesh r = sub(m, s, 2);
    r.check();
    ASSERT_EQ(r.uvs.binding, cgpipe::mesh::Binding::PerCorner);
    for (uint32_t c = 0; c < r.num_corners(); ++c) {
      glm::vec3 p = r.positions[r.face_vertices[c]];
      glm::vec2 uv = r.uvs.values[r.uvs.indices[c]];
      if (s == SubdivisionScheme::Butterfly &&
          (glm::length(glm::vec2(p)) < 3 || glm::length(glm::vec2(p) - glm::vec2(8)) < 3))
        continue;
      ASSERT_NEAR(uv.x, p.x / 8, 1e-6) << int(s) << " " << p.x << "," << p.y;
      ASSERT_NEAR(uv.y, p.y / 8, 1e-6);
    }
    EXPECT_EQ(r.face_materials.size(), r.num_faces());
  }
}

// Catmull-Clark levels after the first derive their topology from the previous level's
// instead of sorting the refined mesh's edges: refining level by level in separate calls
// (each builds its topology from scratch) must give the same mesh bit for bit.
TEST(Subdivision, DerivedTopologyEqualsRebuiltTopology) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> d(-0.2f, 0.2f);
  IndexedMesh polys;  // pentagon, triangle, quad: mixed polygons with a boundary
  for (int i = 0; i < 5; ++i)
    polys.add_vertex({float(std::cos(1.2566 * i)), float(std::sin(1.2566 * i)), 0.1f * i});
  polys.add_vertex({2.f, -1.f, 0.3f});
  polys.add_vertex({2.5f, 0.5f, -0.2f});
  polys.add_face({0, 1, 2, 3, 4});
  polys.add_face({5, 1, 0});
  polys.add_face({5, 6, 2, 1});
  IndexedMesh open = grid(5, 4, false, [&](int, int) { return d(rng); });
  open.uvs.binding = cgpipe::mesh::Binding::PerCorner;
  for (uint32_t c = 0; c < open.num_corners(); ++c) {
    open.uvs.values.push_back({d(rng), d(rng)});
    open.uvs.indices.push_back(c);
  }
  open.face_materials.assign(open.num_faces(), 0);
  open.materials.resize(1);
  IndexedMesh closed = torus(7, 5, true);
  for (auto& p : closed.positions) p += glm::vec3(d(rng), d(rng), d(rng));
  for (const IndexedMesh* m : {&polys, &open, &closed}) {
    IndexedMesh step = *m;
    for (int levels = 1; levels <= 3; ++levels) {
      step = sub(step, SubdivisionScheme::CatmullClark, 1);
      IndexedMesh direct = sub(*m, SubdivisionScheme::CatmullClark, levels);
      EXPECT_EQ(direct.positions, step.positions) << levels;
      EXPECT_EQ(direct.face_vertices, step.face_vertices) << levels;
      EXPECT_EQ(direct.face_offsets, step.face_offsets) << levels;
      EXPECT_EQ(direct.uvs.values, step.uvs.values) << levels;
      EXPECT_EQ(direct.uvs.indices, step.uvs.indices) << levels;
      EXPECT_EQ(direct.face_materials, step.face_materials) << levels;
    }
  }
}

TEST(Subdivision, SameResultForAnyThreadCount) {
  IndexedMesh m = torus(40, 30, true);
  IndexedMesh a, b;
  {
    cgpipe::ThreadLimit one(1);
    a = sub(m, SubdivisionScheme::Loop, 2);
  }
  b = sub(m, SubdivisionScheme::Loop, 2);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.face_vertices, b.face_vertices);
}

TEST(Subdivision, Errors) {
  IndexedMesh quads = grid(2, 2, false, [](int, int) { return 0.0; });
  EXPECT_NE(error_of(quads, SubdivisionScheme::Loop).find("face 0 has 4 vertices"), std::string::npos);
  EXPECT_NE(error_of(quads, SubdivisionScheme::Butterfly).find("needs triangles"), std::string::npos);

  IndexedMesh fin;  // three triangles on edge (0, 1)
  fin.add_vertex({0, 0, 0});
  fin.add_vertex({1, 0, 0});
  fin.add_vertex({0, 1, 0});
  fin.add_vertex({0, -1, 0});
  fin.add_vertex({0, 0, 1});
  fin.add_face({0, 1, 2});
  fin.add_face({1, 0, 3});
  fin.add_face({0, 1, 4});
  EXPECT_NE(error_of(fin, SubdivisionScheme::Loop).find("non-manifold edge (0, 1)"), std::string::npos);

  IndexedMesh flipped;  // two triangles with opposite orientations
  for (int i = 0; i < 4; ++i) flipped.add_vertex({float(i & 1), float(i >> 1), 0.f});
  flipped.add_face({0, 1, 2});
  flipped.add_face({0, 1, 3});
  EXPECT_NE(error_of(flipped, SubdivisionScheme::CatmullClark).find("edge (0, 1)"), std::string::npos);

  IndexedMesh bowtie;  // two triangles touching at vertex 0
  bowtie.add_vertex({0, 0, 0});
  bowtie.add_vertex({1, 0, 0});
  bowtie.add_vertex({1, 1, 0});
  bowtie.add_vertex({-1, 0, 0});
  bowtie.add_vertex({-1, -1, 0});
  bowtie.add_face({0, 1, 2});
  bowtie.add_face({0, 3, 4});
  EXPECT_NE(error_of(bowtie, SubdivisionScheme::Loop).find("non-manifold vertex 0"), std::string::npos);

  IndexedMesh two_cubes = cube(false);  // two closed cubes sharing vertex 0 only
  IndexedMesh c2 = cube(false);
  for (uint32_t v = 1; v < 8; ++v) two_cubes.add_vertex(c2.positions[v] + glm::vec3(2, 2, 2));
  for (uint32_t f = 0; f < c2.num_faces(); ++f) {
    std::vector<uint32_t> face;
    for (uint32_t v : c2.face(cgpipe::mesh::FaceHandle(f))) face.push_back(v == 0 ? 0 : v + 7);
    two_cubes.add_face(face);
  }
  EXPECT_NE(error_of(two_cubes, SubdivisionScheme::CatmullClark).find("non-manifold vertex 0"),
            std::string::npos);

  IndexedMesh repeated;
  for (int i = 0; i < 3; ++i) repeated.add_vertex({float(i), float(i * i), 0.f});
  repeated.add_face({0, 1, 1, 2});
  EXPECT_NE(error_of(repeated, SubdivisionScheme::CatmullClark).find("uses vertex 1 twice"), std::string::npos);

  IndexedMesh big = torus(100, 100, false);  // 10^4 quads -> 4^9 * 10^4 > 50M
  EXPECT_NE(error_of(big, SubdivisionScheme::CatmullClark, 9).find("the limit is"), std::string::npos);
  EXPECT_NE(error_of(big, SubdivisionScheme::CatmullClark, -1).find(">= 0"), std::string::npos);
  EXPECT_EQ(sub(big, SubdivisionScheme::CatmullClark, 0).positions, big.positions);
}

}  // namespace
