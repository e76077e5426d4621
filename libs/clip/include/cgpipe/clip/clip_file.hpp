// The clip file of `cgpipe clip` (SPEC.md section 5): a JSON job of line clipping
// (Cohen-Sutherland / Liang-Barsky) or polygon clipping (Sutherland-Hodgman /
// Weiler-Atherton), read strictly (unknown keys are errors with their line), run, and
// written back as JSON.
//
// Input, lines:    {"algorithm": "cohen-sutherland"|"liang-barsky",
//                   "window": [xmin, ymin, xmax, ymax], "lines": [[[x0, y0], [x1, y1]], ...]}
// Input, polygons: {"algorithm": "sutherland-hodgman"|"weiler-atherton",
//                   "operation": "intersection"|"union"|"difference" (default intersection),
//                   "subject": POLYGONS, "clip": POLYGONS}
// POLYGONS: a list of polygons, each a list of rings (outer first, then holes), each ring a
// list of [x, y] with at least three distinct points; the closing point may be repeated or
// not. All numbers must be finite. Sutherland-Hodgman takes exactly one clip polygon of one
// ring, which must be convex.
// Output: {"lines": [[[x0, y0], [x1, y1]] or null, ...]} (one entry per input line, in order)
// or {"result": POLYGONS} with outer rings CCW, holes CW and the closing point NOT repeated.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "cgpipe/clip/line_clip.hpp"
#include "cgpipe/clip/polygon.hpp"
#include "cgpipe/core/json.hpp"

namespace cgpipe::clip {

enum class LineAlgorithm { CohenSutherland, LiangBarsky };
enum class PolygonAlgorithm { SutherlandHodgman, WeilerAtherton };

struct LineClipJob {
  LineAlgorithm algorithm = LineAlgorithm::LiangBarsky;
  Rect window{};
  std::vector<Segment> lines;
};

struct PolygonClipJob {
  PolygonAlgorithm algorithm = PolygonAlgorithm::WeilerAtherton;
  BoolOp operation = BoolOp::Intersection;
  MultiPolygon subject, clip;
  int clip_line = 0;  // line of the "clip" value, for errors found while running
};

using ClipJob = std::variant<LineClipJob, PolygonClipJob>;

// Reads a parsed clip file; errors carry the line (no file).
ClipJob parse_clip_job(const json::Value& root);
// Reads and parses a file; errors carry the file and line.
ClipJob read_clip_file(const std::string& path);

// Runs the job and returns the output document. Errors (a non-convex clip polygon for
// Sutherland-Hodgman) carry the line of the clip polygon.
json::Value run_clip_job(const ClipJob& job);

// POLYGONS as JSON (closing point not repeated).
json::Value polygons_to_json(const MultiPolygon& m);

}  // namespace cgpipe::clip
