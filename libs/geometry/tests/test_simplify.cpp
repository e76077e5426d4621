// Decimation invariants for both methods: manifold, topology kept (closed stays closed,
// genus, boundary loops, components), no degenerate faces, no flipped faces against the
// original surface, boundary / seam preservation, targets reached exactly, error monotone in
// the target, metamorphic transforms, exact planar cases, and the sphere's error shrinking.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cstdio>
#include <set>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/geometry/mesh_distance.hpp"
#include "cgpipe/geometry/simplify.hpp"
#include "cgpipe/geometry/subdivision.hpp"
#include "cgpipe/mesh/half_edge.hpp"
#include "cgpipe/mesh/mesh_io.hpp"
#include "cgpipe/mesh/topology.hpp"
#include "test_simplify_shapes.hpp"

namespace cgpipe::geometry {
namespace {

using mesh::IndexedMesh;

const SimplifyMethod kMethods[] = {SimplifyMethod::Qem, SimplifyMethod::VertexRemoval};
const char* name(SimplifyMethod m) { return m == SimplifyMethod::Qem ? "qem" : "vr"; }

// The flip check. "The original surface normal at a point" is the input's smooth normal
// field: the area-weighted vertex normals interpolated by the barycentric coordinates of the
// point (the normal a renderer shades the input with). Per-face normals are not used: on the
// noisy inputs they are the noise itself (a face tilted by 70 degrees is not the surface's
// direction), and keeping such an input face unchanged would count as a flip. An output face is
// flipped when its normal turns by more than 90 degrees (dot <= 0) from that normal at the
// closest input point of its centroid. That point is only the face's own place on the surface
// when the face lies on the surface there: a face whose centroid is farther from the input
// than a tenth of its longest edge spans input detail finer than itself (both sheets of a thin
// ear within one face), where which sheet it follows is undefined. Those faces are counted as
// `ambiguous` instead of judged (and bounded separately).
struct FlipCount {
  int flipped = 0, ambiguous = 0;
};

FlipCount flipped_faces(const IndexedMesh& original, const IndexedMesh& out, bool report) {
  AabbTree tree = build_aabb_tree(original);
  std::vector<glm::dvec3> vertex_normal(original.num_vertices(), glm::dvec3(0.0));
  for (uint32_t f = 0; f < original.num_faces(); ++f) {
    auto vs = original.face(mesh::FaceHandle(f));
    for (int k = 0; k < 3; ++k) vertex_normal[vs[k]] += test::face_normal(original, f);
  }
  for (glm::dvec3& n : vertex_normal)
    if (double len = glm::length(n); len > 0) n /= len;
  FlipCount count;
  for (uint32_t f = 0; f < out.num_faces(); ++f) {
    auto vs = out.face(mesh::FaceHandle(f));
    glm::dvec3 a(out.positions[vs[0]]), b(out.positions[vs[1]]), c(out.positions[vs[2]]);
    glm::dvec3 centroid = (a + b + c) / 3.0;
    ClosestPoint cp = tree.closest_point(centroid);
    auto ws = original.face(mesh::FaceHandle(cp.triangle));
    glm::dvec3 p0(original.positions[ws[0]]), p1(original.positions[ws[1]]),
        p2(original.positions[ws[2]]);
    glm::dvec3 area = glm::cross(p1 - p0, p2 - p0);
    double area2 = glm::dot(area, area);
    double l0 = glm::dot(glm::cross(p1 - cp.point, p2 - cp.point), area) / area2;
    double l1 = glm::dot(glm::cross(p2 - cp.point, p0 - cp.point), area) / area2;
    glm::dvec3 smooth = l0 * vertex_normal[ws[0]] + l1 * vertex_normal[ws[1]] +
                        (1 - l0 - l1) * vertex_normal[ws[2]];
    glm::dvec3 n = test::face_normal(out, f);
    if (glm::dot(smooth, n) > 0) continue;
    double longest = std::sqrt(std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b),
                                         glm::dot(a - c, a - c)}));
    if (std::sqrt(cp.distance2) > 0.1 * longest) {
      ++count.ambiguous;
      continue;
    }
    ++count.flipped;
    if (report)
      ADD_FAILURE() << "face " << f << " centroid " << centroid.x << " " << centroid.y << " "
                    << centroid.z << " cos "
                    << glm::dot(glm::normalize(smooth), glm::normalize(n)) << " dist "
                    << std::sqrt(cp.distance2);
  }
  return count;
}

