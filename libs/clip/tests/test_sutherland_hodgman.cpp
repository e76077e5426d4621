// Sutherland-Hodgman against independent definitions: hand-worked cases (bridges, cut
// holes, pinches), the area identity area(S ∩ C) + area(S \ C) = area(S), and GEOS (the
// symmetric difference of our result and GEOS's has zero area) on thousands of seeded
// random concave subjects with holes and random convex clips on small integer grids (so
// vertices on clip edges and collinear overlapping edges are common). Every result also
// passes the brute-force validity checker and GEOS's own validity test.
#include <geos_c.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "cgpipe/clip/sutherland_hodgman.hpp"
#include "cgpipe/core/error.hpp"
#include "test_support_validity.hpp"

namespace cgpipe::clip {
namespace {

// --- GEOS as the reference -------------------------------------------------------------

class Geos {
 public:
  Geos() : h_(GEOS_init_r()) {}
  ~Geos() { GEOS_finish_r(h_); }
  Geos(const Geos&) = delete;
  Geos& operator=(const Geos&) = delete;

  struct G {
    GEOSContextHandle_t h = nullptr;
    GEOSGeometry* g = nullptr;
    G(GEOSContextHandle_t hh, GEOSGeometry* gg) : h(hh), g(gg) {}
    G(G&& o) noexcept : h(o.h), g(o.g) { o.g = nullptr; }
    ~G() {
      if (g) GEOSGeom_destroy_r(h, g);
    }
  };

  GEOSGeometry* ring(const Ring& r) {
    GEOSCoordSequence* s = GEOSCoordSeq_create_r(h_, unsigned(r.size() + 1), 2);
    for (size_t i = 0; i <= r.size(); ++i)
      GEOSCoordSeq_setXY_r(h_, s, unsigned(i), r[i % r.size()].x, r[i % r.size()].y);
    return GEOSGeom_createLinearRing_r(h_, s);
  }
  G make(const MultiPolygon& m) {
    std::vector<GEOSGeometry*> polys;
    for (const Polygon& p : m) {
      std::vector<GEOSGeometry*> holes;
      for (size_t i = 1; i < p.rings.size(); ++i) holes.push_back(ring(p.rings[i]));
      polys.push_back(GEOSGeom_createPolygon_r(h_, ring(p.rings[0]), holes.data(),
                                               unsigned(holes.size())));
    }
    return G(h_, GEOSGeom_createCollection_r(h_, GEOS_MULTIPOLYGON, polys.data(),
                                             unsigned(polys.size())));
  }
  bool valid(const G& g) { return GEOSisValid_r(h_, g.g) == 1; }
  std::string reason(const G& g) {
    char* r = GEOSisValidReason_r(h_, g.g);
    std::string s = r ? r : "";
    GEOSFree_r(h_, r);
    return s;
  }
  double area(const G& g) {
    double a = -1;
    GEOSArea_r(h_, g.g, &a);
    return a;
  }
  G op(BoolOp o, const G& a, const G& b) {
    switch (o) {
      case BoolOp::Intersection: return G(h_, GEOSIntersection_r(h_, a.g, b.g));
      case BoolOp::Difference: return G(h_, GEOSDifference_r(h_, a.g, b.g));
      default: return G(h_, GEOSUnion_r(h_, a.g, b.g));
    }
  }
  G sym_difference(const G& a, const G& b) { return G(h_, GEOSSymDifference_r(h_, a.g, b.g)); }

