// Line clipping against an axis-aligned, closed window: Cohen-Sutherland (outcodes) and
// Liang-Barsky (parametric). Foley, van Dam et al., section 3.12; Liang & Barsky, "A new
// concept and method for line clipping", ACM TOG 3(1), 1984.
#pragma once

#include <optional>

#include "cgpipe/core/transform2d.hpp"

namespace cgpipe::clip {

struct Rect {
  double xmin, ymin, xmax, ymax;
};
struct Segment {
  Vec2d p0, p1;
};

// The part of `s` inside `r` (closed), keeping the direction of `s`; a single touching
// point comes back as [p, p]; nullopt when the segment misses the window. A zero-length
// segment is kept ([p, p]) when p is in the window. Segments with a NaN or infinite
// coordinate, and windows that are not finite with xmin <= xmax and ymin <= ymax, give
// nullopt (they never throw: these run in per-primitive loops; file readers reject
// non-finite input with an error first). Crossings are computed from the original
// endpoints with the edge coordinate snapped onto the edge, so both algorithms return
// identical endpoints except in floating-point near-ties at a corner; coordinates up to
// the double range (1e300 and beyond) work without overflow.
std::optional<Segment> cohen_sutherland(const Segment& s, const Rect& r);
std::optional<Segment> liang_barsky(const Segment& s, const Rect& r);

}  // namespace cgpipe::clip