// Manifold, topology kept, no degenerate or duplicate faces.
void expect_topology(const IndexedMesh& in, const SimplifyResult& r, const char* what) {
  SCOPED_TRACE(what);
  const IndexedMesh& out = r.mesh;
  ASSERT_NO_THROW(out.check());
  ASSERT_TRUE(out.is_triangle_mesh());
  EXPECT_EQ(out.num_faces(), r.faces_out);
  mesh::HalfEdgeMesh he;
  ASSERT_NO_THROW(he = mesh::HalfEdgeMesh::from_indexed(out));
  ASSERT_NO_THROW(he.check());
  mesh::MeshInfo a = mesh::mesh_info(in), b = mesh::mesh_info(out);
  EXPECT_TRUE(b.manifold);
  EXPECT_TRUE(b.oriented);
  EXPECT_EQ(a.closed, b.closed);
  EXPECT_EQ(a.genus, b.genus);
  EXPECT_EQ(a.boundary_loops, b.boundary_loops);
  EXPECT_EQ(a.components, b.components);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic);
  EXPECT_EQ(b.degenerate_faces, 0u);
  EXPECT_EQ(b.isolated_vertices, 0u);
  // No duplicate faces (same vertex set).
  std::set<std::array<uint32_t, 3>> seen;
  for (uint32_t f = 0; f < out.num_faces(); ++f) {
    auto vs = out.face(mesh::FaceHandle(f));
    std::array<uint32_t, 3> k = {vs[0], vs[1], vs[2]};
    std::sort(k.begin(), k.end());
    EXPECT_TRUE(seen.insert(k).second) << "duplicate face " << f;
  }
}

// The topology invariants and the flip check. max_ambiguous: the fraction of faces allowed to
// face against the input at a closest point farther than a tenth of their size (thin parts at
// coarse levels); max_flipped: the fraction allowed to be flipped (0 but for the one known
// weakness, see BunnyTenAndOnePercent).
void expect_invariants(const IndexedMesh& in, const SimplifyResult& r, const char* what,
                       double max_ambiguous = 0, double max_flipped = 0) {
  expect_topology(in, r, what);
  SCOPED_TRACE(what);
  FlipCount flips = flipped_faces(in, r.mesh, max_flipped == 0);
  EXPECT_LE(flips.flipped, max_flipped * r.mesh.num_faces());
  EXPECT_LE(flips.ambiguous, max_ambiguous * r.mesh.num_faces());
}

TEST(Simplify, ClosedSurfacesKeepTopologyAndReachTargets) {
  IndexedMesh shapes[] = {test::icosphere(4), test::torus(60, 24),
                          test::noisy_sphere(4, 0.02f, 3)};
  int shape = 0;
  for (const IndexedMesh& s : shapes) {
    ++shape;
    for (SimplifyMethod method : kMethods) {
      for (uint32_t target : {2000u, 500u, 200u}) {
        SimplifyResult r = simplify(s, {.target_faces = target, .method = method});
        std::string what = "shape " + std::to_string(shape) + " " + name(method) + " -> " +
                           std::to_string(target);
        expect_invariants(s, r, what.c_str());
        EXPECT_EQ(r.faces_out, target) << what;  // even targets on closed meshes: exact
        EXPECT_EQ(r.faces_in, s.num_faces());
      }
    }
  }
}

TEST(Simplify, IrregularNoisyInputReachesTenAndOnePercent) {
  // The benchmark's noisy sphere in small (see irregular_noisy_sphere): vertex removal used to
  // stall at 84% of the faces here (the hole triangulation had to face within 90 degrees of
  // every star face's input normal, which tilt up to 80 degrees in all directions). The input
  // disagrees with its own smooth normal field on a few percent of its faces (spikes and pits
  // steeper than 90 degrees against it), so the flip count is bounded by that fraction (QEM);
  // vertex removal keeps input vertices, spikes included, and stays within twice it at 1% and
  // three times it at 10%.
  IndexedMesh s = test::irregular_noisy_sphere(5, 0.016f, 0.08f, 7);
  FlipCount own = flipped_faces(s, s, false);
  double own_fraction = double(own.flipped + own.ambiguous) / s.num_faces();
  EXPECT_GT(own_fraction, 0.01);  // the case is as noisy as meant
  for (SimplifyMethod method : kMethods)
    for (double ratio : {0.1, 0.01}) {
      SimplifyResult r = simplify(s, {.ratio = ratio, .method = method});
      std::string what = std::string(name(method)) + " ratio " + std::to_string(ratio);
      expect_topology(s, r, what.c_str());
      uint32_t target = simplify_target_faces(s.num_faces(), {.ratio = ratio});
      EXPECT_LE(r.faces_out, target + 1) << what;  // closed: an odd target stops one above
      EXPECT_GE(r.faces_out, target) << what;
      FlipCount flips = flipped_faces(s, r.mesh, false);
      double bound = method == SimplifyMethod::Qem ? own_fraction
                     : ratio > 0.05                  ? 3 * own_fraction
                                                     : 2 * own_fraction;
      EXPECT_LE(flips.flipped + flips.ambiguous, bound * r.mesh.num_faces()) << what;
    }
}

