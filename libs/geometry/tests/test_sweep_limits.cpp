// Sweeps and revolutions refuse absurd grids before allocating (kMaxSweepVertices = 2^24): a
// few-kilobyte sweep object asking for 10^5 samples of a 1000-point section (10^8 vertices)
// fails fast with a cgpipe::Error at the object's line; the largest accepted sizes are
// checked against the same product without building them.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/json.hpp"
#include "cgpipe/geometry/curve_file.hpp"
#include "cgpipe/geometry/sweep.hpp"

namespace {

using namespace cgpipe;
using namespace cgpipe::geometry;

std::string circle_section(int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) {
    double a = 2 * 3.14159265358979 * i / n;
    s += fmt::format("{}[{:.5f},{:.5f}]", i ? "," : "", 0.1 * std::cos(a), 0.1 * std::sin(a));
  }
  return s + "]";
}

TEST(SweepLimits, HugeSweepObjectIsRefusedWithItsLine) {
  const std::string text = fmt::format(
      "\n\n{{\"section\": {}, \"spine\": {{\"bspline\": [[0,0,0],[1,1,0],[2,0,0],[3,1,0]]}}, \"samples\": 100000}}",
      circle_section(1000));
  ASSERT_LT(text.size(), 40000u);
  try {
    sweep_from_json(json::parse(text));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("100000 spine samples by 1000 section points"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("the limit is 16777216"), std::string::npos) << e.what();
  }
  // The same section with 64 samples is an ordinary sweep (64 x 1000 vertices).
  const std::string ok = fmt::format(
      "{{\"section\": {}, \"spine\": {{\"bspline\": [[0,0,0],[1,1,0],[2,0,0],[3,1,0]]}}, \"samples\": 64}}",
      circle_section(1000));
  EXPECT_EQ(sweep_from_json(json::parse(ok)).num_vertices(), 64u * 1000u);
}

TEST(SweepLimits, DirectCallsAreCheckedToo) {
  std::vector<Point> spine_pts;
  for (int i = 0; i < 20000; ++i) spine_pts.push_back(Point(i, 0, 0));
  std::vector<glm::dvec2> section;
  for (int i = 0; i < 1000; ++i) section.push_back({std::cos(0.00628 * i), std::sin(0.00628 * i)});
  EXPECT_THROW(sweep(section, polyline_spine(spine_pts)), Error);  // 2*10^7 > 2^24
  std::vector<glm::dvec2> profile;
  for (int i = 0; i < 300; ++i) profile.push_back({1.0, double(i)});
  EXPECT_THROW(revolve(profile, {.segments = 65536}), Error);  // 300 * 65537 > 2^24
  EXPECT_EQ(revolve(profile, {.segments = 8}).num_vertices(), 300u * 8u);
}

}  // namespace
