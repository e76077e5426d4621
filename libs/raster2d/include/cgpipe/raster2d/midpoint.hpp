// Midpoint (Bresenham-style) scan conversion of circles and axis-aligned ellipses, all in
// integers. Foley, van Dam et al., "Computer Graphics: Principles and Practice", 3.3
// (MidpointCircle) and 3.4 (MidpointEllipse, after Van Aken, IEEE CG&A 4(9), 1984).
#pragma once

#include <cstdint>

#include "cgpipe/raster2d/line.hpp"
#include "cgpipe/raster2d/raster.hpp"

namespace cgpipe::raster2d {

// Midpoint circle (SPEC.md section 4): the second octant (0 <= x <= y) is traced from (0, r)
// with d = 1 − r; at each x step, d < 0 keeps y (d += 2x + 3), otherwise y −= 1
// (d += 2(x − y) + 5); the points with x <= y are mirrored 8 ways about the center. d < 0 is
// exactly "the midpoint (x + 1, y − 1/2) lies inside the circle", so y at column x is
// max{y : 4x² + (2y − 1)² < 4r²}: that closed form enters each octant arc at its first
// visible column, and arcs that cannot meet `bounds` are not walked. Radius 0 is one pixel.
// |center| <= kMaxCoord, 0 <= radius <= kMaxCoord; a radius of 1e12 finishes at once.
void midpoint_circle(IPoint center, int64_t radius, const Bounds& bounds, PixelFn plot);

// Largest radius midpoint_ellipse accepts (its decision variables are kept in __int128 and
// the walk covers a quadrant: at most ~2·(a + b) steps, a few milliseconds).
inline constexpr int64_t kMaxEllipseRadius = int64_t(1) << 22;

// Midpoint ellipse x²/a² + y²/b² = 1 about `center` (4-way symmetry), the textbook two-region
// algorithm with every decision variable scaled by 4 to stay integer. Region 1 starts at
// (0, b) with d1 = 4·F(1, b − 1/2) and steps in x, keeping y while d1 < 0 (midpoint inside),
// else y −= 1; it lasts while a²(y − 1/2) > b²(x + 1). Region 2 steps y down to 0, with
// d2 = 4·F(x + 1/2, y − 1): d2 < 0 also steps x. Ties (d = 0) step toward the outside, as in
// the circle. a = 0 or b = 0 gives the degenerate segment; a = b = 0 is one pixel.
// Quadrants whose bounding box misses `bounds` are not walked. 0 <= a, b <= kMaxEllipseRadius.
void midpoint_ellipse(IPoint center, int64_t a, int64_t b, const Bounds& bounds, PixelFn plot);

}  // namespace cgpipe::raster2d