TEST(Simplify, BunnyTenAndOnePercent) {
  IndexedMesh bunny = mesh::read_mesh(std::string(CGPIPE_DATA_DIR) + "/bunny.obj");
  for (SimplifyMethod method : kMethods)
    for (double ratio : {0.5, 0.1, 0.02}) {
      SimplifyResult r = simplify(bunny, {.ratio = ratio, .method = method});
      std::string what = std::string(name(method)) + " ratio " + std::to_string(ratio);
      // Thin ears: vertex removal keeps input vertices, so at 10% and 2% a few faces span both
      // sheets of an ear (ambiguous, see flipped_faces), and at 2% (74 faces) one or two of
      // its faces fold over an ear's rim: its fold guard (region normals) cannot tell the
      // two sheets of an ear apart once a rim vertex has merged both. QEM has neither.
      bool vr_coarse = method == SimplifyMethod::VertexRemoval && ratio < 0.5;
      expect_invariants(bunny, r, what.c_str(), vr_coarse ? 0.06 : 0, vr_coarse ? 0.03 : 0);
      uint32_t target = simplify_target_faces(bunny.num_faces(), {.ratio = ratio});
      EXPECT_LE(r.faces_out, target + 1) << what;
      EXPECT_GE(r.faces_out, target) << what;
    }
}

TEST(Simplify, SameOutputForAnyThreadCount) {
  // The quadrics and costs are computed in parallel (all of them at the start, and the
  // re-evaluated ones of each pass in the batched order): the result may not depend on it.
  IndexedMesh shapes[] = {test::noisy_sphere(5, 0.02f, 9),
                          mesh::read_mesh(std::string(CGPIPE_DATA_DIR) + "/bunny.obj"),
                          test::irregular_noisy_sphere(6, 0.004f, 0.02f, 5)};
  for (const IndexedMesh& s : shapes)
    for (bool sequential : {false, true}) {
      SimplifyResult ref;
      for (int threads : {1, 2, 3}) {
        ThreadLimit limit(threads);
        SimplifyResult r = simplify(s, {.ratio = 0.1, .sequential = sequential});
        if (threads == 1) {
          ref = std::move(r);
          continue;
        }
        EXPECT_EQ(r.steps, ref.steps);
        EXPECT_EQ(r.error, ref.error);
        EXPECT_EQ(r.mesh.face_vertices, ref.mesh.face_vertices) << threads << " threads";
        EXPECT_EQ(r.mesh.positions, ref.mesh.positions) << threads << " threads";
      }
    }
}

// The same with attributes, on a mesh large enough for the batched passes and their two
// concurrent sides (97k faces, ~145k edges): a bumpy grid with a UV seam, per-vertex colours and
// a boundary, so re-classification, attribute carrying and seam constraints run on both sides.
TEST(Simplify, SameOutputForAnyThreadCountWithSeamsAndColors) {
  IndexedMesh g = test::grid(220, [](float x, float y) { return 0.05f * std::sin(17 * x) * std::cos(13 * y); }, true);
  g.colors.binding = mesh::Binding::PerVertex;
  for (const auto& p : g.positions) g.colors.values.push_back({p.x, p.y, 0.5f});
  SimplifyResult ref;
  for (int threads : {1, 2, 3}) {
    ThreadLimit limit(threads);
    SimplifyResult r = simplify(g, {.ratio = 0.1});
    if (threads == 1) {
      ASSERT_LT(r.mesh.num_faces(), g.num_faces() / 5);
      ref = std::move(r);
      continue;
    }
    EXPECT_EQ(r.steps, ref.steps) << threads << " threads";
    EXPECT_EQ(r.mesh.face_vertices, ref.mesh.face_vertices) << threads << " threads";
    EXPECT_EQ(r.mesh.positions, ref.mesh.positions) << threads << " threads";
    EXPECT_EQ(r.mesh.uvs.values, ref.mesh.uvs.values) << threads << " threads";
    EXPECT_EQ(r.mesh.uvs.indices, ref.mesh.uvs.indices) << threads << " threads";
    EXPECT_EQ(r.mesh.colors.values, ref.mesh.colors.values) << threads << " threads";
  }
}

