// The drawing interpreter: supersampled coverage against exact areas, window-to-viewport and
// transform order against direct calls of the algorithms, clipping, strict parsing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/json.hpp"
#include "cgpipe/raster2d/drawing.hpp"
#include "cgpipe/raster2d/line.hpp"
#include "cgpipe/raster2d/midpoint.hpp"

using namespace cgpipe;
using namespace cgpipe::raster2d;

namespace {

ImageF render(const std::string& text) { return render_drawing(parse_drawing(json::parse(text))); }

// Black pixels of an image drawn black on white.
std::vector<std::pair<int, int>> black(const ImageF& img) {
  std::vector<std::pair<int, int>> out;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      if (img.at(x, y, 0) == 0.0f) out.push_back({x, y});
  return out;
}

double overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

std::string error_of(const std::string& text) {
  try {
    render(text);
  } catch (const Error& e) {
    return std::to_string(e.line()) + ": " + e.message();
  }
  return "";
}

}  // namespace

TEST(Antialias, BoxCoverageOfARectangleIsItsExactAreaWithinOneOverN) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  for (int n : {4, 16, 64}) {
    for (int t = 0; t < 40; ++t) {
      double x0 = 3 + 10 * u(rng), x1 = 30 + 10 * u(rng), y0 = 2 + 10 * u(rng), y1 = 25 + 10 * u(rng);
      std::string d = "{\"width\": 48, \"height\": 40, \"antialias\": {\"method\": \"box\", \"subsamples\": " +
                      std::to_string(n) + "}, \"shapes\": [{\"polygon\": [[" + std::to_string(x0) + "," +
                      std::to_string(y0) + "],[" + std::to_string(x1) + "," + std::to_string(y0) + "],[" +
                      std::to_string(x1) + "," + std::to_string(y1) + "],[" + std::to_string(x0) + "," +
                      std::to_string(y1) + "]]}]}";
      // std::to_string keeps 6 decimals: recompute the rectangle from the text's values.
      auto v = json::parse(d).find("shapes")->as_array()[0].find("polygon")->as_array();
      x0 = v[0].as_array()[0].as_number(), y0 = v[0].as_array()[1].as_number();
      x1 = v[2].as_array()[0].as_number(), y1 = v[2].as_array()[1].as_number();
      ImageF img = render(d);
      for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 48; ++x) {
          double ox = overlap(x - 0.5, x + 0.5, x0, x1), oy = overlap(y - 0.5, y + 0.5, y0, y1);
          double area = ox * oy, cov = 1.0 - img.at(x, y, 0);
          bool edge_only = (ox == 1.0) || (oy == 1.0) || area == 0;
          // A pixel cut by one edge: the N-rooks samples resolve it to 1/(2N); a corner
          // pixel (two cuts) only to 1/s (no N-point set does much better for all corners).
          double tol = edge_only ? 0.5 / n + 1e-6 : 1.0 / std::sqrt(double(n)) + 1e-6;
          ASSERT_NEAR(cov, area, tol) << "n=" << n << " pixel " << x << "," << y;
        }
    }
  }
}

TEST(Antialias, WeightedFiltersAreNormalizedAndSmooth) {
  for (const char* f : {"tent", "gaussian"}) {
    std::string d = std::string("{\"width\": 30, \"height\": 30, \"antialias\": {\"method\": \"weighted\", "
                                "\"subsamples\": 16, \"filter\": \"") + f +
                    "\"}, \"shapes\": [{\"polygon\": [[-5,-5],[15,-5],[15,35],[-5,35]]}]}";
    ImageF img = render(d);
    // Deep inside the half-plane x < 15 coverage is 1, far outside 0, and it falls
    // monotonically across the edge.
    EXPECT_NEAR(img.at(5, 15, 0), 0.0f, 1e-6);
    EXPECT_NEAR(img.at(25, 15, 0), 1.0f, 1e-6);
    for (int x = 5; x < 25; ++x) EXPECT_LE(img.at(x, 15, 0), img.at(x + 1, 15, 0) + 1e-6);
    // The edge x = 15 passes through pixel 15's center: coverage 1/2 by symmetry.
    EXPECT_NEAR(img.at(15, 15, 0), 0.5f, 1e-5);
  }
}

TEST(Drawing, WindowToViewportAndTransformOrder) {
  // Window [0,0]-[50,40] on a 100x80 image doubles coordinates; the group scales x by 2
  // first, then translates by (10, 0) (last-listed first): (1, 5) -> (12, 5) -> (24, 10).
  ImageF img = render(R"({"width": 100, "height": 80, "window": {"min": [0, 0], "max": [50, 40]},
    "shapes": [{"transform": [{"translate": [10, 0]}, {"scale": [2, 1]}],
                "shapes": [{"line": [[1, 5], [1, 5]]}]}]})");
  EXPECT_EQ(black(img), (std::vector<std::pair<int, int>>{{24, 10}}));
  // Nested groups compose: rotate 90 about the origin inside a translate.
  img = render(R"({"width": 40, "height": 40, "shapes": [{"transform": [{"translate": [20, 5]}],
    "shapes": [{"transform": [{"rotate": 90}], "shapes": [{"line": [[3, 0], [3, 0]]}]}]}]})");
  EXPECT_EQ(black(img), (std::vector<std::pair<int, int>>{{20, 8}}));
}

