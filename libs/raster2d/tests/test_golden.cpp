// Golden images of whole drawings (tests/golden/raster2d/): the SPEC.md section 4 example,
// even-odd vs nonzero stars with vertex colors, and the three antialiasing methods. Exact
// (max_abs 0) — the algorithms are integer or deterministic float.
#include <gtest/gtest.h>

#include <string>

#include "cgpipe/core/json.hpp"
#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raster2d/drawing.hpp"
#include "golden.hpp"

using namespace cgpipe;

namespace {
Image8 draw(const std::string& text) {
  return to_8bit(raster2d::render_drawing(raster2d::parse_drawing(json::parse(text))));
}

const char* kStars = R"({"width": 96, "height": 48, "shapes": [
  {"polygon": [[24,44],[10.5,3.5],[45.5,29],[2.5,29],[37.5,3.5]], "rule": "even-odd", "color": [0.9,0.5,0.1]},
  {"polygon": [[72,44],[58.5,3.5],[93.5,29],[50.5,29],[85.5,3.5]], "rule": "nonzero",
   "vertex_colors": [[1,0,0],[0,1,0],[0,0,1],[1,1,0],[0,1,1]]}]})";

std::string aa(const char* method) {
  return std::string(R"({"width": 48, "height": 48, "antialias": )") + method + R"(, "shapes": [
    {"line": [[3,5],[44,30]]}, {"line": [[5,44],[20,2.5]], "algorithm": "wu"},
    {"circle": {"center": [30,28], "radius": 12.3}, "color": [0.8,0.1,0.1]},
    {"polygon": [[26,20],[40,24],[30,36]], "color": [0.1,0.3,0.9]}]})";
}
}  // namespace

TEST(Golden, SpecExample) {
  expect_golden(draw(R"({"width": 320, "height": 240, "background": [1, 1, 1],
 "window": {"min": [0, 0], "max": [320, 240]},
 "clip": {"rect": [20, 20, 300, 220], "lines": "liang-barsky", "polygons": "sutherland-hodgman"},
 "antialias": {"method": "none", "subsamples": 4},
 "shapes": [
   {"line": [[10, 10], [200, 90]], "algorithm": "bresenham", "color": [0, 0, 0]},
   {"circle": {"center": [160, 120], "radius": 50}, "algorithm": "midpoint"},
   {"polygon": [[30, 30], [120, 40], [80, 150]], "fill": "scanline", "rule": "even-odd",
    "vertex_colors": [[1,0,0],[0,1,0],[0,0,1]]},
   {"flood_fill": {"seed": [100, 100], "color": [0, 0, 1], "connectivity": 4}},
   {"transform": [{"rotate": 30}, {"scale": [2, 1]}], "shapes": [{"line": [[60, 0], [120, 0]], "color": [1, 0, 0]}]}
 ]})"), "raster2d/spec_example");
}

TEST(Golden, StarsEvenOddNonzeroVertexColors) { expect_golden(draw(kStars), "raster2d/stars"); }

TEST(Golden, AntialiasNone) { expect_golden(draw(aa(R"({"method": "none"})")), "raster2d/aa_none"); }
TEST(Golden, AntialiasBox16) { expect_golden(draw(aa(R"({"method": "box", "subsamples": 16})")), "raster2d/aa_box16"); }
TEST(Golden, AntialiasGaussian16) {
  expect_golden(draw(aa(R"({"method": "weighted", "subsamples": 16, "filter": "gaussian"})")), "raster2d/aa_gauss16");
}