// Simplify renumbers its input along a Morton curve before decimating (vertices by the 30-bit
// interleaved code of their cell in a 1024^3 grid over the bounding cube, ties in input order;
// faces by their first vertex's new number, ties in input order), by radix sorts that run in
// parallel on fixed chunks. With nothing to remove (ratio 1) the output is that renumbered
// input; here checked against std::stable_sort on codes interleaved bit by bit, at 1 and 2
// threads, on a mesh of several chunks (82k vertices, 164k faces); at 10%, the same output at
// 1 and 2 threads.
TEST(Simplify, RenumbersAlongTheStableMortonOrder) {
  IndexedMesh in = test::irregular_noisy_sphere(7, 0.004f, 0.02f, 5);
  const uint32_t nv = in.num_vertices(), nf = in.num_faces();
  ASSERT_GT(nv, 65536u);
  glm::vec3 lo = in.positions[0], hi = in.positions[0];
  for (const glm::vec3& p : in.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  float scale = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  std::vector<uint32_t> code(nv), order(nv), new_of(nv), face_order(nf);
  for (uint32_t v = 0; v < nv; ++v) {
    glm::vec3 g = (in.positions[v] - lo) * (1023.0f / scale);
    uint32_t cell[3];
    for (int k = 0; k < 3; ++k) cell[k] = g[k] >= 0 ? (g[k] <= 1023 ? uint32_t(g[k]) : 1023u) : 0u;
    for (int bit = 0; bit < 10; ++bit)
      for (int k = 0; k < 3; ++k) code[v] |= (cell[k] >> bit & 1u) << (3 * bit + k);
    order[v] = v;
  }
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return code[a] < code[b]; });
  for (uint32_t i = 0; i < nv; ++i) new_of[order[i]] = i;
  for (uint32_t f = 0; f < nf; ++f) face_order[f] = f;
  auto first = [&](uint32_t f) { return new_of[in.face_vertices[in.face_offsets[f]]]; };
  std::stable_sort(face_order.begin(), face_order.end(),
                   [&](uint32_t a, uint32_t b) { return first(a) < first(b); });
  std::vector<glm::vec3> positions(nv);
  std::vector<uint32_t> faces;
  for (uint32_t i = 0; i < nv; ++i) positions[i] = in.positions[order[i]];
  for (uint32_t f : face_order)
    for (uint32_t c = in.face_offsets[f]; c < in.face_offsets[f + 1]; ++c)
      faces.push_back(new_of[in.face_vertices[c]]);
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    SimplifyResult r = simplify(in, {.ratio = 1.0});
    EXPECT_EQ(r.steps, 0u);
    EXPECT_EQ(r.mesh.positions, positions) << threads << " threads";
    EXPECT_EQ(r.mesh.face_vertices, faces) << threads << " threads";
  }
  // The passes' batches on this mesh span several chunks of the parallel tile sort too.
  SimplifyResult one, two;
  {
    ThreadLimit limit(1);
    one = simplify(in, {.ratio = 0.1});
  }
  {
    ThreadLimit limit(2);
    two = simplify(in, {.ratio = 0.1});
  }
  EXPECT_EQ(one.mesh.positions, two.mesh.positions);
  EXPECT_EQ(one.mesh.face_vertices, two.mesh.face_vertices);
}

