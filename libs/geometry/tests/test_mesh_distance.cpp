// Point-triangle distance against dense sampling, the AABB tree against brute force over all
// triangles, mesh_distance against brute force and exact cases.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/geometry/aabb_tree.hpp"
#include "cgpipe/geometry/mesh_distance.hpp"
#include "test_simplify_shapes.hpp"

namespace cgpipe::geometry {
namespace {

glm::dvec3 rp(Pcg32& rng, double s) {
  return {s * (2 * rng.uniform_double() - 1), s * (2 * rng.uniform_double() - 1),
          s * (2 * rng.uniform_double() - 1)};
}

TEST(PointTriangle, MatchesDenseSamplingOfTheTriangle) {
  Pcg32 rng(3);
  for (int trial = 0; trial < 3000; ++trial) {
    glm::dvec3 a = rp(rng, 1), b = rp(rng, 1), c = rp(rng, 1);
    if (trial % 10 == 0) c = a + 0.37 * (b - a);  // degenerate: collinear
    if (trial % 17 == 0) b = a;                   // degenerate: repeated vertex
    glm::dvec3 p = rp(rng, 2);
    glm::dvec3 q = closest_point_on_triangle(p, a, b, c);
    double d = glm::length(q - p);
    // q lies on the triangle: barycentric reconstruction via sampling bound below.
    const int n = 120;
    double best = 1e300;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        glm::dvec3 s = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        best = std::min(best, glm::length(s - p));
      }
    double longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
    ASSERT_LE(d, best + 1e-12) << trial << " a " << a.x << " " << a.y << " " << a.z << " b "
                               << b.x << " " << b.y << " " << b.z << " c " << c.x << " "
                               << c.y << " " << c.z << " p " << p.x << " " << p.y << " " << p.z;                 // never worse than any sample
    ASSERT_GE(d, best - longest / n - 1e-12) << trial;   // and within the sample spacing
    // q is on the triangle (within its plane and bounds): distance from q to the samples.
    double qs = 1e300;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        glm::dvec3 s = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        qs = std::min(qs, glm::length(s - q));
      }
    ASSERT_LE(qs, longest / n + 1e-9) << trial;
  }
}

TEST(AabbTree, ClosestPointMatchesBruteForce) {
  Pcg32 rng(9);
  for (int round = 0; round < 6; ++round) {
    mesh::IndexedMesh m;
    if (round < 3) {
      m = test::noisy_sphere(round + 1, 0.2f, 100 + round);
    } else {  // a random triangle soup, with duplicates and degenerate triangles
      int nt = 50 + 200 * round;
      for (int t = 0; t < nt; ++t) {
        glm::dvec3 c = rp(rng, 3);
        for (int k = 0; k < 3; ++k) m.positions.push_back(glm::vec3(c + rp(rng, 0.3)));
        if (t % 13 == 0) m.positions.back() = m.positions[m.positions.size() - 2];
        uint32_t b = uint32_t(m.positions.size() - 3);
        m.add_face({b, b + 1, b + 2});
      }
    }
    AabbTree tree = build_aabb_tree(m);
    ASSERT_EQ(tree.num_triangles(), m.num_faces());
    for (int q = 0; q < 500; ++q) {
      glm::dvec3 p = rp(rng, 4);
      ClosestPoint cp = tree.closest_point(p);
      double brute = 1e300;
      for (uint32_t f = 0; f < m.num_faces(); ++f) {
        auto vs = m.face(mesh::FaceHandle(f));
        glm::dvec3 x = closest_point_on_triangle(p, glm::dvec3(m.positions[vs[0]]),
                                                 glm::dvec3(m.positions[vs[1]]),
                                                 glm::dvec3(m.positions[vs[2]]));
        brute = std::min(brute, glm::dot(x - p, x - p));
      }
      ASSERT_EQ(cp.distance2, brute) << round << " " << q;
      ASSERT_LT(cp.triangle, m.num_faces());
      ASSERT_NEAR(glm::dot(cp.point - p, cp.point - p), brute, 1e-12);
    }
  }
}

