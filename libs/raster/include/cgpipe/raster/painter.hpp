// The painter's algorithm (depth-sort visibility; Newell, Newell & Sancha 1972, in its
// simple form as in Foley et al., CGPP 2nd ed., 15.5): triangles sorted by their farthest
// eye-space depth and drawn back to front with no depth test, later over earlier.
//
// Where it fails (the image differs from the z-buffer's):
// - cyclic overlap: three or more triangles each partly in front of the next (no order is
//   right); also two triangles that pierce each other;
// - a long triangle reaching far behind a small one that is nevertheless behind it (sorting by
//   the farthest point puts the long one first, though it is in front): any depth-sort key
//   fails for some pair whose depth ranges overlap, which Newell's extra tests (and splitting)
//   resolve and this simple version does not;
// - it overdraws everything (no early rejection), and ties keep the scene's order.
// Without overlapping depth ranges among overlapping triangles it agrees with the z-buffer.
#pragma once

#include <glm/mat4x4.hpp>

#include <vector>

#include "cgpipe/raster/pipeline.hpp"

namespace cgpipe::raster {

// Every triangle of the scene, sorted by decreasing farthest eye depth max_i(-z_view,i)
// (stable: equal keys keep the scene's order).
std::vector<DrawPrimitive> painter_order(const RasterScene& scene, const glm::mat4& view_from_world);

}  // namespace cgpipe::raster