// The default order (passes of independent collapses, tile by tile along the mesh, until the
// mesh is small) against the sequential one (always the cheapest collapse): on meshes large
// enough for many tiles and passes -- a smooth open surface, the benchmark's kind of irregular
// noisy sphere, a Loop-subdivided bunny -- both keep every guarantee (the noisy sphere's flips
// bounded by its own, as in IrregularNoisyInputReachesTenAndOnePercent), and the batched result
// is as close to the input: RMS distance within 5% of the sequential one in every case. The
// Hausdorff distance is one worst point, which any change of order moves by tens of percent
// either way (here the batched one is 16% lower on the bunny at 10%, 21% higher on the wavy
// grid at 10%):
// within 10% of the sequential one on average over the cases, 40% in each.
TEST(Simplify, BatchedOrderKeepsTheGuaranteesAndTheSequentialError) {
  IndexedMesh wavy = test::grid(200, [](float x, float y) {
    return 0.1f * std::sin(7 * x) * std::cos(5 * y) + 0.02f * std::sin(31 * x * y);
  });
  IndexedMesh noisy = test::irregular_noisy_sphere(6, 0.008f, 0.04f, 3);
  IndexedMesh bunny = subdivide(mesh::read_mesh(std::string(CGPIPE_DATA_DIR) + "/bunny.obj"),
                                {.scheme = SubdivisionScheme::Loop, .levels = 3});
  FlipCount own = flipped_faces(noisy, noisy, false);
  double own_fraction = double(own.flipped + own.ambiguous) / noisy.num_faces();
  const std::pair<const char*, const IndexedMesh*> shapes[] = {
      {"wavy", &wavy}, {"noisy", &noisy}, {"bunny", &bunny}};
  double ratio_sum = 0;
  int cases = 0;
  for (auto [what, s] : shapes)
    for (double ratio : {0.1, 0.01}) {
      std::string label = std::string(what) + " ratio " + std::to_string(ratio);
      SimplifyResult batched = simplify(*s, {.ratio = ratio});
      SimplifyResult sequential = simplify(*s, {.ratio = ratio, .sequential = true});
      for (const SimplifyResult* r : {&batched, &sequential}) {
        if (s != &noisy) {
          expect_invariants(*s, *r, label.c_str());
          continue;
        }
        expect_topology(*s, *r, label.c_str());
        FlipCount flips = flipped_faces(*s, r->mesh, false);
        EXPECT_LE(flips.flipped + flips.ambiguous, own_fraction * r->mesh.num_faces()) << label;
      }
      EXPECT_EQ(batched.faces_out, sequential.faces_out) << label;
      MeshDistance db = mesh_distance(*s, batched.mesh, {.samples = 200000});
      MeshDistance ds = mesh_distance(*s, sequential.mesh, {.samples = 200000});
      std::printf("%s: batched Hausdorff %.3g RMS %.3g, sequential %.3g %.3g\n", label.c_str(),
                  db.hausdorff, db.rms, ds.hausdorff, ds.rms);
      EXPECT_LE(db.rms, 1.05 * ds.rms) << label;
      EXPECT_LE(db.hausdorff, 1.4 * ds.hausdorff) << label;
      ratio_sum += db.hausdorff / ds.hausdorff;
      ++cases;
    }
  EXPECT_LE(ratio_sum / cases, 1.1);
}

TEST(Simplify, OpenSurfacesKeepBoundaryLoopsAndOddTargets) {
  IndexedMesh wavy = test::grid(24, [](float x, float y) {
    return 0.1f * std::sin(6 * x) * std::cos(5 * y);
  });
  for (SimplifyMethod method : kMethods)
    for (uint32_t target : {601u, 151u, 37u}) {
      SimplifyResult r = simplify(wavy, {.target_faces = target, .method = method});
      std::string what = std::string(name(method)) + " -> " + std::to_string(target);
      expect_invariants(wavy, r, what.c_str());
      EXPECT_EQ(r.faces_out, target) << what;  // open: one face at a time is possible
    }
}

std::set<std::array<float, 3>> boundary_points(const IndexedMesh& m) {
  mesh::HalfEdgeMesh he = mesh::HalfEdgeMesh::from_indexed(m);
  std::set<std::array<float, 3>> s;
  for (mesh::VertexHandle v : he.vertices())
    if (he.is_boundary(v)) {
      glm::vec3 p = he.position(v);
      s.insert({p.x, p.y, p.z});
    }
  return s;
}

TEST(Simplify, KeepBoundaryKeepsTheBoundaryVertexSetExactly) {
  IndexedMesh wavy = test::grid(20, [](float x, float y) { return 0.2f * x * y; });
  auto before = boundary_points(wavy);
  for (SimplifyMethod method : kMethods) {
    SimplifyResult r =
        simplify(wavy, {.target_faces = 150, .method = method, .keep_boundary = true});
    expect_invariants(wavy, r, name(method));
    EXPECT_EQ(boundary_points(r.mesh), before) << name(method);
    EXPECT_GE(r.faces_out, 150u);
  }
}