 private:
  GEOSContextHandle_t h_;
};

MultiPolygon one(const Ring& r) { return {Polygon{{r}}}; }

Ring square(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

std::string describe(const MultiPolygon& m) {
  std::string s = "[";
  for (const auto& p : m) {
    s += "[";
    for (const auto& r : p.rings) {
      s += "[";
      for (Vec2d q : r) s += fmt::format("[{},{}],", q.x, q.y);
      s += "],";
    }
    s += "],";
  }
  return s + "]";
}

void expect_valid(const MultiPolygon& m) {
  std::string why = test::check_validity(m);
  EXPECT_TRUE(why.empty()) << why;
}

// --- hand-worked cases -------------------------------------------------------------------

TEST(SutherlandHodgman, ConvexClipOfASquare) {
  auto r = sutherland_hodgman(one(square(0, 0, 10, 10)), square(5, 5, 15, 15));
  ASSERT_EQ(r.size(), 1u);
  ASSERT_EQ(r[0].rings.size(), 1u);
  EXPECT_EQ(r[0].rings[0], (Ring{{5, 5}, {10, 5}, {10, 10}, {5, 10}}));
  expect_valid(r);
}

TEST(SutherlandHodgman, ClipOrientationCollinearVerticesAndClosingPointDoNotMatter) {
  Ring clip = {{5, 5}, {5, 15}, {10, 15}, {15, 15}, {15, 10}, {15, 5}, {5, 5}};  // CW
  auto r = sutherland_hodgman(one(square(0, 0, 10, 10)), clip);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].rings[0], (Ring{{5, 5}, {10, 5}, {10, 10}, {5, 10}}));
  EXPECT_TRUE(is_convex(clip));
}

TEST(SutherlandHodgman, ConcaveSubjectBridgeSplitsIntoTwoPolygons) {
  // A U; the clip keeps y >= 5, cutting both arms: classic S-H returns one ring with a
  // zero-width bridge along y = 5 between the arms.
  Ring u = {{0, 0}, {10, 0}, {10, 10}, {7, 10}, {7, 3}, {3, 3}, {3, 10}, {0, 10}};
  auto r = sutherland_hodgman(one(u), square(-1, 5, 11, 12));
  ASSERT_EQ(r.size(), 2u);
  expect_valid(r);
  EXPECT_DOUBLE_EQ(area(r), 30);
  for (const auto& p : r) {
    EXPECT_EQ(p.rings.size(), 1u);
    EXPECT_EQ(p.rings[0].size(), 4u);
    EXPECT_DOUBLE_EQ(area(p), 15);
  }
}

TEST(SutherlandHodgman, HoleCutByTheClipEdgeMergesIntoTheBoundary) {
  MultiPolygon s = {Polygon{{square(0, 0, 10, 10), square(4, 4, 6, 6)}}};
  auto r = sutherland_hodgman(s, square(-1, -1, 5, 11));
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].rings.size(), 1u);  // a C shape, no hole
  EXPECT_EQ(r[0].rings[0].size(), 8u);
  EXPECT_DOUBLE_EQ(area(r), 48);
  expect_valid(r);
  // A hole the clip does not touch stays a clockwise hole.
  auto k = sutherland_hodgman(s, square(3, -1, 11, 11));
  ASSERT_EQ(k.size(), 1u);
  ASSERT_EQ(k[0].rings.size(), 2u);
  EXPECT_LT(signed_area(k[0].rings[1]), 0);
  EXPECT_DOUBLE_EQ(area(k), 66);
  expect_valid(k);
}

TEST(SutherlandHodgman, PinchAtAClipEdgeBecomesTwoPolygons) {
  // The valley vertex (5, 5) lies on the clip line y = 5.
  Ring m = {{0, 0}, {10, 0}, {10, 10}, {5, 5}, {0, 10}};
  auto r = sutherland_hodgman(one(m), square(-1, 5, 11, 11));
  ASSERT_EQ(r.size(), 2u);
  expect_valid(r);
  EXPECT_DOUBLE_EQ(area(r), 25);
  // Two arms meeting the clip edge at one vertex from the inside of a square hole.
  Ring w = {{0, 0}, {4, 0}, {4, 6}, {6, 6}, {6, 0}, {10, 0}, {10, 8}, {0, 8}};
  auto d = sutherland_hodgman(one(w), square(-1, -1, 11, 6));
  expect_valid(d);
  EXPECT_EQ(d.size(), 2u);
  EXPECT_DOUBLE_EQ(area(d), 48);
}