TEST(Drawing, LinesAndCirclesMatchTheAlgorithms) {
  ImageF img = render(R"({"width": 64, "height": 48, "shapes": [
    {"line": [[-300.4, -100.6], [200.2, 90.5]], "algorithm": "dda"}]})");
  std::vector<std::pair<int, int>> want;
  dda_line({-300, -101}, {200, 91}, Bounds::image(64, 48), [&](int x, int y) { want.push_back({x, y}); });
  std::sort(want.begin(), want.end(), [](auto a, auto b) { return a.second != b.second ? a.second < b.second : a.first < b.first; });
  EXPECT_EQ(black(img), want);
  img = render(R"({"width": 64, "height": 48, "shapes": [{"circle": {"center": [30, 20], "radius": 1e12}},
    {"circle": {"center": [30, 20], "radius": 15.5}}]})");
  want.clear();
  midpoint_circle({30, 20}, 16, Bounds::image(64, 48), [&](int x, int y) { want.push_back({x, y}); });
  std::sort(want.begin(), want.end(), [](auto a, auto b) { return a.second != b.second ? a.second < b.second : a.first < b.first; });
  EXPECT_EQ(black(img), want);
}

TEST(Drawing, ClipRectClipsLinesGeometricallyAndCirclesPerPixel) {
  for (const char* alg : {"cohen-sutherland", "liang-barsky"}) {
    // Horizontal line y = 10 from x = 0 to 60, clipped to x in [10.3, 40.6]: pixels 10..41
    // after rounding the clipped endpoints floor(v + 0.5).
    ImageF img = render(std::string(R"({"width": 64, "height": 48, "clip": {"rect": [10.3, 5, 40.6, 30], "lines": ")") +
                        alg + R"("}, "shapes": [{"line": [[0, 10], [60, 10]]}, {"circle": {"center": [40, 20], "radius": 8}}]})");
    for (auto [x, y] : black(img)) {
      EXPECT_GE(x, 10);
      EXPECT_LE(x, 41);
      if (y != 10) {
        EXPECT_LE(x, 40);  // circle pixels: centers inside the closed rect
      }
    }
    int row = 0;
    for (auto [x, y] : black(img)) row += y == 10;
    EXPECT_GE(row, 32);
  }
}

TEST(Drawing, ClippedPolygonFillsOnlyInsideTheRect) {
  for (const char* alg : {"sutherland-hodgman", "weiler-atherton"}) {
    ImageF img = render(std::string(R"({"width": 40, "height": 40, "clip": {"rect": [10, 10, 25, 30], "polygons": ")") +
                        alg + R"("}, "shapes": [{"polygon": [[0, 0], [39, 0], [39, 39], [0, 39]]}]})");
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 40; ++x) {
        // The clipped square [10,25]x[10,30] filled with the top-left rule.
        bool want = x >= 10 && x < 25 && y > 10 && y <= 30;
        EXPECT_EQ(img.at(x, y, 0) == 0.0f, want) << alg << " " << x << "," << y;
      }
  }
}

TEST(Drawing, VertexColorsAreBarycentricOnTriangles) {
  ImageF img = render(R"({"width": 40, "height": 40, "shapes": [{"polygon": [[0, 0], [30, 0], [0, 30]],
    "vertex_colors": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}]})");
  // At pixel (6, 9): barycentrics (1 − 0.2 − 0.3, 0.2, 0.3).
  EXPECT_NEAR(img.at(6, 9, 0), 0.5f, 1e-6);
  EXPECT_NEAR(img.at(6, 9, 1), 0.2f, 1e-6);
  EXPECT_NEAR(img.at(6, 9, 2), 0.3f, 1e-6);
}

TEST(Drawing, StrictParsingNamesKeyAndLine) {
  std::string e = error_of("{\"width\": 10, \"height\": 10,\n\"shapes\": [\n{\"line\": [[0,0],[1,1]],\n \"colr\": [1,1,1]}]}");
  EXPECT_EQ(e.rfind("4:", 0), 0u) << e;
  EXPECT_NE(e.find("colr"), std::string::npos) << e;
  EXPECT_NE(error_of(R"({"width": 10, "height": 10, "bogus": 1})").find("bogus"), std::string::npos);
  EXPECT_NE(error_of(R"({"width": 70000, "height": 70000})"), "");
  EXPECT_NE(error_of(R"({"width": 10, "height": 10, "shapes": [{"line": [[0,0],[1,1]], "circle": {"center": [0,0], "radius": 1}}]})"), "");
  EXPECT_NE(error_of(R"({"width": 10, "height": 10, "shapes": [{"polygon": [[0,0],[1,1],[2,0]], "vertex_colors": [[1,1,1]]}]})"), "");
  EXPECT_NE(error_of(R"({"width": 10, "height": 10, "shapes": [{"flood_fill": {"seed": [1,1], "connectivity": 6}}]})"), "");
  EXPECT_NE(error_of(R"({"width": 10, "height": 10, "shapes": [{"transform": [{"scale": [1e300, 1e300]}, {"scale": [1e300, 1]}], "shapes": [{"line": [[1,1],[2,2]]}]}]})"), "");
  EXPECT_EQ(error_of(R"({"width": 10, "height": 10, "shapes": [{"line": [[-1e15, 3], [1e15, 4]]}]})"), "");
}