TEST(Simplify, BoundaryKeepsItsShapeWithoutLocking) {
  // A flat square: the boundary may lose its collinear vertices but stays the square.
  IndexedMesh sq = test::grid(16);
  for (SimplifyMethod method : kMethods) {
    SimplifyResult r = simplify(sq, {.target_faces = 20, .method = method});
    expect_invariants(sq, r, name(method));
    for (auto& p : boundary_points(r.mesh)) {
      bool on_edge = std::abs(p[0]) < 1e-5 || std::abs(p[0] - 1) < 1e-5 ||
                     std::abs(p[1]) < 1e-5 || std::abs(p[1] - 1) < 1e-5;
      EXPECT_TRUE(on_edge) << name(method) << " " << p[0] << " " << p[1];
    }
    EXPECT_LT(mesh_distance(sq, r.mesh, {.samples = 20000}).hausdorff, 1e-5) << name(method);
  }
}

TEST(Simplify, PlaneGoesToTwoTrianglesExactly) {
  IndexedMesh sq = test::grid(10);
  for (SimplifyMethod method : kMethods) {
    SimplifyResult r = simplify(sq, {.target_faces = 2, .method = method});
    expect_invariants(sq, r, name(method));
    EXPECT_EQ(r.faces_out, 2u) << name(method);
    ASSERT_EQ(r.mesh.num_vertices(), 4u) << name(method);
    std::set<std::array<float, 3>> corners;
    for (auto& p : r.mesh.positions)  // the corners, up to rounding of the minimizer
      corners.insert({std::round(p.x * 1e5f) / 1e5f, std::round(p.y * 1e5f) / 1e5f,
                      std::round(p.z * 1e5f) / 1e5f});
    std::set<std::array<float, 3>> expect = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
    EXPECT_EQ(corners, expect) << name(method);
    EXPECT_LT(r.error, 1e-6) << name(method);
  }
}

TEST(Simplify, ErrorIsMonotoneInTheTarget) {
  IndexedMesh s = test::noisy_sphere(4, 0.05f, 8);
  for (SimplifyMethod method : kMethods) {
    double last_error = 1e300, last_h = 1e300;
    for (uint32_t target : {100u, 300u, 1000u, 3000u}) {
      SimplifyResult r = simplify(s, {.target_faces = target, .method = method});
      EXPECT_LE(r.error, last_error) << name(method) << " " << target;
      double h = mesh_distance(s, r.mesh, {.samples = 20000}).hausdorff;
      EXPECT_LE(h, last_h * 1.05) << name(method) << " " << target;
      last_error = r.error;
      last_h = h;
    }
  }
}

