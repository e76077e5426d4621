#include "cgpipe/core/quaternion.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "cgpipe/core/error.hpp"

namespace cgpipe {

namespace {
// Everything is computed in double and rounded once at the end.
struct Quatd {
  double w, x, y, z;
};
Quat to_float(const Quatd& q) { return {float(q.w), float(q.x), float(q.y), float(q.z)}; }
Quatd unit(Quatd q) {
  double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(n > 0 && std::isfinite(n))) fail("quaternion must be non-zero and finite");
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}
}  // namespace

Quat quat_from_axis_angle(glm::vec3 axis, float degrees) {
  glm::dvec3 a(axis);
  double len = glm::length(a);
  if (!(len > 0 && std::isfinite(len))) fail("rotation axis must be non-zero and finite");
  double half = double(degrees) * (std::numbers::pi / 360.0);
  double s = std::sin(half) / len;
  return to_float({std::cos(half), a.x * s, a.y * s, a.z * s});
}

Quat quat_from_matrix(const glm::mat3& r) {
  // m(i, j) is row i, column j (glm indexes [column][row]).
  auto m = [&](int i, int j) { return double(r[j][i]); };
  double tr = m(0, 0) + m(1, 1) + m(2, 2);
  // Shepperd: 4w² = 1 + tr, 4x² = 1 + m00 - m11 - m22, and so on; take the largest, then
  // the others from the off-diagonal sums and differences divided by it.
  Quatd q;
  if (tr >= m(0, 0) && tr >= m(1, 1) && tr >= m(2, 2)) {
    double s = 2 * std::sqrt(1 + tr);  // 4w
    q = {s / 4, (m(2, 1) - m(1, 2)) / s, (m(0, 2) - m(2, 0)) / s, (m(1, 0) - m(0, 1)) / s};
  } else if (m(0, 0) >= m(1, 1) && m(0, 0) >= m(2, 2)) {
    double s = 2 * std::sqrt(1 + m(0, 0) - m(1, 1) - m(2, 2));  // 4x
    q = {(m(2, 1) - m(1, 2)) / s, s / 4, (m(0, 1) + m(1, 0)) / s, (m(0, 2) + m(2, 0)) / s};
  } else if (m(1, 1) >= m(2, 2)) {
    double s = 2 * std::sqrt(1 - m(0, 0) + m(1, 1) - m(2, 2));  // 4y
    q = {(m(0, 2) - m(2, 0)) / s, (m(0, 1) + m(1, 0)) / s, s / 4, (m(1, 2) + m(2, 1)) / s};
  } else {
    double s = 2 * std::sqrt(1 - m(0, 0) - m(1, 1) + m(2, 2));  // 4z
    q = {(m(1, 0) - m(0, 1)) / s, (m(0, 2) + m(2, 0)) / s, (m(1, 2) + m(2, 1)) / s, s / 4};
  }
  if (q.w < 0) q = {-q.w, -q.x, -q.y, -q.z};
  return to_float(unit(q));
}

Quat quat_from_matrix(const glm::mat4& m) { return quat_from_matrix(glm::mat3(m)); }

glm::mat3 to_mat3(Quat qf) {
  Quatd q{qf.w, qf.x, qf.y, qf.z};
  double n = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
  if (!(n > 0 && std::isfinite(n))) fail("quaternion must be non-zero and finite");
  double s = 2 / n;
  double xx = s * q.x * q.x, yy = s * q.y * q.y, zz = s * q.z * q.z;
  double xy = s * q.x * q.y, xz = s * q.x * q.z, yz = s * q.y * q.z;
  double wx = s * q.w * q.x, wy = s * q.w * q.y, wz = s * q.w * q.z;
  // Columns (glm is column-major).
  return glm::mat3(glm::dmat3(1 - yy - zz, xy + wz, xz - wy,  //
                              xy - wz, 1 - xx - zz, yz + wx,  //
                              xz + wy, yz - wx, 1 - xx - yy));
}

glm::mat4 to_mat4(Quat q) { return glm::mat4(to_mat3(q)); }

Quat operator*(Quat a, Quat b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Quat normalize(Quat q) { return to_float(unit({q.w, q.x, q.y, q.z})); }

glm::vec3 rotate(Quat q, glm::vec3 v) {
  // q v q* = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z).
  glm::vec3 u(q.x, q.y, q.z);
  glm::vec3 t = 2.0f * glm::cross(u, v);
  return v + q.w * t + glm::cross(u, t);
}

Quat slerp(Quat af, Quat bf, float tf) {
  Quatd a{af.w, af.x, af.y, af.z}, b{bf.w, bf.x, bf.y, bf.z};
  double t = tf;
  double c = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (c < 0) {  // q and -q are the same rotation: take the shorter arc
    b = {-b.w, -b.x, -b.y, -b.z};
    c = -c;
  }
  double wa, wb;
  if (c > 0.9995) {
    // sin(theta) is nearly zero: the arc is straight to within float precision.
    wa = 1 - t;
    wb = t;
  } else {
    double theta = std::acos(c);
    double s = std::sin(theta);
    wa = std::sin((1 - t) * theta) / s;
    wb = std::sin(t * theta) / s;
  }
  return to_float(unit({wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y,
                        wa * a.z + wb * b.z}));
}

}  // namespace cgpipe
