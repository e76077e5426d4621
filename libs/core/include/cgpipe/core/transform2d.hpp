// Homogeneous 2D transforms as 3x3 matrices (column vectors, p' = M p) and the
// window-to-viewport mapping. Foley, van Dam et al., "Computer Graphics: Principles and
// Practice", chapter 5 (geometrical transformations) and 6.2 (window-to-viewport).
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace cgpipe {

using Vec2d = glm::dvec2;
using Mat3d = glm::dmat3;

namespace xform2d {

Mat3d translate(Vec2d t);
Mat3d scale(Vec2d s);
// Counter-clockwise rotation by `degrees` about the origin, or about `center`.
Mat3d rotate(double degrees);
Mat3d rotate_about(double degrees, Vec2d center);
// x' = x + shx·y, y' = y + shy·x.
Mat3d shear(double shx, double shy);
// Reflection across the line through the origin with direction `dir` (need not be unit).
Mat3d reflect(Vec2d dir);
// Maps the rectangle [wmin, wmax] onto [vmin, vmax] (axis-aligned, no shift).
Mat3d window_to_viewport(Vec2d wmin, Vec2d wmax, Vec2d vmin, Vec2d vmax);

// The point transformed (w divided out).
inline Vec2d apply(const Mat3d& m, Vec2d p) {
  glm::dvec3 q = m * glm::dvec3(p, 1.0);
  return Vec2d(q.x, q.y) / q.z;
}
// A direction transformed (no translation).
inline Vec2d apply_vector(const Mat3d& m, Vec2d v) {
  glm::dvec3 q = m * glm::dvec3(v, 0.0);
  return Vec2d(q.x, q.y);
}

}  // namespace xform2d
}  // namespace cgpipe