TEST(SutherlandHodgman, IdenticalPolygonsAndDifference) {
  Ring a = square(0, 0, 4, 4);
  auto i = sutherland_hodgman(one(a), a);
  ASSERT_EQ(i.size(), 1u);
  EXPECT_EQ(i[0].rings[0], a);
  EXPECT_TRUE(sutherland_hodgman(one(a), a, BoolOp::Difference).empty());
  auto u = sutherland_hodgman(one(a), a, BoolOp::Union);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_EQ(u[0].rings[0], a);
  // Clip inside the subject: the difference has the clip as a clockwise hole.
  auto d = sutherland_hodgman(one(square(0, 0, 10, 10)), square(2, 2, 5, 5), BoolOp::Difference);
  ASSERT_EQ(d.size(), 1u);
  ASSERT_EQ(d[0].rings.size(), 2u);
  EXPECT_EQ(d[0].rings[1].size(), 4u);
  EXPECT_LT(signed_area(d[0].rings[1]), 0);
  EXPECT_DOUBLE_EQ(area(d), 91);
  expect_valid(d);
  // Disjoint: intersection empty, difference the subject, union both.
  EXPECT_TRUE(sutherland_hodgman(one(a), square(10, 10, 12, 12)).empty());
  EXPECT_DOUBLE_EQ(area(sutherland_hodgman(one(a), square(10, 10, 12, 12), BoolOp::Difference)), 16);
  auto uu = sutherland_hodgman(one(a), square(10, 10, 12, 12), BoolOp::Union);
  EXPECT_EQ(uu.size(), 2u);
  EXPECT_DOUBLE_EQ(area(uu), 20);
  // Touching at a corner: union is two polygons meeting at a point.
  auto ut = sutherland_hodgman(one(a), square(4, 4, 6, 6), BoolOp::Union);
  EXPECT_EQ(ut.size(), 2u);
  expect_valid(ut);
}

