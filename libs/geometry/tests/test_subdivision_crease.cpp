// Subdivision creases, checked without OpenSubdiv (test_subdivision_osd.cpp compares with it):
// sharpness 0 is no crease (bit for bit); an infinitely sharp edge chain is the cubic B-spline
// curve of its polyline (computed here by the 1D rule) whatever the rest of the mesh is;
// uniform creasing (sharpness s acts as infinite for floor(s) levels, s = 1 for one); a cube
// with all edges sharp stays a cube; the crease angle; thread-count independence; errors.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/geometry/subdivision.hpp"
#include "test_subdivision_support.hpp"

namespace {

using cgpipe::geometry::kInfiniteSharpness;
using cgpipe::geometry::SubdivideOptions;
using cgpipe::geometry::SubdivisionCrease;
using cgpipe::geometry::SubdivisionScheme;
using cgpipe::geometry::subdivide;
using cgpipe::mesh::IndexedMesh;
using namespace subdiv_test;

// Every edge of m tagged with sharpness s.
std::vector<SubdivisionCrease> all_edges(const IndexedMesh& m, float s) {
  std::vector<SubdivisionCrease> out;
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto face = m.face(cgpipe::mesh::FaceHandle(f));
    for (size_t i = 0; i < face.size(); ++i) {
      uint32_t a = face[i], b = face[(i + 1) % face.size()];
      if (a < b) out.push_back({a, b, s});
    }
  }
  return out;
}

IndexedMesh bumpy_grid(bool triangles, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-0.5f, 0.5f);
  return grid(6, 5, triangles, [&](int, int) { return d(rng); });
}

// Creases along grid row j (interior), vertices (i, j) for i = 0..nx.
std::vector<SubdivisionCrease> row_crease(int nx, int j, float s) {
  std::vector<SubdivisionCrease> out;
  for (int i = 0; i < nx; ++i) out.push_back({uint32_t(j * (nx + 1) + i), uint32_t(j * (nx + 1) + i + 1), s});
  return out;
}

TEST(SubdivisionCrease, SharpnessZeroIsNoCrease) {
  for (bool tri : {true, false}) {
    IndexedMesh m = bumpy_grid(tri, 5);
    SubdivisionScheme s = tri ? SubdivisionScheme::Loop : SubdivisionScheme::CatmullClark;
    SubdivideOptions plain{.scheme = s, .levels = 3};
    SubdivideOptions zero = plain;
    zero.creases = all_edges(m, 0.0f);
    zero.corners = {{0, 0.0f}, {7, 0.0f}};
    IndexedMesh a = subdivide(m, plain), b = subdivide(m, zero);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.face_vertices, b.face_vertices);
    EXPECT_EQ(a.face_offsets, b.face_offsets);
  }
}

// The 1D rule of an infinitely sharp chain whose ends are corners: ends fixed, inner points
// 1/8·prev + 3/4·p + 1/8·next, midpoints inserted.
std::vector<glm::vec3> crease_curve(std::vector<glm::vec3> pts, int levels) {
  for (int l = 0; l < levels; ++l) {
    std::vector<glm::vec3> next;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (i == 0 || i + 1 == pts.size()) next.push_back(pts[i]);
      else next.push_back(0.75f * pts[i] + 0.125f * (pts[i - 1] + pts[i + 1]));
      if (i + 1 < pts.size()) next.push_back(0.5f * (pts[i] + pts[i + 1]));
    }
    pts = std::move(next);
  }
  return pts;
}

TEST(SubdivisionCrease, InfiniteCreaseIsCurveOfItsPolyline) {
  const int nx = 6, row = 2;
  for (bool tri : {true, false}) {
    for (uint32_t seed : {1u, 2u}) {  // different heights everywhere, so off the row too
      IndexedMesh m = bumpy_grid(tri, seed);
      std::vector<glm::vec3> poly;
      for (int i = 0; i <= nx; ++i) poly.push_back(m.positions[row * (nx + 1) + i]);
      SubdivideOptions opt{.scheme = tri ? SubdivisionScheme::Loop : SubdivisionScheme::CatmullClark,
                           .levels = 3};
      opt.creases = row_crease(nx, row, kInfiniteSharpness);
      IndexedMesh r = subdivide(m, opt);
      std::vector<glm::vec3> on_row;
      for (auto& p : r.positions)
        if (p.y == float(row)) on_row.push_back(p);
      std::sort(on_row.begin(), on_row.end(), [](auto& a, auto& b) { return a.x < b.x; });
      std::vector<glm::vec3> want = crease_curve(poly, 3);
      ASSERT_EQ(on_row.size(), want.size()) << (tri ? "loop" : "cc");
      for (size_t i = 0; i < want.size(); ++i) EXPECT_LT(glm::length(on_row[i] - want[i]), 1e-5f) << i;
    }
  }
}

