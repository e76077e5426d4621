// The quadric against its definition (sum of weighted squared plane distances) and its
// minimizer against brute-force minimization; degenerate (rank 1, 2) cases; and against the
// truncated pseudo-inverse written out from a known eigen-decomposition, across conditions on
// both sides of the tolerance (the direct solve and the decomposition must agree with it).
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/geometry/quadric.hpp"

namespace cgpipe::geometry {
namespace {

glm::dvec3 random_unit(Pcg32& rng) {
  while (true) {
    glm::dvec3 v(2 * rng.uniform_double() - 1, 2 * rng.uniform_double() - 1,
                 2 * rng.uniform_double() - 1);
    double l = glm::length(v);
    if (l > 0.1 && l <= 1) return v / l;
  }
}
glm::dvec3 random_point(Pcg32& rng, double s) {
  return glm::dvec3(s * (2 * rng.uniform_double() - 1), s * (2 * rng.uniform_double() - 1),
                    s * (2 * rng.uniform_double() - 1));
}

struct Plane {
  glm::dvec3 n;
  double d, w;
};

TEST(Quadric, EqualsSumOfWeightedSquaredDistances) {
  Pcg32 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    int k = 1 + int(rng.uniform_int(0, 6));
    Quadric q;
    std::vector<Plane> planes;
    for (int i = 0; i < k; ++i) {
      Plane p{random_unit(rng), 4 * rng.uniform_double() - 2, 0.1 + rng.uniform_double()};
      planes.push_back(p);
      q += Quadric::from_plane(p.n, p.d, p.w);
    }
    for (int s = 0; s < 5; ++s) {
      glm::dvec3 x = random_point(rng, 3);
      double expect = 0, wsum = 0;
      for (auto& p : planes) {
        double dist = glm::dot(p.n, x) + p.d;
        expect += p.w * dist * dist;
        wsum += p.w;
      }
      ASSERT_NEAR(q.evaluate(x), expect, 1e-9 * (1 + expect));
      ASSERT_NEAR(q.rms_distance(x), std::sqrt(expect / wsum), 1e-6);
    }
  }
}

TEST(Quadric, FullRankMinimumBeatsEveryNearbyPoint) {
  Pcg32 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    Quadric q;
    for (int i = 0; i < 3 + int(rng.uniform_int(0, 5)); ++i)
      q += Quadric::from_plane(random_unit(rng), 2 * rng.uniform_double() - 1,
                               0.5 + rng.uniform_double());
    QuadricMinimum m = minimize(q, random_point(rng, 1));
    double best = q.evaluate(m.point);
    // Brute force: random probes at several scales never do better.
    for (int s = 0; s < 200; ++s) {
      double scale = std::pow(10.0, -double(s % 5));
      glm::dvec3 x = m.point + random_point(rng, scale);
      ASSERT_GE(q.evaluate(x), best - 1e-9 * (1 + best)) << trial;
    }
    // The gradient A x + b vanishes where A is well conditioned.
    if (m.rank == 3) {
      const glm::dvec3& x = m.point;
      double g0 = q.a00 * x.x + q.a01 * x.y + q.a02 * x.z + q.b0;
      double g1 = q.a01 * x.x + q.a11 * x.y + q.a12 * x.z + q.b1;
      double g2 = q.a02 * x.x + q.a12 * x.y + q.a22 * x.z + q.b2;
      ASSERT_LT(std::abs(g0) + std::abs(g1) + std::abs(g2), 1e-6);
    }
  }
}

