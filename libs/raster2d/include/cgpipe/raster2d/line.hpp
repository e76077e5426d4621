// Scan conversion of line segments: the digital differential analyzer (DDA), Bresenham's
// integer midpoint algorithm, and Xiaolin Wu's antialiased lines. Foley, van Dam et al.,
// "Computer Graphics: Principles and Practice", 3.2; Bresenham, IBM Systems J. 4(1), 1965;
// Wu, "An efficient antialiasing technique", SIGGRAPH 1991.
#pragma once

#include <cstdint>

#include "cgpipe/raster2d/raster.hpp"

namespace cgpipe::raster2d {

struct IPoint {
  int64_t x = 0, y = 0;
};

// DDA (SPEC.md section 4): steps = max(|dx|, |dy|); the points P0 + i·(P1 − P0)/steps for
// i = 0..steps, each coordinate rounded floor(v + 0.5). The minor coordinate is carried as an
// exact rational (integer part + remainder over `steps`), so it never drifts; the pixel set is
// the same for either endpoint order. Only the steps inside `bounds` are walked: the first
// visible step is computed in closed form. Endpoints |v| <= kMaxCoord.
void dda_line(IPoint p0, IPoint p1, const Bounds& bounds, PixelFn plot);

// Bresenham (SPEC.md section 4): integer only, all octants. The line is traced from its
// endpoint of smaller x (smaller y when steep, |dy| > |dx|), with d = 2·d_minor − d_major and
// a diagonal step when d >= 0, so both endpoints are drawn, a zero-length line is one pixel
// and the set does not depend on endpoint order. Equivalently, the minor offset after k major
// steps is floor((2·k·d_minor + d_major) / (2·d_major)); that closed form gives the decision
// variable at the first visible step, and the walk covers visible steps only.
void bresenham_line(IPoint p0, IPoint p1, const Bounds& bounds, PixelFn plot);

// Xiaolin Wu (SPEC.md section 4): the common textbook variant with sub-pixel endpoints. With
// x the major axis, gradient g = dy/dx (1 when dx = 0), round(v) = floor(v + 0.5):
// the endpoint columns get pixel pairs weighted rfpart(yend)·gap, fpart(yend)·gap with gaps
// 1 − fpart(x0 + 0.5) and fpart(x1 + 0.5); each column strictly between them gets the pair
// (floor(y), floor(y) + 1) weighted 1 − fpart(y) and fpart(y), y = yend0 + g·(x − xend0) — the
// vertical distance from the pixel centre to the line — computed per column, not accumulated.
// |coordinates| <= kMaxCoord; only visible columns are walked.
void wu_line(double x0, double y0, double x1, double y1, const Bounds& bounds, CoverageFn plot);

}  // namespace cgpipe::raster2d
