// Sutherland-Hodgman polygon clipping: the subject passes through a pipeline of one
// independent half-plane clipper per edge of a convex clip polygon. Sutherland & Hodgman,
// "Reentrant polygon clipping", CACM 17(1), 1974.
#pragma once

#include "cgpipe/clip/polygon.hpp"

namespace cgpipe::clip {

// True when the ring is convex (either orientation; collinear vertices allowed).
bool is_convex(const Ring& r);

// subject op convex_clip; throws cgpipe::Error naming "convex" when the clip ring is not
// convex. Result rings follow the output conventions of SPEC.md section 5.
MultiPolygon sutherland_hodgman(const MultiPolygon& subject, const Ring& convex_clip,
                                BoolOp op = BoolOp::Intersection);

}  // namespace cgpipe::clip
