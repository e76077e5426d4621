// Subdivision against OpenSubdiv 3.5 (Far uniform refinement with the edge-and-corner boundary
// rule): the same vertex positions within 1e-6 of the bounding-box diagonal for Loop and
// Catmull-Clark at levels 1-3 on closed, open and irregular meshes, without creases and with
// semi-sharp and infinitely sharp edge creases and corner vertices (the same sharpness given
// to Far::TopologyDescriptor's creases and corners). Vertex order differs between the two, so
// points are matched by nearest neighbour, both ways. Built only where
// libosd is found (CGPIPE_HAVE_OPENSUBDIV, libs/geometry/CMakeLists.txt).
#ifdef CGPIPE_HAVE_OPENSUBDIV

#include <gtest/gtest.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "cgpipe/geometry/subdivision.hpp"
#include "test_subdivision_support.hpp"

namespace {

using namespace OpenSubdiv;
using cgpipe::geometry::SubdivisionScheme;
using cgpipe::mesh::IndexedMesh;

struct OsdVertex {
  glm::dvec3 p{0};
  void Clear(void* = nullptr) { p = glm::dvec3(0); }
  void AddWithWeight(const OsdVertex& s, float w) { p += double(w) * s.p; }
};

std::vector<glm::dvec3> osd_refine(const IndexedMesh& m, SubdivisionScheme scheme, int levels,
                                   const std::vector<cgpipe::geometry::SubdivisionCrease>& creases = {},
                                   const std::vector<cgpipe::geometry::SubdivisionCorner>& corners = {}) {
  std::vector<int> sizes, indices(m.face_vertices.begin(), m.face_vertices.end());
  for (uint32_t f = 0; f < m.num_faces(); ++f) sizes.push_back(int(m.face_size(cgpipe::mesh::FaceHandle(f))));
  Far::TopologyDescriptor desc;
  desc.numVertices = int(m.num_vertices());
  desc.numFaces = int(m.num_faces());
  desc.numVertsPerFace = sizes.data();
  desc.vertIndicesPerFace = indices.data();
  std::vector<int> crease_pairs, corner_ids;
  std::vector<float> crease_weights, corner_weights;
  for (auto& c : creases) {
    crease_pairs.push_back(int(c.v0));
    crease_pairs.push_back(int(c.v1));
    crease_weights.push_back(c.sharpness);
  }
  for (auto& c : corners) {
    corner_ids.push_back(int(c.vertex));
    corner_weights.push_back(c.sharpness);
  }
  desc.numCreases = int(creases.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_weights.data();
  desc.numCorners = int(corners.size());
  desc.cornerVertexIndices = corner_ids.data();
  desc.cornerWeights = corner_weights.data();
  Sdc::Options opts;
  opts.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  Sdc::SchemeType type = scheme == SubdivisionScheme::Loop ? Sdc::SCHEME_LOOP : Sdc::SCHEME_CATMARK;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(type, opts)));
  refiner->RefineUniform(Far::TopologyRefiner::UniformOptions(levels));
  std::vector<OsdVertex> cur(m.num_vertices());
  for (uint32_t v = 0; v < m.num_vertices(); ++v) cur[v].p = glm::dvec3(m.positions[v]);
  Far::PrimvarRefiner primvar(*refiner);
  for (int l = 1; l <= levels; ++l) {
    std::vector<OsdVertex> next(refiner->GetLevel(l).GetNumVertices());
    OsdVertex* src = cur.data();
    OsdVertex* dst = next.data();
    primvar.Interpolate(l, src, dst);
    cur = std::move(next);
  }
  std::vector<glm::dvec3> out;
  for (auto& v : cur) out.push_back(v.p);
  return out;
}

// Largest distance from a point of `a` to its nearest point of `b`, searched among the points
// of `b` within `window` in x (sorted); a point with none there counts as `window` away.
double max_nearest(const std::vector<glm::dvec3>& a, std::vector<glm::dvec3> b, double window) {
  std::sort(b.begin(), b.end(), [](const glm::dvec3& x, const glm::dvec3& y) { return x.x < y.x; });
  double worst = 0;
  for (auto& p : a) {
    double best = window;
    auto it = std::lower_bound(b.begin(), b.end(), p.x - window,
                               [](const glm::dvec3& q, double x) { return q.x < x; });
    for (; it != b.end() && it->x <= p.x + window; ++it) best = std::min(best, glm::length(p - *it));
    worst = std::max(worst, best);
  }
  return worst;
}

