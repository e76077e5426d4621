// Weiler-Atherton on thousands of seeded random cases: star-shaped concave polygons with
// double coordinates, and star polygons on small integer grids (which force shared
// vertices, collinear overlapping edges and vertices on edges), with holes and as
// multipolygons. Checked against independent definitions:
//   area(A n B) + area(A \ B) = area(A),  area(A u B) = area(A) + area(B) - area(A n B),
//   membership at random points = op(inside A, inside B) (even-odd on the inputs),
//   exact validity of every result (test_weiler_support.hpp) and GEOS (isValid, areas,
//   area of the symmetric difference between our result and GEOS's ~ 0).
// Tolerance: snapping moves points by at most half a grid unit per axis, the grid spacing
// being at most 2^-35 of the larger bounding-box side S, so areas may differ by about
// (perimeter of both inputs) * S * 2^-35; we allow 8x that.
#include <gtest/gtest.h>

#include "cgpipe/clip/weiler_atherton.hpp"
#include "test_weiler_support.hpp"

namespace cgpipe::clip {
namespace {

using namespace wa_test;

double bbox_side(const MultiPolygon& a, const MultiPolygon& b) {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const auto* m : {&a, &b})
    for (const auto& p : *m)
      for (const auto& r : p.rings)
        for (const auto& v : r)
          x0 = std::min(x0, v.x), x1 = std::max(x1, v.x), y0 = std::min(y0, v.y), y1 = std::max(y1, v.y);
  return std::max(x1 - x0, y1 - y0);
}

struct Stats {
  int cases = 0, points = 0;
};

// All the checks on one pair; `geos_points` random points also compared for membership.
void check_pair(const MultiPolygon& a, const MultiPolygon& b, std::mt19937_64& rng, Geos& geos,
                Stats& st, const std::string& what) {
  const double side = bbox_side(a, b);
  const double tol = 8 * (perimeter(a) + perimeter(b)) * side * std::ldexp(1.0, -35) + 1e-300;
  const BoolOp ops[3] = {BoolOp::Intersection, BoolOp::Union, BoolOp::Difference};
  MultiPolygon r[3];
  for (int k = 0; k < 3; ++k) {
    r[k] = weiler_atherton(a, b, ops[k]);
    std::string err = validity_error(r[k]);
    ASSERT_EQ(err, "") << what << " op " << k << "\nA = " << to_json(a) << "\nB = " << to_json(b)
                       << "\nresult = " << to_json(r[k]);
  }
  MultiPolygon bma = weiler_atherton(b, a, BoolOp::Difference);
  ASSERT_EQ(validity_error(bma), "") << what << "\nA = " << to_json(a) << "\nB = " << to_json(b)
                                     << "\nB \\ A = " << to_json(bma);
  const double aa = area(a), ab = area(b), ai = area(r[0]), au = area(r[1]), ad = area(r[2]);
  EXPECT_NEAR(ai + ad, aa, tol) << what;
  EXPECT_NEAR(ai + area(bma), ab, tol) << what;
  EXPECT_NEAR(au, aa + ab - ai, tol) << what;

  // Membership at random points away from every input boundary.
  double x0 = INFINITY, y0 = INFINITY;
  for (const auto* m : {&a, &b})
    for (const auto& p : *m)
      for (const auto& ring : p.rings)
        for (const auto& v : ring) x0 = std::min(x0, v.x), y0 = std::min(y0, v.y);
  std::uniform_real_distribution<double> u(0, 1);
  for (int s = 0; s < 24; ++s) {
    Vec2d q{x0 + side * u(rng), y0 + side * u(rng)};
    if (std::min(dist_to_boundary(a, q), dist_to_boundary(b, q)) < side * 1e-9) continue;
    bool in_a = contains(a, q), in_b = contains(b, q);
    bool want[3] = {in_a && in_b, in_a || in_b, in_a && !in_b};
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(contains(r[k], q), want[k]) << what << " op " << k << " at " << q.x << "," << q.y;
    ++st.points;
  }

  // GEOS: valid, same region.
  auto ga = geos.make(a), gb = geos.make(b);
  for (int k = 0; k < 3; ++k) {
    auto gr = geos.make(r[k]);
    EXPECT_TRUE(geos.valid(gr)) << what << " op " << k << ": " << geos.invalid_reason(gr);
    auto gref = geos.op(ga, gb, ops[k]);
    if (!gref) continue;  // GEOS failed on this input; nothing to compare with
    EXPECT_NEAR(area(r[k]), geos.area(gref), tol) << what << " op " << k;
    auto sym = geos.sym_difference(gr, gref);
    if (sym) {
      EXPECT_NEAR(geos.area(sym), 0.0, tol) << what << " op " << k;
    }
  }
  ++st.cases;
}

Polygon star_polygon(std::mt19937_64& rng, Vec2d c, int n, double r0, double r1, bool hole) {
  std::bernoulli_distribution coin(0.5);
  Polygon p{{star_ring(rng, c, n, r0, r1, coin(rng))}};
  if (hole) {
    // Strictly inside: radii below the distance from c to the outer ring's edges.
    double dmin = INFINITY;
    const Ring& o = p.rings[0];
    for (size_t i = 0, j = o.size() - 1; i < o.size(); j = i++) {
      Vec2d a = o[j], d = o[i] - a;
      double t = std::clamp(((c.x - a.x) * d.x + (c.y - a.y) * d.y) / (d.x * d.x + d.y * d.y), 0.0, 1.0);
      dmin = std::min(dmin, std::hypot(c.x - a.x - t * d.x, c.y - a.y - t * d.y));
    }
    p.rings.push_back(star_ring(rng, c, std::max(3, n / 3), 0.2 * dmin, 0.7 * dmin, coin(rng)));
  }
  return p;
}

TEST(WeilerAthertonRandom, StarPolygons) {
  std::mt19937_64 rng(20240611);
  Geos geos;
  Stats st;
  std::uniform_real_distribution<double> off(-0.6, 0.6);
  std::uniform_int_distribution<int> nv(3, 40);
  std::bernoulli_distribution coin(0.5);
  for (int i = 0; i < 1500; ++i) {
    bool ha = i % 3 == 0, hb = i % 5 == 0;
    MultiPolygon a{star_polygon(rng, {0, 0}, nv(rng), 0.5, 1.0, ha)};
    MultiPolygon b{star_polygon(rng, {off(rng), off(rng)}, nv(rng), 0.4, 1.0, hb)};
    if (i % 7 == 0) a.push_back(star_polygon(rng, {3, 0.2}, nv(rng), 0.3, 0.8, false));
    check_pair(a, b, rng, geos, st, "star case " + std::to_string(i));
    if (HasFatalFailure()) return;
  }
  EXPECT_EQ(st.cases, 1500);
  EXPECT_GT(st.points, 20000);
}

// Concave polygons on a 9x9 integer grid, with optional square holes and a second
// polygon; both operands drawn on the same grid so they share vertices and edges.
TEST(WeilerAthertonRandom, GridPolygonsForceDegeneracies) {
  std::mt19937_64 rng(77);
  Geos geos;
  Stats st;
  std::uniform_int_distribution<int> cd(-1, 1), nv(6, 24);  // >= 5 points for gaps < pi/2
  std::bernoulli_distribution coin(0.5);
  auto make = [&](P c, bool with_hole) {
    Polygon p{{grid_star_ring(rng, c, 4, 3, nv(rng), coin(rng))}};
    if (with_hole) {
      Ring h{{double(c.x - 1), double(c.y - 1)}, {double(c.x + 1), double(c.y - 1)},
             {double(c.x + 1), double(c.y + 1)}, {double(c.x - 1), double(c.y + 1)}};
      if (coin(rng)) std::reverse(h.begin(), h.end());
      p.rings.push_back(h);
    }
    return p;
  };
  for (int i = 0; i < 2500; ++i) {
    MultiPolygon a{make({0, 0}, i % 4 == 1)};
    MultiPolygon b{make({cd(rng), cd(rng)}, i % 6 == 2)};
    if (i % 5 == 3) b.push_back(make({10, cd(rng)}, false));  // a disjoint second member
    check_pair(a, b, rng, geos, st, "grid case " + std::to_string(i));
    if (HasFatalFailure()) return;
  }
  EXPECT_EQ(st.cases, 2500);
}

// Identical and near-identical operands: the same polygon, the same one rotated by a
// vertex (same point set, other start), and one shifted by a tiny fraction of the grid.
TEST(WeilerAthertonRandom, IdenticalAndNearlyIdentical) {
  std::mt19937_64 rng(5);
  Geos geos;
  Stats st;
  for (int i = 0; i < 300; ++i) {
    MultiPolygon a{star_polygon(rng, {0, 0}, 5 + i % 30, 0.5, 1.0, i % 2 == 0)};
    MultiPolygon b = a;
    std::rotate(b[0].rings[0].begin(), b[0].rings[0].begin() + 1, b[0].rings[0].end());
    MultiPolygon inter = weiler_atherton(a, b, BoolOp::Intersection);
    const double tol = 8 * perimeter(a) * bbox_side(a, a) * std::ldexp(1.0, -35);
    EXPECT_NEAR(area(inter), area(a), tol) << i;
    EXPECT_TRUE(weiler_atherton(a, b, BoolOp::Difference).empty()) << i;
    EXPECT_EQ(validity_error(inter), "");
    MultiPolygon c = a;
    for (auto& ring : c[0].rings)
      for (auto& v : ring) v.x += 1e-13;
    check_pair(a, c, rng, geos, st, "near-identical " + std::to_string(i));
    if (HasFatalFailure()) return;
  }
}

}  // namespace
}  // namespace cgpipe::clip
