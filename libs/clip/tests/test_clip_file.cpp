// The clip file format (SPEC.md section 5): parsing with line-numbered errors, running,
// and the output document, checked against hand-computed values.
#include <gtest/gtest.h>

#include <string>

#include "cgpipe/clip/clip_file.hpp"
#include "cgpipe/core/error.hpp"

namespace cgpipe::clip {
namespace {

json::Value run(const std::string& text) { return run_clip_job(parse_clip_job(json::parse(text))); }

// The error line and message for a bad document.
std::pair<int, std::string> error_of(const std::string& text) {
  try {
    run(text);
  } catch (const Error& e) {
    return {e.line(), e.what()};
  }
  return {-1, "no error"};
}

TEST(ClipFile, LinesOutputOnePerInputWithNullForMisses) {
  for (const char* algo : {"cohen-sutherland", "liang-barsky"}) {
    auto out = run(std::string(R"({"algorithm": ")") + algo + R"(", "window": [0, 0, 10, 10],
      "lines": [[[-5, 5], [15, 5]], [[20, 20], [30, 30]], [[-1, 9], [1, 11]], [[3, 3], [3, 3]]]})");
    EXPECT_EQ(out.dump(),
              R"({"lines":[[[0,5],[10,5]],null,[[0,10],[0,10]],[[3,3],[3,3]]]})") << algo;
  }
}

TEST(ClipFile, PolygonsOutputWithoutClosingPoint) {
  // Closing point given on the subject, not on the clip: both accepted.
  auto out = run(R"({"algorithm": "sutherland-hodgman", "operation": "intersection",
    "subject": [[[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]]],
    "clip": [[[[5, 5], [15, 5], [15, 15], [5, 15]]]]})");
  EXPECT_EQ(out.dump(), R"({"result":[[[[5,5],[10,5],[10,10],[5,10]]]]})");
  // Default operation is intersection; a CW subject comes out CCW.
  auto d = run(R"({"algorithm": "sutherland-hodgman",
    "subject": [[[[0, 10], [10, 10], [10, 0], [0, 0]]]], "clip": [[[[5, 5], [15, 5], [15, 15], [5, 15]]]]})");
  EXPECT_EQ(d.dump(), out.dump());
}

TEST(ClipFile, ErrorsNameTheLine) {
  auto e = error_of("{\"algorithm\": \"liang-barsky\",\n \"window\": [0, 0, 1, 1],\n \"lines\": [],\n \"colour\": 1}");
  EXPECT_EQ(e.first, 4);
  EXPECT_NE(e.second.find("colour"), std::string::npos) << e.second;
  e = error_of("{\"algorithm\": \"sutherland-hodgman\",\n \"subject\": [[[[0,0],[1,0],[1,1]]]],\n \"clip\": [[[[0,0],[2,0],[1,1],[2,2],[0,2]]]]}");
  EXPECT_EQ(e.first, 3);
  EXPECT_NE(e.second.find("convex"), std::string::npos) << e.second;
  e = error_of("{\"algorithm\": \"sutherland-hodgman\",\n \"subject\": [[[[0,0],[1,0],[0,0]]]],\n \"clip\": [[[[0,0],[2,0],[0,2]]]]}");
  EXPECT_EQ(e.first, 2);  // fewer than 3 distinct points
  e = error_of("{\"algorithm\": \"weiler-atherton\",\n \"subject\": [[[0,0],[1,0],[0,1]]],\n \"clip\": []}");
  EXPECT_EQ(e.first, 2);  // wrong nesting: a polygon given where a list of polygons belongs
  e = error_of("{\"algorithm\": \"liang-barsky\",\n \"window\": [0, 0, 1, 1],\n \"lines\": [[[0, 0], [1, 1e999]]]}");
  EXPECT_EQ(e.first, 3);  // non-finite
  e = error_of("{\"algorithm\": \"liang-barsky\",\n \"window\": [2, 0, 1, 1],\n \"lines\": []}");
  EXPECT_EQ(e.first, 2);
  e = error_of("{\"algorithm\": \"bresenham\"}");
  EXPECT_EQ(e.first, 1);
  e = error_of("{\"window\": [0, 0, 1, 1]}");
  EXPECT_NE(e.second.find("algorithm"), std::string::npos) << e.second;
  e = error_of("{\"algorithm\": \"sutherland-hodgman\",\n \"subject\": [],\n \"clip\": [[[[0,0],[2,0],[0,2]]], [[[5,5],[6,5],[5,6]]]]}");
  EXPECT_EQ(e.first, 3);
  EXPECT_NE(e.second.find("convex"), std::string::npos);
}

}  // namespace
}  // namespace cgpipe::clip
