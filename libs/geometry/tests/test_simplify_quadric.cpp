// The quadric against its definition (sum of weighted squared plane distances) and its
// minimizer against brute-force minimization; degenerate (rank 1, 2) cases.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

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

}  // namespace
}  // namespace cgpipe::geometry
