// Weiler-Atherton polygon clipping for simple polygons with holes: intersection, union
// and difference by walking the boundaries of both polygons between their intersection
// points. Weiler & Atherton, "Hidden surface removal using polygon area sorting",
// SIGGRAPH 1977; Foley, van Dam et al., section 3.14.
#pragma once

#include "cgpipe/clip/polygon.hpp"

namespace cgpipe::clip {

// subject op clip. Inputs: simple rings in either orientation; output: valid polygons,
// outer rings CCW, holes CW (SPEC.md section 5).
MultiPolygon weiler_atherton(const MultiPolygon& subject, const MultiPolygon& clip, BoolOp op);

}  // namespace cgpipe::clip
