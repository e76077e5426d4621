#include "cgpipe/core/camera.hpp"

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "cgpipe/core/error.hpp"

namespace cgpipe {

namespace {
using Mat4d = glm::dmat4;

// Builds a float matrix from 16 doubles written row by row (as printed in the red book);
// glm stores columns, m[column][row].
glm::mat4 from_rows(const double (&r)[4][4]) {
  glm::mat4 m(0.0f);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[j][i] = float(r[i][j]);
  return m;
}

bool finite(std::initializer_list<double> xs) {
  for (double x : xs)
    if (!std::isfinite(x)) return false;
  return true;
}
}  // namespace

glm::mat4 look_at(glm::vec3 eye_f, glm::vec3 target_f, glm::vec3 up_f) {
  glm::dvec3 eye(eye_f), target(target_f), up(up_f);
  if (!finite({eye.x, eye.y, eye.z, target.x, target.y, target.z, up.x, up.y, up.z}))
    fail("camera: eye, target and up must be finite");
  glm::dvec3 f = target - eye;
  double flen = glm::length(f);
  if (!(flen > 0)) fail("camera: eye and target are the same point");
  f /= flen;
  glm::dvec3 s = glm::cross(f, up);
  double slen = glm::length(s);
  if (!(slen > 1e-9 * glm::length(up))) fail("camera: up is parallel to the viewing direction");
  s /= slen;
  glm::dvec3 u = glm::cross(s, f);
  const double r[4][4] = {{s.x, s.y, s.z, -glm::dot(s, eye)},
                          {u.x, u.y, u.z, -glm::dot(u, eye)},
                          {-f.x, -f.y, -f.z, glm::dot(f, eye)},
                          {0, 0, 0, 1}};
  return from_rows(r);
}

glm::mat4 perspective(float fov_y_degrees, float aspect_f, float near_f, float far_f) {
  double fov = fov_y_degrees, aspect = aspect_f, n = near_f, f = far_f;
  if (!(fov > 0 && fov < 180)) fail("perspective: fov_y must be in (0, 180) degrees, found {}", fov);
  if (!(aspect > 0 && std::isfinite(aspect))) fail("perspective: aspect must be positive, found {}", aspect);
  if (!(n > 0 && n < f && std::isfinite(f)))
    fail("perspective: need 0 < near < far, found near {} far {}", n, f);
  double cot = 1 / std::tan(fov * (std::numbers::pi / 360.0));
  const double r[4][4] = {{cot / aspect, 0, 0, 0},
                          {0, cot, 0, 0},
                          {0, 0, (f + n) / (n - f), 2 * f * n / (n - f)},
                          {0, 0, -1, 0}};
  return from_rows(r);
}

glm::mat4 orthographic(float left, float right, float bottom, float top, float near_f,
                       float far_f) {
  double l = left, rt = right, b = bottom, t = top, n = near_f, f = far_f;
  if (!finite({l, rt, b, t, n, f})) fail("orthographic: bounds must be finite");
  if (l == rt || b == t || n == f)
    fail("orthographic: empty view volume (left {} right {} bottom {} top {} near {} far {})", l,
         rt, b, t, n, f);
  const double r[4][4] = {{2 / (rt - l), 0, 0, -(rt + l) / (rt - l)},
                          {0, 2 / (t - b), 0, -(t + b) / (t - b)},
                          {0, 0, -2 / (f - n), -(f + n) / (f - n)},
                          {0, 0, 0, 1}};
  return from_rows(r);
}

glm::mat4 frustum(float left, float right, float bottom, float top, float near_f, float far_f) {
  double l = left, rt = right, b = bottom, t = top, n = near_f, f = far_f;
  if (!finite({l, rt, b, t, n, f})) fail("frustum: bounds must be finite");
  if (l == rt || b == t) fail("frustum: empty near-plane window");
  if (!(n > 0 && n < f)) fail("frustum: need 0 < near < far, found near {} far {}", n, f);
  const double r[4][4] = {{2 * n / (rt - l), 0, (rt + l) / (rt - l), 0},
                          {0, 2 * n / (t - b), (t + b) / (t - b), 0},
                          {0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)},
                          {0, 0, -1, 0}};
  return from_rows(r);
}

glm::mat4 window_from_ndc(const Viewport& vp) {
  double hw = 0.5 * vp.width, hh = 0.5 * vp.height;
  double hd = 0.5 * (double(vp.depth_far) - vp.depth_near);
  const double r[4][4] = {{hw, 0, 0, vp.x + hw},
                          {0, hh, 0, vp.y + hh},
                          {0, 0, hd, vp.depth_near + hd},
                          {0, 0, 0, 1}};
  return from_rows(r);
}

}  // namespace cgpipe
