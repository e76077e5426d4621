#include "cgpipe/core/transform2d.hpp"

#include <glm/gtc/constants.hpp>

#include <cmath>

namespace cgpipe::xform2d {

// glm matrices are indexed m[column][row].
Mat3d translate(Vec2d t) {
  Mat3d m(1.0);
  m[2][0] = t.x;
  m[2][1] = t.y;
  return m;
}

Mat3d scale(Vec2d s) {
  Mat3d m(1.0);
  m[0][0] = s.x;
  m[1][1] = s.y;
  return m;
}

Mat3d rotate(double degrees) {
  double a = degrees * glm::pi<double>() / 180.0;
  double c = std::cos(a), s = std::sin(a);
  // Exact values at multiples of 90 degrees keep integer drawings on the pixel grid.
  double r = std::fmod(degrees, 90.0);
  if (r == 0.0) {
    c = std::round(c);
    s = std::round(s);
  }
  Mat3d m(1.0);
  m[0][0] = c;
  m[0][1] = s;
  m[1][0] = -s;
  m[1][1] = c;
  return m;
}

Mat3d rotate_about(double degrees, Vec2d center) {
  return translate(center) * rotate(degrees) * translate(-center);
}

Mat3d shear(double shx, double shy) {
  Mat3d m(1.0);
  m[1][0] = shx;
  m[0][1] = shy;
  return m;
}

Mat3d reflect(Vec2d dir) {
  double len2 = dir.x * dir.x + dir.y * dir.y;
  Mat3d m(1.0);
  if (len2 == 0) return m;
  // R = 2 d d^T / |d|^2 - I
  m[0][0] = 2 * dir.x * dir.x / len2 - 1;
  m[1][1] = 2 * dir.y * dir.y / len2 - 1;
  m[0][1] = m[1][0] = 2 * dir.x * dir.y / len2;
  return m;
}

Mat3d window_to_viewport(Vec2d wmin, Vec2d wmax, Vec2d vmin, Vec2d vmax) {
  Vec2d s = (vmax - vmin) / (wmax - wmin);
  return translate(vmin) * scale(s) * translate(-wmin);
}

}  // namespace cgpipe::xform2d
