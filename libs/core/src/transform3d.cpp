#include "cgpipe/core/transform3d.hpp"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <cmath>
#include <numbers>

#include "cgpipe/core/error.hpp"

namespace cgpipe::xform3d {

namespace {
using Vec3d = glm::dvec3;
using Mat3d = glm::dmat3;
using Mat4d = glm::dmat4;

// sin and cos of an angle in degrees, exact at multiples of 90 degrees so that quarter
// turns map the integer grid onto itself.
void sincos_degrees(double degrees, double& s, double& c) {
  double r = std::fmod(degrees, 360.0);
  if (r < 0) r += 360.0;
  if (r == 0.0) {
    s = 0, c = 1;
  } else if (r == 90.0) {
    s = 1, c = 0;
  } else if (r == 180.0) {
    s = 0, c = -1;
  } else if (r == 270.0) {
    s = -1, c = 0;
  } else {
    double a = r * (std::numbers::pi / 180.0);
    s = std::sin(a);
    c = std::cos(a);
  }
}

// glm matrices are indexed m[column][row]; this sets the upper 3x3 from rows.
Mat4f from_rows3(const Mat3d& rows) {
  Mat4f m(1.0f);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[c][r] = float(rows[r][c]);
  return m;
}
}  // namespace

Mat4f translate(Vec3f t) {
  Mat4f m(1.0f);
  m[3] = Vec4f(t, 1.0f);
  return m;
}

Mat4f scale(Vec3f s) {
  Mat4f m(1.0f);
  m[0][0] = s.x;
  m[1][1] = s.y;
  m[2][2] = s.z;
  return m;
}

Mat4f rotate_x(float degrees) {
  double s, c;
  sincos_degrees(degrees, s, c);
  return from_rows3(Mat3d(1, 0, 0,  //
                          0, c, -s,  //
                          0, s, c));
}

Mat4f rotate_y(float degrees) {
  double s, c;
  sincos_degrees(degrees, s, c);
  return from_rows3(Mat3d(c, 0, s,  //
                          0, 1, 0,  //
                          -s, 0, c));
}

Mat4f rotate_z(float degrees) {
  double s, c;
  sincos_degrees(degrees, s, c);
  return from_rows3(Mat3d(c, -s, 0,  //
                          s, c, 0,   //
                          0, 0, 1));
}

Mat4f rotate(float degrees, Vec3f axis) {
  Vec3d a(axis);
  double len = glm::length(a);
  if (!(len > 0 && std::isfinite(len))) fail("rotation axis must be non-zero and finite");
  a /= len;
  double s, c;
  sincos_degrees(degrees, s, c);
  double t = 1 - c;
  // Rodrigues' rotation formula R = c I + s [a]x + (1 - c) a a^T, written out by rows.
  return from_rows3(Mat3d(t * a.x * a.x + c, t * a.x * a.y - s * a.z, t * a.x * a.z + s * a.y,
                          t * a.x * a.y + s * a.z, t * a.y * a.y + c, t * a.y * a.z - s * a.x,
                          t * a.x * a.z - s * a.y, t * a.y * a.z + s * a.x, t * a.z * a.z + c));
}

Mat4f rotate_about(float degrees, Vec3f axis, Vec3f point) {
  return compose({translate(point), rotate(degrees, axis), translate(-point)});
}

Mat4f shear(const Shear& s) {
  return from_rows3(Mat3d(1, s.xy, s.xz,  //
                          s.yx, 1, s.yz,  //
                          s.zx, s.zy, 1));
}

Mat4f reflect(Vec3f point, Vec3f normal) {
  Vec3d n(normal);
  double len = glm::length(n);
  if (!(len > 0 && std::isfinite(len))) fail("reflection normal must be non-zero and finite");
  n /= len;
  // Householder reflection H = I - 2 n n^T about the plane n·p = d, d = n·point:
  // p' = H p + 2 d n.
  double d = glm::dot(n, Vec3d(point));
  Mat4f m = from_rows3(Mat3d(1 - 2 * n.x * n.x, -2 * n.x * n.y, -2 * n.x * n.z,  //
                             -2 * n.x * n.y, 1 - 2 * n.y * n.y, -2 * n.y * n.z,  //
                             -2 * n.x * n.z, -2 * n.y * n.z, 1 - 2 * n.z * n.z));
  m[3] = Vec4f(Vec3f(2 * d * n), 1.0f);
  return m;
}

Mat4f compose(std::span<const Mat4f> list) {
  Mat4d m(1.0);
  for (const Mat4f& x : list) m = m * Mat4d(x);
  return Mat4f(m);
}

namespace {
bool all_finite(const Mat4d& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}
bool all_finite_float(const Mat4d& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(float(m[c][r]))) return false;
  return true;
}
}  // namespace

bool is_invertible(const Mat4f& m) {
  Mat4d d(m);
  if (!all_finite(d)) return false;
  double det = glm::determinant(d);
  if (!(det != 0 && std::isfinite(det))) return false;
  return all_finite_float(glm::inverse(d));
}

Mat4f inverse(const Mat4f& m) {
  if (!is_invertible(m)) throw Error("transform is not invertible");
  return Mat4f(glm::inverse(Mat4d(m)));
}

Mat3f normal_matrix(const Mat4f& m) {
  // With the columns a, b, c of the upper 3x3 M, the cofactor matrix is
  // [b x c, c x a, a x b] = det(M) M^-T.
  Vec3d a(m[0]), b(m[1]), c(m[2]);
  Mat3d cof(glm::cross(b, c), glm::cross(c, a), glm::cross(a, b));
  double det = glm::dot(a, cof[0]);
  if (det != 0 && std::isfinite(det)) {
    Mat3d it = cof * (1.0 / det);
    bool finite = true;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) finite = finite && std::isfinite(float(it[i][j]));
    if (finite) return Mat3f(it);
  }
  return Mat3f(cof);
}

}  // namespace cgpipe::xform3d