// The same for targets that stop QEM inside its batched passes (above the mesh size where the
// heap loop takes over), where the two sides of a pass run concurrently in rounds that cannot
// reach the target and the last few collapses go one at a time: the collapses for a target are
// the first ones of the sequence for any smaller target. Checked through a consequence that
// needs no access to the sequence: a vertex never collapsed into or away keeps its input
// position exactly (a moved vertex lands elsewhere), so the input positions left in the
// output for a smaller target are a subset of those for a larger one. Also: the error is
// monotone, targets are reached exactly (even on the closed sphere, odd on the open grid),
// and the output is the same at 1, 2 and 3 threads.
TEST(Simplify, BatchedPassesStopOnTheSequenceOfSmallerTargets) {
  IndexedMesh sphere = test::irregular_noisy_sphere(6, 0.004f, 0.02f, 11);  // 81920 faces
  IndexedMesh wavy = test::grid(200, [](float x, float y) {  // 80000 faces, a boundary
    return 0.1f * std::sin(7 * x) * std::cos(5 * y) + 0.02f * std::sin(31 * x * y);
  });
  struct Case {
    const char* what;
    const IndexedMesh* mesh;
    std::vector<uint32_t> targets;  // descending
  };
  const Case cases[] = {{"sphere", &sphere, {76000, 70000, 64000, 63998, 63900, 60000, 52000, 50000}},
                        {"wavy", &wavy, {75001, 69999, 64001, 63999, 63995, 60001, 52001, 50001}}};
  auto input_points = [](const IndexedMesh& in, const IndexedMesh& out) {
    std::set<std::array<float, 3>> all, left;
    for (const glm::vec3& p : in.positions) all.insert({p.x, p.y, p.z});
    for (const glm::vec3& p : out.positions)
      if (all.count({p.x, p.y, p.z})) left.insert({p.x, p.y, p.z});
    return left;
  };
  for (const Case& c : cases) {
    std::set<std::array<float, 3>> last_points;
    double last_error = 0;
    for (uint32_t target : c.targets) {
      std::string what = std::string(c.what) + " -> " + std::to_string(target);
      SimplifyResult r = simplify(*c.mesh, {.target_faces = target});
      EXPECT_EQ(r.faces_out, target) << what;
      EXPECT_GE(r.error, last_error) << what;
      std::set<std::array<float, 3>> points = input_points(*c.mesh, r.mesh);
      EXPECT_LT(points.size(), c.mesh->num_vertices()) << what;
      if (!last_points.empty()) {
        EXPECT_TRUE(std::includes(last_points.begin(), last_points.end(), points.begin(), points.end()))
            << what;
      }
      last_points = std::move(points);
      last_error = r.error;
      if (target == c.targets[3]) {
        expect_topology(*c.mesh, r, what.c_str());
        for (int threads : {1, 2, 3}) {
          ThreadLimit limit(threads);
          SimplifyResult t = simplify(*c.mesh, {.target_faces = target});
          EXPECT_EQ(t.mesh.positions, r.mesh.positions) << what << ", " << threads << " threads";
          EXPECT_EQ(t.mesh.face_vertices, r.mesh.face_vertices) << what << ", " << threads << " threads";
        }
      }
    }
  }
}

TEST(Simplify, SphereErrorShrinksAsFacesGrow) {
  IndexedMesh s = test::icosphere(5);
  for (SimplifyMethod method : kMethods) {
    double last = 1e300;
    for (uint32_t target : {80u, 320u, 1280u, 5120u}) {
      SimplifyResult r = simplify(s, {.target_faces = target, .method = method});
      double h = mesh_distance(s, r.mesh, {.samples = 20000}).hausdorff;
      EXPECT_LT(h, last) << name(method) << " " << target;
      last = h;
    }
    // A sphere of 5120 triangles approximates the unit sphere to well under 1%.
    EXPECT_LT(last, 0.01) << name(method);
  }
}

TEST(Simplify, MaxErrorBoundsEveryStep) {
  IndexedMesh s = test::noisy_sphere(4, 0.03f, 2);
  for (SimplifyMethod method : kMethods) {
    for (double e : {0.002, 0.01, 0.05}) {
      SimplifyResult r = simplify(s, {.max_error = e, .method = method});
      EXPECT_LE(r.error, e) << name(method);
      EXPECT_LT(r.faces_out, s.num_faces()) << name(method);
      expect_invariants(s, r, name(method));
    }
    // A target and a tight error: the error wins.
    SimplifyResult tight = simplify(s, {.target_faces = 50, .max_error = 1e-4, .method = method});
    EXPECT_GT(tight.faces_out, 50u);
    EXPECT_LE(tight.error, 1e-4);
  }
}

TEST(Simplify, RotatingAndTranslatingTheInputTransformsTheOutput) {
  IndexedMesh s = test::noisy_sphere(3, 0.1f, 12);
  // 90 degrees about z (exact in float) and a translation.
  auto transform = [](glm::vec3 p) { return glm::vec3(-p.y, p.x, p.z) + glm::vec3(3, -1, 2); };
  IndexedMesh t = s;
  for (auto& p : t.positions) p = transform(p);
  for (SimplifyMethod method : kMethods) {
    SimplifyResult a = simplify(s, {.target_faces = 200, .method = method});
    SimplifyResult b = simplify(t, {.target_faces = 200, .method = method});
    EXPECT_EQ(a.faces_out, b.faces_out);
    IndexedMesh at = a.mesh;
    for (auto& p : at.positions) p = transform(p);
    MeshDistance d = mesh_distance(at, b.mesh, {.samples = 20000});
    EXPECT_LT(d.hausdorff_relative(), 1e-4) << name(method);
    EXPECT_NEAR(a.error, b.error, 1e-4 * (1 + a.error)) << name(method);
  }
}

