// Weiler-Atherton on the named degenerate cases of tests/data/clip/*.json: each file gives
// subject, clip and for every operation [area, polygons, holes] worked out by hand; the
// results must also be valid (test_weiler_support.hpp), agree with GEOS and satisfy the
// area identities. Plus transformed copies (metamorphic: a grid-exact translation,
// swapped operands) and inputs that must be rejected.
#include <gtest/gtest.h>

#include <filesystem>

#include "cgpipe/clip/weiler_atherton.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/json.hpp"
#include "test_weiler_support.hpp"

namespace cgpipe::clip {
namespace {

using namespace wa_test;

MultiPolygon read_polygons(const json::Value& v) {
  MultiPolygon m;
  for (const auto& p : v.as_array()) {
    Polygon poly;
    for (const auto& r : p.as_array()) {
      Ring ring;
      for (const auto& pt : r.as_array()) {
        auto xy = json::numbers(pt, 2, 2, "point");
        ring.push_back({xy[0], xy[1]});
      }
      poly.rings.push_back(ring);
    }
    m.push_back(poly);
  }
  return m;
}

size_t holes(const MultiPolygon& m) {
  size_t h = 0;
  for (const auto& p : m) h += p.rings.size() - 1;
  return h;
}

MultiPolygon translated(const MultiPolygon& m, Vec2d t) {
  MultiPolygon r = m;
  for (auto& p : r)
    for (auto& ring : p.rings)
      for (auto& v : ring) v += t;
  return r;
}

struct Expect {
  double area;
  size_t polygons, holes;
};

void check_case(const std::string& name, const MultiPolygon& a, const MultiPolygon& b,
                const Expect (&expect)[3]) {
  const BoolOp ops[3] = {BoolOp::Intersection, BoolOp::Union, BoolOp::Difference};
  const char* op_names[3] = {"intersection", "union", "difference"};
  Geos geos;
  auto ga = geos.make(a), gb = geos.make(b);
  for (int k = 0; k < 3; ++k) {
    SCOPED_TRACE(name + " " + op_names[k]);
    MultiPolygon r = weiler_atherton(a, b, ops[k]);
    EXPECT_EQ(validity_error(r), "");
    EXPECT_NEAR(area(r), expect[k].area, 1e-9);
    EXPECT_EQ(r.size(), expect[k].polygons);
    EXPECT_EQ(holes(r), expect[k].holes);
    auto gr = geos.make(r);
    EXPECT_TRUE(geos.valid(gr)) << geos.invalid_reason(gr);
    auto gref = geos.op(ga, gb, ops[k]);
    ASSERT_TRUE(gref);
    auto sym = geos.sym_difference(gr, gref);
    ASSERT_TRUE(sym);
    EXPECT_NEAR(geos.area(sym), 0.0, 1e-9);
  }
}

std::vector<std::filesystem::path> corpus() {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(std::string(CGPIPE_DATA_DIR) + "/clip"))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(WeilerAtherton, DegenerateCorpus) {
  auto files = corpus();
  ASSERT_GE(files.size(), 15u);
  for (const auto& f : files) {
    json::Value doc = json::parse_file(f.string());
    std::string name = doc.find("name")->as_string();
    MultiPolygon a = read_polygons(*doc.find("subject")), b = read_polygons(*doc.find("clip"));
    Expect e[3];
    const char* keys[3] = {"intersection", "union", "difference"};
    for (int k = 0; k < 3; ++k) {
      auto v = json::numbers(*doc.find(keys[k]), 3, 3, keys[k]);
      e[k] = {v[0], size_t(v[1]), size_t(v[2])};
    }
    check_case(name, a, b, e);
    // The same case moved by a grid-exact offset gives the same areas and counts.
    check_case(name + " (translated)", translated(a, {1024.5, -256.25}),
               translated(b, {1024.5, -256.25}), e);
    // Swapped operands: intersection and union unchanged, difference B \ A from the areas.
    MultiPolygon ab = weiler_atherton(a, b, BoolOp::Intersection);
    MultiPolygon ba = weiler_atherton(b, a, BoolOp::Intersection);
    EXPECT_NEAR(area(ab), area(ba), 1e-9) << name;
    MultiPolygon bma = weiler_atherton(b, a, BoolOp::Difference);
    EXPECT_EQ(validity_error(bma), "") << name;
    EXPECT_NEAR(area(bma), area(b) - e[0].area, 1e-9) << name;
  }
}

TEST(WeilerAtherton, PinchesBecomeSeparatePolygonsOrHoles) {
  // A square minus a triangle touching the bottom edge: one outer ring with a hole that
  // touches it at (2, 0) - never a single ring through (2, 0) twice.
  MultiPolygon a{{{{{0, 0}, {4, 0}, {4, 4}, {0, 4}}}}};
  MultiPolygon b{{{{{2, 0}, {3, 2}, {1, 2}}}}};
  MultiPolygon d = weiler_atherton(a, b, BoolOp::Difference);
  ASSERT_EQ(d.size(), 1u);
  ASSERT_EQ(d[0].rings.size(), 2u);
  EXPECT_GT(signed_area(d[0].rings[0]), 0);
  EXPECT_LT(signed_area(d[0].rings[1]), 0);
  EXPECT_NEAR(signed_area(d[0].rings[1]), -2.0, 1e-12);
  // Two squares meeting at a corner: two polygons.
  MultiPolygon c{{{{{4, 4}, {6, 4}, {6, 6}, {4, 6}}}}};
  MultiPolygon u = weiler_atherton(a, c, BoolOp::Union);
  EXPECT_EQ(u.size(), 2u);
  EXPECT_EQ(validity_error(u), "");
}

TEST(WeilerAtherton, OutputConventions) {
  // Clockwise input with a closing point; outer CCW, no closing point, no collinear
  // leftovers from the splitting at (2, 0) and (2, 4).
  MultiPolygon a{{{{{0, 0}, {0, 4}, {4, 4}, {4, 0}, {0, 0}}}}};
  MultiPolygon b{{{{{2, -1}, {6, -1}, {6, 5}, {2, 5}}}}};
  MultiPolygon r = weiler_atherton(a, b, BoolOp::Intersection);
  ASSERT_EQ(r.size(), 1u);
  ASSERT_EQ(r[0].rings.size(), 1u);
  EXPECT_EQ(r[0].rings[0].size(), 4u);
  EXPECT_GT(signed_area(r[0].rings[0]), 0);
  EXPECT_NEAR(area(r), 8.0, 0);
}

TEST(WeilerAtherton, ExtremeCoordinatesStayExactEnough) {
  // Far from the origin and tiny, or huge: precision is relative to the bounding box.
  for (double scale : {1e-12, 1.0, 1e12}) {
    for (double offset : {0.0, 1e6}) {
      Vec2d o{offset * scale, -offset * scale};
      MultiPolygon a{{{{o + scale * Vec2d(0, 0), o + scale * Vec2d(3, 0), o + scale * Vec2d(3, 3),
                        o + scale * Vec2d(0, 3)}}}};
      MultiPolygon b{{{{o + scale * Vec2d(1, 1), o + scale * Vec2d(4, 1), o + scale * Vec2d(4, 4),
                        o + scale * Vec2d(1, 4)}}}};
      MultiPolygon r = weiler_atherton(a, b, BoolOp::Intersection);
      ASSERT_EQ(r.size(), 1u);
      // (the shoelace area is taken after moving back to the origin: at 1e6 it cancels)
      EXPECT_NEAR(area(translated(r, -o)) / (scale * scale), 4.0, 1e-6) << scale << " " << offset;
      EXPECT_EQ(validity_error(r), "");
    }
  }
}

TEST(WeilerAtherton, RejectsNonFiniteInput) {
  MultiPolygon a{{{{{0, 0}, {1, 0}, {NAN, 1}}}}};
  MultiPolygon b{{{{{0, 0}, {1, 0}, {1, 1}}}}};
  EXPECT_THROW(weiler_atherton(a, b, BoolOp::Union), Error);
  MultiPolygon c{{{{{0, 0}, {INFINITY, 0}, {1, 1}}}}};
  EXPECT_THROW(weiler_atherton(b, c, BoolOp::Intersection), Error);
}

TEST(WeilerAtherton, DegenerateRingsAreIgnored) {
  // Rings that collapse to fewer than three points or to a line carry no area.
  MultiPolygon a{{{{{0, 0}, {2, 0}, {2, 2}, {0, 2}}}}};
  MultiPolygon line{{{{{0, 0}, {1, 1}, {2, 2}}}}, {{{{5, 5}, {5, 5}}}}};
  EXPECT_NEAR(area(weiler_atherton(a, line, BoolOp::Union)), 4.0, 0);
  EXPECT_TRUE(weiler_atherton(a, line, BoolOp::Intersection).empty());
  EXPECT_NEAR(area(weiler_atherton(a, line, BoolOp::Difference)), 4.0, 0);
  EXPECT_TRUE(weiler_atherton({}, {}, BoolOp::Union).empty());
}

}  // namespace
}  // namespace cgpipe::clip
