// Clipping of triangles in homogeneous clip space, before the perspective divide
// (Sutherland & Hodgman 1974 applied to 4D points; Blinn & Newell, "Clipping using
// homogeneous coordinates", SIGGRAPH 1978). The near and far planes are clipped exactly
// (-w <= z <= w), so triangles reaching behind the eye project correctly; the sides are
// clipped against a guard band |x|, |y| <= g·w far outside the screen, which keeps window
// coordinates inside the fixed-point range of the rasterizer while nearly every triangle
// crossing the screen edge is left unclipped (the rasterizer's screen bounds do the rest).
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace cgpipe::raster {

// A clipped polygon has at most 3 + 6 vertices (one more per plane).
inline constexpr int kMaxClippedVertices = 9;

// The view-volume planes as distances d(p) = dot(plane, p) >= 0 inside.
struct ClipVolume {
  float guard_x = 1;  // clip against |x| <= guard_x·w (>= 1)
  float guard_y = 1;
};

struct ClippedVertex {
  glm::vec4 clip;  // clip-space position
  glm::vec3 bary;  // weights of the input triangle's three vertices (sum 1)
};

// Outcode bits of one clip-space point (0 = inside every plane; NaN counts as outside).
unsigned clip_outcode(const glm::vec4& p, const ClipVolume& vol);

// Clips triangle `tri` against the volume; writes the polygon (in order, same winding) to
// `out` and returns its vertex count (0 when nothing is left, else 3..9). Intersections on
// an edge are computed from the edge's endpoints in a canonical order, so triangles
// sharing an edge get bit-identical new vertices (no cracks after clipping).
int clip_triangle(const glm::vec4 tri[3], const ClipVolume& vol, ClippedVertex out[kMaxClippedVertices]);

}  // namespace cgpipe::raster
