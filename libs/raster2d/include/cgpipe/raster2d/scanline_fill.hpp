// Scanline polygon fill with an edge table and an active edge list, even-odd or nonzero
// winding. Foley, van Dam et al., "Computer Graphics: Principles and Practice", 3.6
// (filling polygons) and 3.6.1 (horizontal edges, slivers, the top/left rule).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cgpipe/core/transform2d.hpp"
#include "cgpipe/raster2d/raster.hpp"

namespace cgpipe::raster2d {

enum class FillRule { EvenOdd, NonZero };

// Where a scanline meets an edge: at x, a fraction t of the way from vertex v0 to vertex v1
// (global vertex indices: the vertices of all rings numbered in order).
struct EdgeCrossing {
  double x = 0;
  uint32_t v0 = 0, v1 = 0;
  double t = 0;
};

// The pixel centers x_begin <= x < x_end of row y inside the polygon, between two crossings.
struct FillSpan {
  int y = 0, x_begin = 0, x_end = 0;
  EdgeCrossing left, right;
};
using FillSpanFn = FunctionRef<void(const FillSpan&)>;

// Fills the polygon bounded by `rings` (each a closed loop, no repeated closing vertex; any
// orientation; self-intersections allowed) at pixel centers (SPEC.md section 4): scanline y
// meets the edges with y_min < y <= y_max (horizontal edges add nothing), a span covers
// x_left <= x < x_right, so polygons sharing an edge never both fill a pixel and leave no gap.
// Each crossing is computed from its edge's endpoints (never advanced incrementally), and the
// span ends are decided by the exact-sign test (x − xa)(yb − ya) − (y − ya)(xb − xa) >= 0, exact
// when the coordinates are small dyadic numbers (e.g. multiples of 1/256 below 2^20).
// NonZero counts upward edges +1 and downward −1. Only rows inside `bounds` are scanned.
// Coordinates must be finite.
void scanline_fill(std::span<const std::vector<Vec2d>> rings, FillRule rule, const Bounds& bounds,
                   FillSpanFn span);

}  // namespace cgpipe::raster2d