// Uniform creasing: an edge of sharpness s uses the crease rules for floor(s) levels, so the
// first levels equal those of an infinite crease exactly, and the next one does not.
TEST(SubdivisionCrease, SemiSharpActsInfiniteForItsWholeLevels) {
  const int nx = 6;
  for (bool tri : {true, false}) {
    IndexedMesh m = bumpy_grid(tri, 3);
    SubdivideOptions inf{.scheme = tri ? SubdivisionScheme::Loop : SubdivisionScheme::CatmullClark};
    inf.creases = row_crease(nx, 2, kInfiniteSharpness);
    for (auto [s, same_levels] : {std::pair{1.0f, 1}, std::pair{2.3f, 2}, std::pair{3.0f, 3}}) {
      SubdivideOptions semi = inf;
      for (auto& c : semi.creases) c.sharpness = s;
      inf.levels = semi.levels = same_levels;
      EXPECT_EQ(subdivide(m, semi).positions, subdivide(m, inf).positions) << s;
      inf.levels = semi.levels = same_levels + 1;
      EXPECT_NE(subdivide(m, semi).positions, subdivide(m, inf).positions) << s;
    }
    // And 0.5 is between smooth and infinite at every point of the level-1 crease row.
    SubdivideOptions half = inf, smooth{.scheme = inf.scheme, .levels = 1};
    half.levels = inf.levels = 1;
    for (auto& c : half.creases) c.sharpness = 0.5f;
    IndexedMesh h = subdivide(m, half), i1 = subdivide(m, inf), s0 = subdivide(m, smooth);
    for (size_t v = 0; v < h.positions.size(); ++v) {
      float want = 0.5f * (i1.positions[v].z + s0.positions[v].z);
      if (h.positions[v].y == 2.0f) {
        EXPECT_NEAR(h.positions[v].z, want, 1e-5f) << v;
      }
    }
  }
}

TEST(SubdivisionCrease, CubeWithAllEdgesSharpStaysACube) {
  IndexedMesh cube_quad = cube(false), cube_tri = cube(true);
  for (int mode = 0; mode < 3; ++mode) {
    const IndexedMesh& m = mode == 2 ? cube_tri : cube_quad;
    SubdivideOptions opt{.scheme = mode == 2 ? SubdivisionScheme::Loop : SubdivisionScheme::CatmullClark,
                         .levels = 3};
    if (mode == 0) opt.creases = all_edges(m, kInfiniteSharpness);
    else opt.crease_angle_deg = 45;  // the cube's edges are at 90 degrees, the diagonals at 0
    IndexedMesh r = subdivide(m, opt);
    for (auto& p : r.positions) {
      float inf_norm = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
      EXPECT_NEAR(inf_norm, 1.0f, 1e-6f);
    }
    for (const glm::vec3& corner : m.positions) EXPECT_EQ(nearest(r.positions, corner), 0.0);
  }
  // Above 90 degrees nothing is tagged: the smooth result, bit for bit.
  SubdivideOptions wide{.scheme = SubdivisionScheme::CatmullClark, .levels = 2, .crease_angle_deg = 100};
  EXPECT_EQ(subdivide(cube_quad, wide).positions,
            subdivide(cube_quad, {.scheme = SubdivisionScheme::CatmullClark, .levels = 2}).positions);
}

TEST(SubdivisionCrease, SameResultForAnyThreadCount) {
  IndexedMesh m = torus(60, 40, false);
  SubdivideOptions opt{.scheme = SubdivisionScheme::CatmullClark, .levels = 2};
  std::mt19937 rng(9);
  std::bernoulli_distribution pick(0.3);
  for (auto& c : all_edges(m, 1.5f))
    if (pick(rng)) opt.creases.push_back(c);
  IndexedMesh a, b;
  {
    cgpipe::ThreadLimit one(1);
    a = subdivide(m, opt);
  }
  b = subdivide(m, opt);
  EXPECT_EQ(a.positions, b.positions);
}

std::string error_of(const IndexedMesh& m, const SubdivideOptions& opt) {
  try {
    subdivide(m, opt);
  } catch (const cgpipe::Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SubdivisionCrease, Errors) {
  IndexedMesh m = cube(false);
  SubdivideOptions opt{.scheme = SubdivisionScheme::CatmullClark};
  auto with_crease = [&](uint32_t a, uint32_t b, float s) {
    SubdivideOptions o = opt;
    o.creases = {{a, b, s}};
    return error_of(m, o);
  };
  EXPECT_NE(with_crease(0, 7, 1).find("crease (0, 7) is not an edge"), std::string::npos);
  EXPECT_NE(with_crease(0, 0, 1).find("is not an edge"), std::string::npos);
  EXPECT_NE(with_crease(0, 99, 1).find("beyond the mesh's 8 vertices"), std::string::npos);
  EXPECT_NE(with_crease(0, 1, -1).find("sharpness -1"), std::string::npos);
  EXPECT_NE(with_crease(0, 1, std::numeric_limits<float>::quiet_NaN()).find(">= 0"), std::string::npos);
  // Checked with levels 0 too.
  SubdivideOptions zero = opt;
  zero.levels = 0;
  zero.creases = {{0, 7, 1}};
  EXPECT_NE(error_of(m, zero).find("not an edge"), std::string::npos);
  SubdivideOptions corner = opt;
  corner.corners = {{8, 1}};
  EXPECT_NE(error_of(m, corner).find("corner 8 is beyond"), std::string::npos);
  SubdivideOptions angle = opt;
  angle.crease_angle_deg = 200;
  EXPECT_NE(error_of(m, angle).find("[0, 180]"), std::string::npos);
  IndexedMesh tri = cube(true);
  SubdivideOptions bf{.scheme = SubdivisionScheme::Butterfly, .crease_angle_deg = 30};
  EXPECT_NE(error_of(tri, bf).find("not to the butterfly"), std::string::npos);
}

}  // namespace
