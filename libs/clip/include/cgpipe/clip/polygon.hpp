// 2D polygons as the clipping algorithms see them: a ring is a closed loop of points
// (no repeated closing point), a polygon is an outer ring followed by its holes, a
// multipolygon is a list of polygons (GeoJSON MultiPolygon coordinates, SPEC.md section 5).
#pragma once

#include <vector>

#include "cgpipe/core/transform2d.hpp"

namespace cgpipe::clip {

using Ring = std::vector<Vec2d>;
struct Polygon {
  std::vector<Ring> rings;  // rings[0] outer (CCW in results), rings[1..] holes (CW)
};
using MultiPolygon = std::vector<Polygon>;

enum class BoolOp { Intersection, Union, Difference };

// Twice-free signed area by the shoelace formula (positive = counter-clockwise).
double signed_area(const Ring& r);
// Area of a polygon (outer minus holes, by absolute ring areas) and of a multipolygon.
double area(const Polygon& p);
double area(const MultiPolygon& m);

}  // namespace cgpipe::clip