TEST(MeshDistance, VertexOnlyDistancesMatchBruteForce) {
  mesh::IndexedMesh a = test::noisy_sphere(2, 0.1f, 1);
  mesh::IndexedMesh b = test::noisy_sphere(1, 0.3f, 2);
  MeshDistance d = mesh_distance(a, b, {.samples = 0});
  auto brute = [](const mesh::IndexedMesh& from, const mesh::IndexedMesh& to, double& mx,
                  double& rms) {
    mx = 0;
    double s2 = 0;
    for (const glm::vec3& v : from.positions) {
      double best = 1e300;
      for (uint32_t f = 0; f < to.num_faces(); ++f) {
        auto vs = to.face(mesh::FaceHandle(f));
        glm::dvec3 x = closest_point_on_triangle(glm::dvec3(v), glm::dvec3(to.positions[vs[0]]),
                                                 glm::dvec3(to.positions[vs[1]]),
                                                 glm::dvec3(to.positions[vs[2]]));
        best = std::min(best, glm::length(x - glm::dvec3(v)));
      }
      mx = std::max(mx, best);
      s2 += best * best;
    }
    rms = std::sqrt(s2 / double(from.positions.size()));
  };
  double mab, rab, mba, rba;
  brute(a, b, mab, rab);
  brute(b, a, mba, rba);
  EXPECT_DOUBLE_EQ(d.a_to_b.max, mab);
  EXPECT_DOUBLE_EQ(d.b_to_a.max, mba);
  EXPECT_NEAR(d.a_to_b.rms, rab, 1e-12);
  EXPECT_NEAR(d.b_to_a.rms, rba, 1e-12);
  EXPECT_DOUBLE_EQ(d.hausdorff, std::max(mab, mba));
  // Dense samples add points, so the sampled maximum can only grow; and the true Hausdorff
  // distance bounds it (checked against a much denser estimate).
  MeshDistance dense = mesh_distance(a, b, {.samples = 20000});
  EXPECT_GE(dense.hausdorff, d.hausdorff);
  MeshDistance denser = mesh_distance(a, b, {.samples = 400000, .seed = 77});
  EXPECT_LE(dense.hausdorff, denser.hausdorff * 1.02);
}

TEST(MeshDistance, ParallelPlanesAreExact) {
  mesh::IndexedMesh a = test::grid(8);
  mesh::IndexedMesh b = a;
  for (auto& p : b.positions) p.z += 0.25f;
  MeshDistance d = mesh_distance(a, b, {.samples = 5000});
  EXPECT_NEAR(d.hausdorff, 0.25, 1e-6);
  EXPECT_NEAR(d.rms, 0.25, 1e-6);
  EXPECT_NEAR(d.diagonal, std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(d.hausdorff_relative(), 0.25 / std::sqrt(2.0), 1e-6);
  // Identical meshes: zero.
  MeshDistance z = mesh_distance(a, a, {.samples = 5000});
  EXPECT_LT(z.hausdorff, 1e-12);
}

TEST(MeshDistance, DeterministicForAnyThreadCountAndSeeded) {
  mesh::IndexedMesh a = test::noisy_sphere(3, 0.05f, 4), b = test::icosphere(2);
  MeshDistance d1 = mesh_distance(a, b, {.samples = 30000, .seed = 5});
  MeshDistance d2;
  {
    ThreadLimit one(1);
    d2 = mesh_distance(a, b, {.samples = 30000, .seed = 5});
  }
  EXPECT_EQ(d1.hausdorff, d2.hausdorff);
  EXPECT_EQ(d1.rms, d2.rms);
  EXPECT_EQ(d1.a_to_b.samples, 30000u + a.num_vertices());
}

TEST(MeshDistance, EmptyMeshIsAnError) {
  mesh::IndexedMesh a = test::icosphere(1), empty;
  EXPECT_THROW(mesh_distance(a, empty), Error);
}

}  // namespace
}  // namespace cgpipe::geometry
