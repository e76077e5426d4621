// Bounding boxes against brute force: membership of random points (on a coarse grid, so
// boundaries are hit) in unions and intersections.
#include "cgpipe/core/bbox.hpp"

#include <gtest/gtest.h>

#include "test_util.hpp"

namespace cgpipe {
namespace {

TEST(Bbox, EmptyState) {
  Bbox3f b;
  EXPECT_TRUE(b.empty());
  EXPECT_FALSE(b.contains(glm::vec3(0)));
  EXPECT_EQ(b.diagonal(), glm::vec3(0));
  EXPECT_TRUE(Bbox3f({0, 0, 0}, {1, 1, 1}).contains(b));
  EXPECT_FALSE(b.contains(Bbox3f({0, 0, 0}, {0, 0, 0})));
  b.expand(glm::vec3(1, 2, 3));
  EXPECT_FALSE(b.empty());  // a single point is a box
  EXPECT_TRUE(b.contains(glm::vec3(1, 2, 3)));
  EXPECT_EQ(b.diagonal(), glm::vec3(0));
  EXPECT_EQ(b.center(), glm::vec3(1, 2, 3));
  Bbox2d e;
  EXPECT_TRUE(unite(e, e).empty());
  EXPECT_TRUE(intersect(e, Bbox2d({0, 0}, {1, 1})).empty());
}

TEST(Bbox, CornersInAnyOrderAndMeasures) {
  Bbox2d b({4, -1}, {1, 3});
  EXPECT_EQ(b.min, glm::dvec2(1, -1));
  EXPECT_EQ(b.max, glm::dvec2(4, 3));
  EXPECT_EQ(b.diagonal(), glm::dvec2(3, 4));
  EXPECT_EQ(b.center(), glm::dvec2(2.5, 1));
  EXPECT_TRUE(b.contains(glm::dvec2(1, 3)));  // closed
  EXPECT_FALSE(b.contains(glm::dvec2(0.999, 3)));
}

Bbox2d random_box(Pcg32& rng) {
  if (rng.uniform_int(0, 9) == 0) return {};
  glm::dvec2 a(double(rng.uniform_int(-8, 8)), double(rng.uniform_int(-8, 8)));
  glm::dvec2 b(double(rng.uniform_int(-8, 8)), double(rng.uniform_int(-8, 8)));
  return {a, b};
}

TEST(Bbox, UnionAndIntersectionMatchBruteForce) {
  Pcg32 rng(41, 1);
  for (int i = 0; i < 3000; ++i) {
    Bbox2d a = random_box(rng), b = random_box(rng);
    Bbox2d u = unite(a, b), x = intersect(a, b);
    EXPECT_TRUE(u.contains(a) && u.contains(b));
    EXPECT_TRUE(a.contains(x) && b.contains(x));
    // The union is the smallest box holding both: its corners come from a or b.
    if (!u.empty()) {
      EXPECT_TRUE(u.min.x == (a.empty() ? b.min.x : b.empty() ? a.min.x : std::min(a.min.x, b.min.x)));
      EXPECT_TRUE(u.max.y == (a.empty() ? b.max.y : b.empty() ? a.max.y : std::max(a.max.y, b.max.y)));
    }
    for (int k = 0; k < 30; ++k) {
      glm::dvec2 p(0.5 * double(rng.uniform_int(-20, 20)), 0.5 * double(rng.uniform_int(-20, 20)));
      auto inside = [&](const Bbox2d& q) {
        return !q.empty() && p.x >= q.min.x && p.x <= q.max.x && p.y >= q.min.y && p.y <= q.max.y;
      };
      ASSERT_EQ(x.contains(p), inside(a) && inside(b));
      if (inside(a) || inside(b)) {
        ASSERT_TRUE(u.contains(p));
      }
      ASSERT_EQ(a.contains(p), inside(a));
    }
    // Expanding by points builds the same box as the corners.
    if (!a.empty()) {
      Bbox2d e;
      e.expand(a.max);
      e.expand(a.min);
      EXPECT_EQ(e.min, a.min);
      EXPECT_EQ(e.max, a.max);
    }
  }
  // Touching boxes meet in their common face.
  Bbox3f p({0, 0, 0}, {1, 1, 1}), q({1, 0, 0}, {2, 1, 1});
  Bbox3f pq = intersect(p, q);
  EXPECT_FALSE(pq.empty());
  EXPECT_EQ(pq.diagonal(), glm::vec3(0, 1, 1));
}

}  // namespace
}  // namespace cgpipe
