// Homogeneous 3D transforms as 4x4 float matrices (column vectors, p' = M p, column-major as
// in OpenGL/GLM). Foley, van Dam et al., "Computer Graphics: Principles and Practice",
// chapter 5.6-5.8; the normal matrix after Turkowski, "Properties of Surface-Normal
// Transformations" (Graphics Gems I). Name results by frames: `world_from_object`.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <initializer_list>
#include <span>

namespace cgpipe {

using Vec3f = glm::vec3;
using Vec4f = glm::vec4;
using Mat3f = glm::mat3;
using Mat4f = glm::mat4;

namespace xform3d {

Mat4f translate(Vec3f t);
Mat4f scale(Vec3f s);
// Right-handed rotations by `degrees` (counter-clockwise looking down the axis toward the
// origin), as glRotate.
Mat4f rotate_x(float degrees);
Mat4f rotate_y(float degrees);
Mat4f rotate_z(float degrees);
// Rotation about the axis through the origin with direction `axis` (need not be unit), as
// glRotate(degrees, axis). Axes and normals come from files: a zero or non-finite one
// throws cgpipe::Error (here and in reflect).
Mat4f rotate(float degrees, Vec3f axis);
// Rotation about the axis through `point` with direction `axis`.
Mat4f rotate_about(float degrees, Vec3f axis, Vec3f point);

// Shear: each coordinate gains multiples of the other two,
// x' = x + xy·y + xz·z,  y' = y + yx·x + yz·z,  z' = z + zx·x + zy·y.
struct Shear {
  float xy = 0, xz = 0, yx = 0, yz = 0, zx = 0, zy = 0;
};
Mat4f shear(const Shear& s);

// Reflection across the plane through `point` with normal `normal` (need not be unit):
// p' = p - 2 ((p - point)·n) n for unit n.
Mat4f reflect(Vec3f point, Vec3f normal);

// Composition in SPEC.md's order: a transform list applies last-listed first, so
// compose({A, B, C}) = A * B * C and the point sees C, then B, then A.
Mat4f compose(std::span<const Mat4f> list);
inline Mat4f compose(std::initializer_list<Mat4f> list) {
  return compose(std::span<const Mat4f>(list.begin(), list.size()));
}

// True when m has a finite, non-zero determinant (computed in double).
bool is_invertible(const Mat4f& m);
// The inverse, computed in double precision; a singular or non-finite matrix throws
// cgpipe::Error ("transform is not invertible"), since such matrices come from files.
Mat4f inverse(const Mat4f& m);

// The normal matrix: the inverse transpose of the upper-left 3x3 of `m`, which maps
// object-space normals of surfaces transformed by `m` (normals stay perpendicular to
// transformed tangents). When that 3x3 is singular (a flattening scale) it returns the
// cofactor matrix instead, which still maps normals of the flattened surface to its normal
// direction; renormalize the results in either case.
Mat3f normal_matrix(const Mat4f& m);

// A point transformed (w divided out), a direction (no translation), a normal.
inline Vec3f apply_point(const Mat4f& m, Vec3f p) {
  Vec4f q = m * Vec4f(p, 1.0f);
  return Vec3f(q) / q.w;
}
inline Vec3f apply_vector(const Mat4f& m, Vec3f v) { return Vec3f(m * Vec4f(v, 0.0f)); }

}  // namespace xform3d
}  // namespace cgpipe
