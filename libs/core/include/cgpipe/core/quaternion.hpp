// Unit quaternions for rotations (Hamilton convention q = w + xi + yj + zk, v' = q v q*).
// Shoemake, "Animating Rotation with Quaternion Curves" (SIGGRAPH 1985) for slerp;
// Shepperd, "Quaternion from Rotation Matrix" (J. Guidance and Control 1978) for matrices.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace cgpipe {

// A small struct rather than glm::quat: the member order is spelled out (glm's constructor
// and storage orders differ and depend on GLM_FORCE_QUAT_DATA_WXYZ) and this header stays
// free of glm's quaternion/matrix_transform machinery.
struct Quat {
  float w = 1, x = 0, y = 0, z = 0;
};

// Rotation by `degrees` about `axis` (need not be unit), the same rotation as
// xform3d::rotate(degrees, axis). As they come from files (glTF, scenes), a zero or
// non-finite axis or quaternion throws cgpipe::Error here and in to_mat3/normalize/slerp.
Quat quat_from_axis_angle(glm::vec3 axis, float degrees);
// The rotation of a rotation matrix (the upper 3x3 of a 4x4), by Shepperd's method: the
// largest of w², x², y², z² is taken from the diagonal so no division is ill-conditioned.
// The result is unit, with w >= 0. Input slightly off orthonormal gives the nearby rotation.
Quat quat_from_matrix(const glm::mat3& r);
Quat quat_from_matrix(const glm::mat4& m);
// The rotation matrix of q (q need not be unit: the rotation of q / |q|).
glm::mat3 to_mat3(Quat q);
glm::mat4 to_mat4(Quat q);

// Hamilton product: (a * b) rotates by b, then by a.
Quat operator*(Quat a, Quat b);
inline Quat conjugate(Quat q) { return {q.w, -q.x, -q.y, -q.z}; }
inline float dot(Quat a, Quat b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }
// q / |q|.
Quat normalize(Quat q);
// v rotated by unit q (q v q*).
glm::vec3 rotate(Quat q, glm::vec3 v);

// Spherical linear interpolation from a (t = 0) to b (t = 1) along the shorter arc (b is
// negated when a·b < 0); nearly parallel inputs fall back to normalized linear
// interpolation. a and b must be unit.
Quat slerp(Quat a, Quat b, float t);

}  // namespace cgpipe