TEST(Simplify, SeamsStayAndUvsFollowTheSurface) {
  // u = x on the left chart, x + 10 on the right; v = y. After simplification every corner
  // must still see its chart's linear UV function of its position (attributes carried along
  // the flat grid stay exact) and no face may straddle the seam x = 0.5.
  IndexedMesh g = test::grid(16, nullptr, true);
  for (SimplifyMethod method : kMethods) {
    SimplifyResult r = simplify(g, {.target_faces = 40, .method = method});
    expect_invariants(g, r, name(method));
    const IndexedMesh& m = r.mesh;
    ASSERT_TRUE(m.uvs.present());
    int seam_vertices = 0;
    for (auto& p : m.positions)
      if (std::abs(p.x - 0.5f) < 1e-6f) ++seam_vertices;
    EXPECT_GE(seam_vertices, 2) << name(method);
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
      auto vs = m.face(mesh::FaceHandle(f));
      bool right = false;
      for (int k = 0; k < 3; ++k) {
        glm::vec2 uv = m.uvs.at(m.first_corner(mesh::FaceHandle(f)) + k, vs[k]);
        glm::vec3 p = m.positions[vs[k]];
        bool r_side = uv.x > 5;
        if (k == 0) right = r_side;
        EXPECT_EQ(r_side, right) << "face straddles the seam";
        EXPECT_NEAR(uv.x - (r_side ? 10.0f : 0.0f), p.x, 1e-4) << name(method);
        EXPECT_NEAR(uv.y, p.y, 1e-4) << name(method);
        glm::vec3 c = (m.positions[vs[0]] + m.positions[vs[1]] + m.positions[vs[2]]) / 3.0f;
        EXPECT_EQ(c.x > 0.5f, right) << name(method);
      }
    }
  }
}

TEST(Simplify, PerVertexAttributesAreCarried) {
  // Color = position on a flat grid: interpolation along collapsed edges keeps it exact.
  IndexedMesh g = test::grid(12);
  g.colors.binding = mesh::Binding::PerVertex;
  for (auto& p : g.positions) g.colors.values.push_back({p.x, p.y, 0.5f});
  for (SimplifyMethod method : kMethods) {
    SimplifyResult r = simplify(g, {.target_faces = 30, .method = method});
    ASSERT_EQ(r.mesh.colors.binding, mesh::Binding::PerVertex);
    for (uint32_t v = 0; v < r.mesh.num_vertices(); ++v) {
      EXPECT_NEAR(r.mesh.colors.values[v].x, r.mesh.positions[v].x, 1e-4) << name(method);
      EXPECT_NEAR(r.mesh.colors.values[v].y, r.mesh.positions[v].y, 1e-4) << name(method);
    }
  }
}

TEST(Simplify, PolygonsAreTriangulatedAndBadInputRefused) {
  IndexedMesh quad;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(1, 1, 0),
                      glm::vec3(0, 1, 0)})
    quad.positions.push_back(p);
  quad.add_face({0, 1, 2, 3});
  SimplifyResult r = simplify(quad, {.target_faces = 2});
  EXPECT_EQ(r.faces_in, 2u);
  EXPECT_EQ(r.faces_out, 2u);
  EXPECT_THROW(simplify(quad, {.ratio = 1.5}), Error);
  EXPECT_THROW(simplify(quad, {}), Error);
  EXPECT_THROW(simplify(quad, {.target_faces = 1, .max_error = -1}), Error);
  // Three triangles on one edge: refused unless repaired.
  IndexedMesh fin;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0),
                      glm::vec3(0, -1, 0), glm::vec3(0, 0, 1)})
    fin.positions.push_back(p);
  fin.add_face({0, 1, 2});
  fin.add_face({1, 0, 3});
  fin.add_face({0, 1, 4});
  EXPECT_THROW(simplify(fin, {.target_faces = 1}), Error);
  EXPECT_NO_THROW(simplify(fin, {.target_faces = 1, .repair = true}));
  // The refusal names the input's own vertices (simplify renumbers them internally).
  std::string expect, got;
  try {
    mesh::HalfEdgeMesh::from_indexed(fin);
  } catch (const Error& e) {
    expect = e.what();
  }
  try {
    simplify(fin, {.target_faces = 1});
  } catch (const Error& e) {
    got = e.what();
  }
  EXPECT_FALSE(expect.empty());
  EXPECT_EQ(got, expect);
}

}  // namespace
}  // namespace cgpipe::geometry