double diagonal(const IndexedMesh& m) {
  glm::dvec3 lo(1e300), hi(-1e300);
  for (auto& p : m.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  return glm::length(hi - lo);
}

// A triangulated grid with random diagonals (valences 3..9), jittered and with random heights.
IndexedMesh irregular(std::mt19937& rng) {
  std::uniform_real_distribution<float> d(-0.3f, 0.3f);
  std::bernoulli_distribution flip(0.5);
  IndexedMesh m;
  const int n = 6;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.add_vertex({i + d(rng), j + d(rng), 2 * d(rng)});
  auto id = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (flip(rng)) {
        m.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.add_face({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        m.add_face({id(i, j), id(i + 1, j), id(i, j + 1)});
        m.add_face({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return m;
}

TEST(SubdivisionOpenSubdiv, SamePositionsAsFar) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> d(-0.2f, 0.2f);
  IndexedMesh torus_tri = subdiv_test::torus(8, 5, true), torus_quad = subdiv_test::torus(8, 5, false);
  for (auto* t : {&torus_tri, &torus_quad})
    for (auto& p : t->positions) p += glm::vec3(d(rng), d(rng), d(rng));
  IndexedMesh open_tri = subdiv_test::grid(5, 4, true, [&](int, int) { return d(rng); });
  IndexedMesh open_quad = subdiv_test::grid(5, 4, false, [&](int, int) { return d(rng); });
  IndexedMesh irr = irregular(rng);
  IndexedMesh polys;  // pentagon, triangle, quad: Catmull-Clark on mixed polygons
  for (int i = 0; i < 5; ++i)
    polys.add_vertex({float(std::cos(1.2566 * i)), float(std::sin(1.2566 * i)), 0.1f * i});
  polys.add_vertex({2.f, -1.f, 0.3f});
  polys.add_vertex({2.5f, 0.5f, -0.2f});
  polys.add_face({0, 1, 2, 3, 4});
  polys.add_face({5, 1, 0});
  polys.add_face({5, 6, 2, 1});

  struct Case {
    const char* name;
    IndexedMesh* mesh;
    SubdivisionScheme scheme;
  };
  IndexedMesh cube_tri = subdiv_test::cube(true), cube_quad = subdiv_test::cube(false);
  const Case cases[] = {
      {"cube loop", &cube_tri, SubdivisionScheme::Loop},
      {"cube cc", &cube_quad, SubdivisionScheme::CatmullClark},
      {"torus loop", &torus_tri, SubdivisionScheme::Loop},
      {"torus cc", &torus_quad, SubdivisionScheme::CatmullClark},
      {"open loop", &open_tri, SubdivisionScheme::Loop},
      {"open cc", &open_quad, SubdivisionScheme::CatmullClark},
      {"irregular loop", &irr, SubdivisionScheme::Loop},
      {"irregular cc", &irr, SubdivisionScheme::CatmullClark},
      {"polygons cc", &polys, SubdivisionScheme::CatmullClark},
  };
  for (const Case& c : cases) {
    double tol = 1e-6 * diagonal(*c.mesh);
    for (int levels = 1; levels <= 3; ++levels) {
      IndexedMesh ours = cgpipe::geometry::subdivide(*c.mesh, {.scheme = c.scheme, .levels = levels});
      std::vector<glm::dvec3> a(ours.positions.begin(), ours.positions.end());
      std::vector<glm::dvec3> b = osd_refine(*c.mesh, c.scheme, levels);
      ASSERT_EQ(a.size(), b.size()) << c.name << " level " << levels;
      EXPECT_LT(max_nearest(a, b, 100 * tol), tol) << c.name << " level " << levels;
      EXPECT_LT(max_nearest(b, a, 100 * tol), tol) << c.name << " level " << levels;
    }
  }
}


// Edges of m as (smaller, larger) vertex pairs, each once, in first-use order.
std::vector<std::pair<uint32_t, uint32_t>> unique_edges(const IndexedMesh& m) {
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto face = m.face(cgpipe::mesh::FaceHandle(f));
    for (size_t i = 0; i < face.size(); ++i) {
      uint32_t a = face[i], b = face[(i + 1) % face.size()];
      std::pair<uint32_t, uint32_t> e{std::min(a, b), std::max(a, b)};
      if (std::find(out.begin(), out.end(), e) == out.end()) out.push_back(e);
    }
  }
  return out;
}

// Creases on a random ~40% of the edges (so that vertices see 0, 1, 2 and more sharp edges:
// smooth, dart, crease and corner rules, on the boundary too) and two sharp corner vertices,
// all of sharpness `s`, or (s < 0) each of a random one of several values.
TEST(SubdivisionOpenSubdiv, SamePositionsAsFarWithCreases) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<float> d(-0.2f, 0.2f);
  IndexedMesh cube_tri = subdiv_test::cube(true), cube_quad = subdiv_test::cube(false);
  IndexedMesh open_tri = subdiv_test::grid(5, 4, true, [&](int, int) { return d(rng); });
  IndexedMesh open_quad = subdiv_test::grid(5, 4, false, [&](int, int) { return d(rng); });
  IndexedMesh irr = irregular(rng);
  struct Case {
    const char* name;
    IndexedMesh* mesh;
    SubdivisionScheme scheme;
  };
  const Case cases[] = {
      {"cube loop", &cube_tri, SubdivisionScheme::Loop},
      {"cube cc", &cube_quad, SubdivisionScheme::CatmullClark},
      {"open loop", &open_tri, SubdivisionScheme::Loop},
      {"open cc", &open_quad, SubdivisionScheme::CatmullClark},
      {"irregular loop", &irr, SubdivisionScheme::Loop},
      {"irregular cc", &irr, SubdivisionScheme::CatmullClark},
  };
  const float kMixed[] = {0.2f, 0.5f, 1.0f, 1.7f, 2.3f, 10.0f};
  for (const Case& c : cases) {
    const double tol = 1e-6 * diagonal(*c.mesh);
    const auto edges = unique_edges(*c.mesh);
    for (float s : {0.5f, 1.0f, 2.3f, cgpipe::geometry::kInfiniteSharpness, -1.0f}) {
      std::bernoulli_distribution pick(0.4);
      std::uniform_int_distribution<size_t> which(0, std::size(kMixed) - 1);
      std::uniform_int_distribution<uint32_t> vertex(0, c.mesh->num_vertices() - 1);
      cgpipe::geometry::SubdivideOptions opt{.scheme = c.scheme};
      for (auto& [a, b] : edges)
        if (pick(rng)) opt.creases.push_back({a, b, s < 0 ? kMixed[which(rng)] : s});
      for (int k = 0; k < 2; ++k) opt.corners.push_back({vertex(rng), s < 0 ? kMixed[which(rng)] : s});
      for (int levels = 1; levels <= 3; ++levels) {
        opt.levels = levels;
        IndexedMesh ours = cgpipe::geometry::subdivide(*c.mesh, opt);
        std::vector<glm::dvec3> a(ours.positions.begin(), ours.positions.end());
        std::vector<glm::dvec3> b = osd_refine(*c.mesh, c.scheme, levels, opt.creases, opt.corners);
        ASSERT_EQ(a.size(), b.size()) << c.name << " sharpness " << s << " level " << levels;
        EXPECT_LT(max_nearest(a, b, 100 * tol), tol) << c.name << " sharpness " << s << " level " << levels;
        EXPECT_LT(max_nearest(b, a, 100 * tol), tol) << c.name << " sharpness " << s << " level " << levels;
      }
    }
  }
}

// `crease_angle` tags the same edges as naming them: all twelve edges of a cube (90 degrees).
TEST(SubdivisionOpenSubdiv, CreaseAngleIsInfinitelySharpEdges) {
  IndexedMesh cube = subdiv_test::cube(false);
  std::vector<cgpipe::geometry::SubdivisionCrease> all;
  for (auto& [a, b] : unique_edges(cube)) all.push_back({a, b, cgpipe::geometry::kInfiniteSharpness});
  ASSERT_EQ(all.size(), 12u);
  IndexedMesh ours = cgpipe::geometry::subdivide(
      cube, {.scheme = SubdivisionScheme::CatmullClark, .levels = 2, .crease_angle_deg = 60});
  std::vector<glm::dvec3> a(ours.positions.begin(), ours.positions.end());
  std::vector<glm::dvec3> b = osd_refine(cube, SubdivisionScheme::CatmullClark, 2, all);
  ASSERT_EQ(a.size(), b.size());
  const double tol = 1e-6 * diagonal(cube);
  EXPECT_LT(max_nearest(a, b, 100 * tol), tol);
  EXPECT_LT(max_nearest(b, a, 100 * tol), tol);
}

}  // namespace

#endif  // CGPIPE_HAVE_OPENSUBDIV
