// The 2D drawing file of `cgpipe draw` (SPEC.md section 4): parsing the JSON into a flat list
// of shapes (each with its composed transform) and rendering it with the raster2d algorithms,
// the window-to-viewport mapping, the clip rect and supersampling. Foley, van Dam et al.,
// chapters 3 (scan conversion, clipping, antialiasing) and 5-6 (transforms, viewing).
//
// Decisions where SPEC.md is silent:
// - Ellipses: {"ellipse": {"center": [x, y], "radii": [a, b]}, "algorithm": "midpoint"}.
// - Circles and ellipses are drawn axis-aligned by the midpoint algorithms: the center is
//   transformed, and the radii become the lengths of the transformed radius vectors (a·x̂, b·ŷ),
//   rounded floor(v + 0.5); equal radii draw a midpoint circle, otherwise a midpoint ellipse.
//   This is exact for rotations, uniform and axis-aligned scales; a rotated anisotropic
//   ellipse is drawn with its axis-aligned radii.
// - Range: line and circle pixel coordinates up to ±2^52 (4.5e15) are rasterized exactly;
//   longer lines are first clipped (Liang-Barsky, in double) to the box ±2^52; circles beyond
//   that range and ellipse radii above kMaxEllipseRadius are errors naming the shape's line.
// - The clip rect clips lines (chosen line algorithm) and single-color polygons (chosen
//   polygon algorithm) geometrically; circles, ellipses, flood fills and polygons with vertex
//   colors (whose colors belong to the unclipped polygon) are clipped per pixel center against
//   the closed rect. Flood fill never leaves the clip rect.
// - Polygons: "fill": "scanline" (the only fill), "rule": "even-odd" (default) | "nonzero";
//   "vertex_colors" on a triangle interpolate barycentrically at the pixel center, on other
//   polygons along the edges, then along each span.
// - Antialiasing: "method": "none" | "box" | "weighted" | "wu", "subsamples" N (a square,
//   default 16), "filter": "tent" (default) | "gaussian" (weighted only). box/weighted sample
//   every shape but flood fills as areas (supersample.hpp): a line is the rectangle of width 1
//   around the segment extended by 1/2 at both ends, a circle or ellipse outline the ring
//   between the radii ± 1/2; the coverage c blends old·(1 − c) + color·c. "wu" draws every
//   line with Xiaolin Wu and the other shapes unaliased. Flood fill always works on the
//   pixels drawn so far (exact color match).
// - Shape defaults: color black, line algorithm "bresenham". A shape object has exactly one
//   of the keys line, circle, ellipse, polygon, flood_fill, transform.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cgpipe/clip/line_clip.hpp"
#include "cgpipe/core/json.hpp"
#include "cgpipe/core/transform2d.hpp"
#include "cgpipe/image/image.hpp"
#include "cgpipe/raster2d/scanline_fill.hpp"
#include "cgpipe/raster2d/supersample.hpp"

namespace cgpipe::raster2d {

using Color = std::array<float, 3>;

enum class LineAlgorithm { Dda, Bresenham, Wu };
enum class LineClipAlgorithm { CohenSutherland, LiangBarsky };
enum class PolygonClipAlgorithm { SutherlandHodgman, WeilerAtherton };
enum class AaMethod { None, Box, Weighted, Wu };

struct Shape {
  enum class Kind { Line, Circle, Ellipse, Polygon, FloodFill } kind = Kind::Line;
  Mat3d world_from_shape{1.0};
  std::vector<Vec2d> points;  // line: 2 endpoints; circle/ellipse: center; polygon; seed
  Vec2d radii{0, 0};          // circle: (r, r); ellipse: (a, b)
  LineAlgorithm line_algorithm = LineAlgorithm::Bresenham;
  FillRule rule = FillRule::EvenOdd;
  Color color{0, 0, 0};
  std::vector<Color> vertex_colors;  // polygon only; empty or one per vertex
  int connectivity = 4;              // flood fill
  int line = 0;                      // line in the file, for errors
};

struct Drawing {
  int width = 0, height = 0;
  Color background{1, 1, 1};
  Vec2d window_min{0, 0}, window_max{0, 0};  // default: [0,0]-[width,height]
  std::optional<clip::Rect> clip_rect;
  LineClipAlgorithm line_clip = LineClipAlgorithm::LiangBarsky;
  PolygonClipAlgorithm polygon_clip = PolygonClipAlgorithm::SutherlandHodgman;
  AaMethod antialias = AaMethod::None;
  int subsamples = 16;
  AaFilter filter = AaFilter::Tent;
  std::vector<Shape> shapes;  // flattened in paint order
};

// Parses a drawing document; errors are cgpipe::Error with the line (no file).
Drawing parse_drawing(const json::Value& doc);
// Reads and parses a drawing file; errors carry the file and line.
Drawing read_drawing(const std::string& path);

// Renders to a linear RGB float image (row 0 = bottom). Errors carry the shape's line.
ImageF render_drawing(const Drawing& drawing);

}  // namespace cgpipe::raster2d