TEST(SutherlandHodgman, RefusesNonConvexAndDegenerateClips) {
  auto message = [](const Ring& clip) {
    try {
      sutherland_hodgman(one(square(0, 0, 1, 1)), clip);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Ring l_shape = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  EXPECT_NE(message(l_shape).find("convex"), std::string::npos) << message(l_shape);
  EXPECT_FALSE(is_convex(l_shape));
  Ring star;  // a pentagram: every turn is a left turn, yet it winds twice
  for (int i = 0; i < 5; ++i)
    star.push_back({std::cos(i * 4 * M_PI / 5), std::sin(i * 4 * M_PI / 5)});
  EXPECT_NE(message(star).find("convex"), std::string::npos) << message(star);
  EXPECT_FALSE(is_convex(star));
  Ring flat = {{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  EXPECT_NE(message(flat).find("zero area"), std::string::npos) << message(flat);
  EXPECT_FALSE(is_convex(flat));
  EXPECT_NE(message({{0, 0}, {1, 0}}).find("zero area"), std::string::npos);
  EXPECT_NE(message({{0, 0}, {NAN, 0}, {1, 1}}).find("finite"), std::string::npos);
  EXPECT_TRUE(is_convex(square(0, 0, 1, 1)));
  // Collinear in decimal, not quite in binary: still convex.
  EXPECT_TRUE(is_convex({{0.1, 0.1}, {0.2, 0.2}, {0.3, 0.3}, {0.1, 0.7}}));
}

// --- random cases against GEOS ------------------------------------------------------------

// A star-shaped ring about c with `n` sorted angles and radii in [rmin, rmax], snapped to
// the integer grid.
Ring star_ring(std::mt19937_64& rng, Vec2d c, int n, double rmin, double rmax) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> ang(static_cast<size_t>(n));
  for (auto& a : ang) a = u(rng) * 2 * M_PI;
  std::sort(ang.begin(), ang.end());
  Ring r;
  for (double a : ang) {
    double rad = rmin + (rmax - rmin) * u(rng);
    r.push_back({std::round(c.x + rad * std::cos(a)), std::round(c.y + rad * std::sin(a))});
  }
  return r;
}

Ring convex_hull(std::vector<Vec2d> p, bool keep_collinear) {
  std::sort(p.begin(), p.end(), [](Vec2d a, Vec2d b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  Ring h(2 * p.size());
  size_t k = 0;
  auto bad = [&](Vec2d a, Vec2d b, Vec2d c) {
    double o = test::detail::orient(a, b, c);
    return keep_collinear ? o < 0 : o <= 0;
  };
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && bad(h[k - 2], h[k - 1], p[i])) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && bad(h[k - 2], h[k - 1], p[i])) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

struct Case {
  MultiPolygon subject;
  Ring clip;
};

Case random_case(std::mt19937_64& rng, Geos& geos) {
  for (;;) {
    Case c;
    int grid = 8 + int(rng() % 40);
    std::uniform_int_distribution<int> g(0, grid);
    int polys = 1 + int(rng() % 2);
    for (int p = 0; p < polys; ++p) {
      Vec2d ctr{double(g(rng)), double(g(rng))};
      double rmax = 2 + grid * 0.5 * std::uniform_real_distribution<double>(0.3, 1)(rng);
      Polygon poly;
      poly.rings.push_back(star_ring(rng, ctr, 3 + int(rng() % 14), rmax * 0.2, rmax));
      if (rng() % 2) poly.rings.push_back(star_ring(rng, ctr, 3 + int(rng() % 6), 1, rmax * 0.25));
      if (rng() % 2) std::reverse(poly.rings[0].begin(), poly.rings[0].end());
      c.subject.push_back(poly);
    }
    if (rng() % 3 == 0) {
      double x0 = g(rng), y0 = g(rng);
      c.clip = square(x0, y0, x0 + 1 + double(rng() % uint64_t(grid)), y0 + 1 + double(rng() % uint64_t(grid)));
    } else {
      std::vector<Vec2d> pts;
      int n = 3 + int(rng() % 10);
      for (int i = 0; i < n; ++i) pts.push_back({double(g(rng)), double(g(rng))});
      c.clip = convex_hull(pts, rng() % 2);
    }
    if (c.clip.size() < 3 || signed_area(c.clip) == 0) continue;
    if (rng() % 2) std::reverse(c.clip.begin(), c.clip.end());
    std::rotate(c.clip.begin(), c.clip.begin() + long(rng() % c.clip.size()), c.clip.end());
    // A quarter of the cases off the grid: coordinates that are not exact in binary.
    if (rng() % 4 == 0) {
      auto warp = [](Vec2d& p) { p = Vec2d(0.1 * p.x + 0.37, 0.1 * p.y - 1.3); };
      for (auto& p : c.subject)
        for (auto& r : p.rings)
          for (auto& q : r) warp(q);
      for (auto& q : c.clip) warp(q);
    }
    // Keep only subjects GEOS calls valid (snapping may have broken a ring).
    bool ok = true;
    for (auto& p : c.subject)
      for (auto& r : p.rings) ok = ok && r.size() >= 3;
    if (!ok) continue;
    auto gs = geos.make(c.subject);
    if (!geos.valid(gs)) continue;
    return c;
  }
}

TEST(SutherlandHodgman, RandomConcaveSubjectsMatchGeosAndAreValid) {
  Geos geos;
  std::mt19937_64 rng(1234);
  const int kCases = 3000;
  int nonempty = 0, multi = 0;
  for (int c = 0; c < kCases; ++c) {
    Case k = random_case(rng, geos);
    double a_subject = area(k.subject);
    auto gs = geos.make(k.subject);
    auto gc = geos.make(one(k.clip));
    MultiPolygon res[3];
    const BoolOp ops[3] = {BoolOp::Intersection, BoolOp::Difference, BoolOp::Union};
    for (int o = 0; o < 3; ++o) {
      res[o] = sutherland_hodgman(k.subject, k.clip, ops[o]);
      std::string why = test::check_validity(res[o]);
      ASSERT_TRUE(why.empty()) << "case " << c << " op " << o << ": " << why << "\nsubject "
                               << describe(k.subject) << "\nclip " << describe(one(k.clip))
                               << "\nresult " << describe(res[o]);
      auto mine = geos.make(res[o]);
      ASSERT_TRUE(geos.valid(mine)) << "case " << c << " op " << o << ": " << geos.reason(mine)
                                    << "\nsubject " << describe(k.subject) << "\nclip "
                                    << describe(one(k.clip)) << "\nresult " << describe(res[o]);
      auto ref = geos.op(ops[o], gs, gc);
      ASSERT_TRUE(ref.g);
      auto sym = geos.sym_difference(mine, ref);
      ASSERT_TRUE(sym.g);
      double scale = std::max(1.0, geos.area(ref));
      ASSERT_LT(geos.area(sym), 1e-9 * scale) << "case " << c << " op " << o;
    }
    // area(S ∩ C) + area(S \ C) = area(S); area(S ∪ C) = area(S) + area(C) - area(S ∩ C).
    ASSERT_NEAR(area(res[0]) + area(res[1]), a_subject, 1e-9 * std::max(1.0, a_subject)) << c;
    ASSERT_NEAR(area(res[2]), a_subject + std::abs(signed_area(k.clip)) - area(res[0]),
                1e-9 * std::max(1.0, a_subject)) << c;
    nonempty += !res[0].empty();
    multi += res[0].size() > 1;
  }
  // The generator exercises what it is meant to.
  EXPECT_GT(nonempty, kCases / 2);
  EXPECT_GT(multi, kCases / 50);
}

}  // namespace
}  // namespace cgpipe::clip
