// Sutherland-Hodgman polygon clipping: the subject passes through a pipeline of one
// independent half-plane clipper per edge of a convex clip polygon. Sutherland & Hodgman,
// "Reentrant polygon clipping", CACM 17(1), 1974.
#pragma once

#include "cgpipe/clip/polygon.hpp"

namespace cgpipe::clip {

// True when the ring is convex (either orientation; collinear vertices allowed).
bool is_convex(const Ring& r);

// subject op convex_clip. The clip ring may be in either orientation, with a repeated
// closing point and collinear vertices (collinear to within 1e-12 relative); a non-convex
// ring throws cgpipe::Error naming "convex", a zero-area one an Error saying so.
// Intersection is the classic pipeline; difference is the union of the pieces
// subject ∩ outside(edge i) ∩ inside(edges 0..i-1), union is (subject \ clip) ∪ clip, all
// through the same half-plane stage. The subject: any valid multipolygon (concave, holes,
// touching holes), rings in either orientation (outer = first ring of each polygon).
// Guaranteed for such a subject: outer rings CCW, holes CW, no repeated or closing point,
// no zero-area ring, no collinear vertex except where a ring touches another ring there;
// zero-width "bridges" along clip edges and holes cut by the clip become proper boundaries
// (a pinch becomes two polygons or a hole touching its outer ring); each hole belongs to
// the smallest outer ring containing it. Vertices within a few ulps of the largest
// coordinate of a clip line count as on it. Overlapping subject polygons or
// self-crossing subject rings give the right signed area but no validity guarantee.
MultiPolygon sutherland_hodgman(const MultiPolygon& subject, const Ring& convex_clip,
                                BoolOp op = BoolOp::Intersection);

}  // namespace cgpipe::clip