TEST(Quadric, RankDeficientStaysNearestToReference) {
  Pcg32 rng(5);
  for (int trial = 0; trial < 1000; ++trial) {
    // Two planes: minimum set is their intersection line; expect the point of the line
    // nearest the reference. One plane: the reference projected onto it.
    glm::dvec3 n0 = random_unit(rng), n1 = random_unit(rng);
    if (std::abs(glm::dot(n0, n1)) > 0.95) continue;
    double d0 = rng.uniform_double() - 0.5, d1 = rng.uniform_double() - 0.5;
    glm::dvec3 ref = random_point(rng, 2);
    bool two = trial % 2 == 0;
    Quadric q = Quadric::from_plane(n0, d0, 1.0);
    if (two) q += Quadric::from_plane(n1, d1, 2.0);
    QuadricMinimum m = minimize(q, ref);
    EXPECT_EQ(m.rank, two ? 2 : 1);
    ASSERT_NEAR(q.evaluate(m.point), 0.0, 1e-12);
    glm::dvec3 expect;
    if (two) {
      glm::dvec3 dir = glm::normalize(glm::cross(n0, n1));
      // A point on the line: solve in the span of n0, n1.
      double c = glm::dot(n0, n1);
      double a = (-d0 + c * d1) / (1 - c * c), b = (-d1 + c * d0) / (1 - c * c);
      glm::dvec3 on = a * n0 + b * n1;
      expect = on + dir * glm::dot(ref - on, dir);
    } else {
      expect = ref - n0 * (glm::dot(n0, ref) + d0);
    }
    ASSERT_LT(glm::length(m.point - expect), 1e-9) << trial;
  }
  // No planes at all: the reference.
  QuadricMinimum z = minimize(Quadric{}, glm::dvec3(1, 2, 3));
  EXPECT_EQ(z.rank, 0);
  EXPECT_EQ(z.point, glm::dvec3(1, 2, 3));
}

TEST(Quadric, MinimizerIsTheTruncatedPseudoInverseOfAKnownSpectrum) {
  Pcg32 rng(23);
  const double tol = 1e-6;
  int direct_region = 0, truncated = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    // A = R diag(l) Rᵀ with a random orthonormal R and eigenvalue ratios from 1 down to 1e-10.
    glm::dvec3 u0 = random_unit(rng), t = random_unit(rng);
    glm::dvec3 u1 = glm::cross(u0, t);
    if (glm::length(u1) < 0.1) continue;
    u1 = glm::normalize(u1);
    glm::dvec3 u[3] = {u0, u1, glm::cross(u0, u1)};
    double scale = std::pow(10.0, 6 * rng.uniform_double() - 3);
    double l[3] = {scale, scale * std::pow(10.0, -10 * rng.uniform_double()),
                   scale * std::pow(10.0, -10 * rng.uniform_double())};
    if (trial % 4 == 0) l[2] = 0;  // exactly singular
    // Eigenvalues within a factor 2 of the cut-off may fall either way: not an expectation.
    bool ambiguous = false;
    for (double li : l) ambiguous |= li > 0.5 * tol * scale && li < 2 * tol * scale;
    if (ambiguous) continue;
    double a[3][3] = {};
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) a[i][j] += l[k] * u[k][i] * u[k][j];
    Quadric q;
    q.a00 = a[0][0], q.a01 = a[0][1], q.a02 = a[0][2], q.a11 = a[1][1], q.a12 = a[1][2],
    q.a22 = a[2][2];
    glm::dvec3 b = random_point(rng, scale), ref = random_point(rng, 2);
    q.b0 = b.x, q.b1 = b.y, q.b2 = b.z;
    // Expected: ref + sum over kept eigenpairs of (u_k · r / l_k) u_k, r = -b - A ref.
    glm::dvec3 ar(a[0][0] * ref.x + a[0][1] * ref.y + a[0][2] * ref.z,
                  a[1][0] * ref.x + a[1][1] * ref.y + a[1][2] * ref.z,
                  a[2][0] * ref.x + a[2][1] * ref.y + a[2][2] * ref.z);
    glm::dvec3 r = -b - ar, expect = ref;
    int rank = 0;
    double smallest_kept = scale;
    for (int k = 0; k < 3; ++k)
      if (l[k] > tol * scale) {
        expect += glm::dot(u[k], r) / l[k] * u[k];
        ++rank;
        smallest_kept = std::min(smallest_kept, l[k]);
      }
    (rank == 3 ? direct_region : truncated)++;
    QuadricMinimum m = minimize(q, ref, tol);
    EXPECT_EQ(m.rank, rank) << trial;
    // Rounding in A (entries ~ scale) is amplified by the condition of the kept part, and the
    // dropped eigenvalues' rounding leaks in at ~ eps · scale / smallest kept.
    double cond = scale / smallest_kept;
    double bound = 1e-12 * cond * (glm::length(expect) + glm::length(r) / smallest_kept + 1);
    ASSERT_LT(glm::length(m.point - expect), bound)
        << trial << " eigenvalues " << l[0] << " " << l[1] << " " << l[2];
  }
  EXPECT_GT(direct_region, 500);
  EXPECT_GT(truncated, 500);
}

}  // namespace
}  // namespace cgpipe::geometry
