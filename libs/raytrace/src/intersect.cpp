// Watertight triangle test, analytic primitives, the polynomial root isolation and the
// pbrt-v4 style ray offset.
#include "cgpipe/raytrace/intersect.hpp"

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace cgpipe::raytrace {

namespace {

// intersect() from its two halves: intersect_t's distance, then surface_at at it. `frame`
// is the primitive frame of the shapes that take one (plane, cylinder, torus).
template <class Shape, class... Frame>
bool t_then_surface(const Shape& shape, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit,
                    const Frame&... frame) {
  SurfaceT st;
  if (!intersect_t(shape, frame..., o, d, t_min, t_max, st)) return false;
  surface_at(shape, frame..., o, d, st, hit);
  return true;
}

// An edge function that is exactly zero: the point lies on the edge a->b (in the sheared
// plane). Inside only when the edge, oriented by the triangle's winding sign, is a "top" or
// "left" edge; the neighbour across the edge sees it reversed, so exactly one accepts.
template <class T>
bool top_left(T ax, T ay, T bx, T by, bool positive) {
  T ex = bx - ax, ey = by - ay;
  if (!positive) {
    ex = -ex;
    ey = -ey;
  }
  return ey > 0 || (ey == 0 && ex < 0);
}

}  // namespace

bool intersect_triangle(const WatertightRay& r, glm::vec3 v0, glm::vec3 v1, glm::vec3 v2, float t_max,
                        TriangleHit& hit) {
  const glm::vec3 A = v0 - r.origin, B = v1 - r.origin, C = v2 - r.origin;
  const float ax = A[r.kx] - r.sx * A[r.kz], ay = A[r.ky] - r.sy * A[r.kz];
  const float bx = B[r.kx] - r.sx * B[r.kz], by = B[r.ky] - r.sy * B[r.kz];
  const float cx = C[r.kx] - r.sx * C[r.kz], cy = C[r.ky] - r.sy * C[r.kz];
  float u = cx * by - cy * bx;  // edge v1 -> v2 (opposite v0)
  float v = ax * cy - ay * cx;  // edge v2 -> v0
  float w = bx * ay - by * ax;  // edge v0 -> v1
  if (u == 0.0f || v == 0.0f || w == 0.0f) {  // the paper's double-precision fallback
    u = float(double(cx) * double(by) - double(cy) * double(bx));
    v = float(double(ax) * double(cy) - double(ay) * double(cx));
    w = float(double(bx) * double(ay) - double(by) * double(ax));
  }
  const bool any_neg = u < 0 || v < 0 || w < 0, any_pos = u > 0 || v > 0 || w > 0;
  if (any_neg && any_pos) return false;
  if (!any_neg && !any_pos) return false;  // degenerate in projection
  const bool positive = any_pos;
  if (u == 0.0f && !top_left(bx, by, cx, cy, positive)) return false;
  if (v == 0.0f && !top_left(cx, cy, ax, ay, positive)) return false;
  if (w == 0.0f && !top_left(ax, ay, bx, by, positive)) return false;
  const float det = u + v + w;
  if (det == 0.0f) return false;
  const float az = r.sz * A[r.kz], bz = r.sz * B[r.kz], cz = r.sz * C[r.kz];
  const float t_scaled = u * az + v * bz + w * cz;
  if (det > 0 ? (t_scaled <= 0 || t_scaled >= t_max * det) : (t_scaled >= 0 || t_scaled <= t_max * det))
    return false;
  const float inv = 1.0f / det;
  hit.t = t_scaled * inv;
  if (!(hit.t > 0) || !(hit.t < t_max)) return false;
  hit.b0 = u * inv;
  hit.b1 = v * inv;
  hit.b2 = w * inv;
  return true;
}

// ---- analytic ----------------------------------------------------------------------

namespace {

constexpr double kPi = 3.14159265358979323846;



// Roots of a x^2 + b x + c in ascending order (stable form); returns the count.
int solve_quadratic(double a, double b, double c, double* r) {
  if (a == 0) {
    if (b == 0) return 0;
    r[0] = -c / b;
    return 1;
  }
  double disc = b * b - 4 * a * c;
  if (disc < 0) return 0;
  double s = std::sqrt(disc);
  double q = -0.5 * (b + (b < 0 ? -s : s));
  double x0 = q / a, x1 = q != 0 ? c / q : x0;
  if (x0 > x1) std::swap(x0, x1);
  r[0] = x0;
  r[1] = x1;
  return 2;
}

}  // namespace

bool intersect_t(const scene::Sphere& s, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceT& st) {
  const glm::dvec3 c(s.center), oc = o - c;
  const double r = s.radius, a = glm::dot(d, d), bh = glm::dot(oc, d);
  // The discriminant from the distance of the line to the center (pbrt-v4 6.8.1): no
  // cancellation of b^2 - ac for far origins.
  const glm::dvec3 f = oc - (bh / a) * d;
  const double disc = a * (r * r - glm::dot(f, f));
  if (disc < 0) return false;
  const double sq = std::sqrt(disc);
  const double q = -(bh + (bh < 0 ? -sq : sq));
  double t0 = q / a, t1 = q != 0 ? (glm::dot(oc, oc) - r * r) / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  double t = t0 > t_min ? t0 : t1;
  if (!(t > t_min && t < t_max)) return false;
  st.t = t;
  return true;
}

void surface_at(const scene::Sphere& s, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st, SurfaceHit& hit, bool uv) {
  const glm::dvec3 c(s.center);
  const double r = s.radius, t = st.t;
  glm::dvec3 n = glm::normalize(o + t * d - c);
  hit.t = t;
  hit.normal = n;
  hit.point = c + r * n;
  // Frame of +y: phi from +x toward -z, v from the south pole.
  if (uv) hit.uv = {wrap01(std::atan2(-n.z, n.x)), 0.5 + std::asin(std::clamp(n.y, -1.0, 1.0)) / kPi};
}

bool intersect(const scene::Sphere& s, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit) {
  return t_then_surface(s, o, d, t_min, t_max, hit);
}

bool intersect(const scene::Plane& p, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit) {
  return intersect(p, primitive_frame(p.normal), o, d, t_min, t_max, hit);
}

bool intersect_t(const scene::Plane& p, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, double t_min,
                 double t_max, SurfaceT& st) {
  const glm::dvec3 n = f[2], q(p.point);  // primitive_frame's third column: normalize(dvec3(p.normal))
  const double denom = glm::dot(d, n);
  if (denom == 0) return false;
  const double t = glm::dot(q - o, n) / denom;
  if (!(t > t_min && t < t_max)) return false;
  st.t = t;
  return true;
}

void surface_at(const scene::Plane& p, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st,
                SurfaceHit& hit, bool uv) {
  const glm::dvec3 n = f[2], q(p.point);
  const double t = st.t;
  glm::dvec3 x = o + t * d;
  x -= glm::dot(x - q, n) * n;  // back onto the plane
  hit.t = t;
  hit.point = x;
  hit.normal = n;
  if (uv) hit.uv = {glm::dot(x - q, f[0]), glm::dot(x - q, f[1])};
}

bool intersect(const scene::Plane& p, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max,
               SurfaceHit& hit) {
  return t_then_surface(p, o, d, t_min, t_max, hit, f);
}

bool intersect_t(const scene::Box& b, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceT& st) {
  double t0 = -std::numeric_limits<double>::infinity(), t1 = -t0;
  int a0 = -1, a1 = -1;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (o[i] < b.min[i] || o[i] > b.max[i]) return false;
      continue;
    }
    double inv = 1.0 / d[i];
    double tn = (b.min[i] - o[i]) * inv, tf = (b.max[i] - o[i]) * inv;
    if (tn > tf) std::swap(tn, tf);
    if (tn > t0) t0 = tn, a0 = i;
    if (tf < t1) t1 = tf, a1 = i;
  }
  if (t0 > t1) return false;
  double t;
  int axis;
  if (t0 > t_min && t0 < t_max) t = t0, axis = a0;
  else if (t1 > t_min && t1 < t_max) t = t1, axis = a1;
  else return false;
  if (axis < 0) return false;
  st.t = t;
  st.part = axis;
  return true;
}

void surface_at(const scene::Box& b, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st, SurfaceHit& hit, bool want_uv) {
  const double t = st.t;
  const int axis = st.part;
  glm::dvec3 p = o + t * d;
  glm::dvec3 n(0);
  const bool at_max = std::abs(p[axis] - b.max[axis]) < std::abs(p[axis] - b.min[axis]);
  n[axis] = at_max ? 1 : -1;
  p[axis] = at_max ? b.max[axis] : b.min[axis];
  for (int i = 0; i < 3; ++i)
    if (i != axis) p[i] = std::clamp(p[i], double(b.min[i]), double(b.max[i]));
  const glm::dvec3 lo(b.min), sz = glm::dvec3(b.max) - lo, r = (p - lo) / sz;
  glm::dvec2 uv;  // primitives.hpp's box UVs: upright as seen from outside
  if (axis == 0) uv = {at_max ? 1 - r.z : r.z, r.y};
  else if (axis == 2) uv = {at_max ? r.x : 1 - r.x, r.y};
  else uv = {r.x, at_max ? 1 - r.z : r.z};
  hit.t = t;
  hit.point = p;
  hit.normal = n;
  if (want_uv) hit.uv = uv;
}

bool intersect(const scene::Box& b, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit) {
  return t_then_surface(b, o, d, t_min, t_max, hit);
}

bool intersect(const scene::Cylinder& c, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit) {
  return intersect(c, primitive_frame(c.axis), o, d, t_min, t_max, hit);
}

bool intersect_t(const scene::Cylinder& c, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, double t_min,
                 double t_max, SurfaceT& st) {
  const glm::dmat3 to_local = glm::transpose(f);
  const glm::dvec3 lo = to_local * (o - glm::dvec3(c.base)), ld = to_local * d;
  const double r = c.radius, h = c.height;
  double best = t_max;
  int kind = -1;  // 0 side, 1 base, 2 top
  double roots[2];
  // Side: x^2 + y^2 = r^2, with the discriminant from the closest approach (no cancellation).
  const double a = ld.x * ld.x + ld.y * ld.y;
  if (a > 0) {
    const double bh = lo.x * ld.x + lo.y * ld.y;
    const double fx = lo.x - bh / a * ld.x, fy = lo.y - bh / a * ld.y;
    const double disc = a * (r * r - (fx * fx + fy * fy));
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      const double q = -(bh + (bh < 0 ? -sq : sq));
      roots[0] = q / a;
      roots[1] = q != 0 ? (lo.x * lo.x + lo.y * lo.y - r * r) / q : roots[0];
      for (double t : roots) {
        double z = lo.z + t * ld.z;
        if (t > t_min && t < best && z >= 0 && z <= h) best = t, kind = 0;
      }
    }
  }
  if (ld.z != 0) {
    for (int cap = 0; cap < 2; ++cap) {
      double t = ((cap ? h : 0.0) - lo.z) / ld.z;
      double x = lo.x + t * ld.x, y = lo.y + t * ld.y;
      if (t > t_min && t < best && x * x + y * y <= r * r) best = t, kind = 1 + cap;
    }
  }
  if (kind < 0) return false;
  st.t = best;
  st.part = kind;
  return true;
}

void surface_at(const scene::Cylinder& c, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st,
                SurfaceHit& hit, bool want_uv) {
  const glm::dmat3 to_local = glm::transpose(f);
  const glm::dvec3 lo = to_local * (o - glm::dvec3(c.base)), ld = to_local * d;
  const double r = c.radius, h = c.height, best = st.t;
  const int kind = st.part;
  glm::dvec3 p = lo + best * ld, n;
  glm::dvec2 uv;
  if (kind == 0) {
    double len = std::sqrt(p.x * p.x + p.y * p.y);
    n = {p.x / len, p.y / len, 0};
    p.x = n.x * r;
    p.y = n.y * r;
    p.z = std::clamp(p.z, 0.0, h);
    if (want_uv) uv = {wrap01(std::atan2(p.y, p.x)), p.z / h};
  } else {
    p.z = kind == 2 ? h : 0.0;
    n = {0, 0, kind == 2 ? 1.0 : -1.0};
    uv = {0.5 + 0.5 * p.x / r, 0.5 + 0.5 * (kind == 2 ? p.y : -p.y) / r};
  }
  hit.t = best;
  hit.point = glm::dvec3(c.base) + f * p;
  hit.normal = f * n;
  if (want_uv) hit.uv = uv;
}

bool intersect(const scene::Cylinder& c, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, double t_min,
               double t_max, SurfaceHit& hit) {
  return t_then_surface(c, o, d, t_min, t_max, hit, f);
}

// ---- polynomials ---------------------------------------------------------------------

namespace {

double poly_eval(const double* c, int n, double x) {
  double v = c[n];
  for (int i = n - 1; i >= 0; --i) v = v * x + c[i];
  return v;
}
double poly_scale(const double* c, int n, double x) {  // sum |c_i x^i|: the rounding scale
  double v = 0, p = 1, ax = std::abs(x);
  for (int i = 0; i <= n; ++i, p *= ax) v += std::abs(c[i]) * p;
  return v;
}

// The root in [a, b] where p(a), p(b) have opposite signs: Newton steps kept inside the
// bracket, bisection otherwise.
double refine_root(const double* c, int n, double a, double b, double fa) {
  double dc[4];
  for (int i = 1; i <= n; ++i) dc[i - 1] = c[i] * i;
  double x = 0.5 * (a + b);
  for (int it = 0; it < 100; ++it) {
    double fx = poly_eval(c, n, x);
    if (fx == 0) return x;
    if ((fx < 0) == (fa < 0)) a = x, fa = fx;
    else b = x;
    double dfx = poly_eval(dc, n - 1, x);
    double xn = dfx != 0 ? x - fx / dfx : 0.5 * (a + b);
    if (!(xn > a && xn < b)) xn = 0.5 * (a + b);
    if (std::abs(xn - x) <= 1e-15 * std::max(1.0, std::abs(x)) || b - a <= 1e-15 * std::max(1.0, std::abs(a)))
      return xn;
    x = xn;
  }
  return x;
}

}  // namespace

int solve_polynomial(const double* c, int n, double lo, double hi, double* roots, double zero_tol, int max_roots) {
  if (n == 1) {
    if (c[1] == 0) return 0;
    double x = -c[0] / c[1];
    if (x >= lo && x <= hi) return roots[0] = x, 1;
    return 0;
  }
  if (n == 2) {
    double r[2];
    int k = solve_quadratic(c[2], c[1], c[0], r), m = 0;
    for (int i = 0; i < k; ++i)
      if (r[i] >= lo && r[i] <= hi) roots[m++] = r[i];
    if (k == 0) {  // a touching double root lost to rounding
      double x = -c[1] / (2 * c[2]);
      if (x >= lo && x <= hi && std::abs(poly_eval(c, n, x)) <= std::max(zero_tol, 1e-12 * poly_scale(c, n, x)))
        roots[m++] = x;
    }
    return std::min(m, max_roots);
  }
  double dc[4];
  for (int i = 1; i <= n; ++i) dc[i - 1] = c[i] * i;
  double crit[4];
  int nc = solve_polynomial(dc, n - 1, lo, hi, crit);  // (critical points need no touching)
  double pts[6];
  int np = 0;
  pts[np++] = lo;
  for (int i = 0; i < nc; ++i) pts[np++] = crit[i];
  pts[np++] = hi;
  int m = 0;
  for (int i = 0; i + 1 < np && m < max_roots; ++i) {
    double a = pts[i], b = pts[i + 1];
    double fa = poly_eval(c, n, a), fb = poly_eval(c, n, b);
    bool a_zero = i > 0 && std::abs(fa) <= std::max(zero_tol, 1e-12 * poly_scale(c, n, a));  // touching at a critical point
    if (i == 0 && fa == 0) a_zero = true;
    if (a_zero) {
      if (m == 0 || roots[m - 1] != a) roots[m++] = a;
      continue;
    }
    if ((fa < 0) != (fb < 0) && fb != 0) roots[m++] = refine_root(c, n, a, b, fa);
    else if (fb == 0 && i + 2 == np) roots[m++] = b;
  }
  return m;
}

bool intersect(const scene::Torus& tor, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit) {
  return intersect(tor, primitive_frame(tor.axis), o, d, t_min, t_max, hit);
}

bool intersect_t(const scene::Torus& tor, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, double t_min,
                 double t_max, SurfaceT& st) {
  const glm::dmat3 to_local = glm::transpose(f);
  glm::dvec3 lo = to_local * (o - glm::dvec3(tor.center)), ld = to_local * d;
  const double R = tor.major, r = tor.minor;
  // Unit direction and the origin moved to the bounding sphere's entry: small, well-scaled
  // coefficients (t = t_shift + s / |d|).
  const double dl = glm::length(ld);
  if (!(dl > 0)) return false;
  ld /= dl;
  const double bound = (R + r) * (1 + 1e-9);  // padded: tangent rays touch the torus there
  const double bh = glm::dot(lo, ld);
  const glm::dvec3 fc = lo - bh * ld;
  const double disc = bound * bound - glm::dot(fc, fc);
  if (disc < 0) return false;
  const double sq = std::sqrt(disc);
  const double s_enter = -bh - sq, s_exit = -bh + sq;
  const double s_min = std::max(t_min * dl, s_enter), s_max = std::min(t_max * dl, s_exit);
  if (!(s_min < s_max)) return false;
  const double shift = std::max(s_enter, s_min - 2 * bound);  // s_enter when the origin is outside
  const glm::dvec3 so = lo + shift * ld;
  const double g = glm::dot(so, so) + R * R - r * r, h = glm::dot(so, ld);
  const double ex = ld.x * ld.x + ld.y * ld.y, fxy = so.x * ld.x + so.y * ld.y, gx = so.x * so.x + so.y * so.y;
  const double c[5] = {g * g - 4 * R * R * gx, 4 * h * g - 8 * R * R * fxy, 4 * h * h + 2 * g - 4 * R * R * ex,
                       4 * h, 1.0};
  double roots[4];
  // The coefficients come from terms of size ~ (bound^2 + R^2)^2, rounded to ~1e-16 of that.
  const double zero_tol = 1e-14 * (bound * bound + R * R) * (bound * bound + R * R);
  // The smallest root first; the others only when it is rejected (its s off the open range,
  // or on the axis).
  int k = solve_polynomial(c, 4, s_min - shift, s_max - shift, roots, zero_tol, 1);
  bool all = false;
  for (int i = 0; i < k; ++i) {
    auto next = [&] {
      if (!all) all = true, k = solve_polynomial(c, 4, s_min - shift, s_max - shift, roots, zero_tol);
    };
    double s = roots[i] + shift;
    if (!(s > t_min * dl && s < t_max * dl)) {
      next();
      continue;
    }
    glm::dvec3 p = lo + s * ld;
    double rho = std::sqrt(p.x * p.x + p.y * p.y);
    if (rho == 0) {
      next();
      continue;
    }
    st.t = s / dl;
    st.aux = s;
    return true;
  }
  return false;
}

void surface_at(const scene::Torus& tor, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st,
                SurfaceHit& hit, bool uv) {
  const glm::dmat3 to_local = glm::transpose(f);
  const glm::dvec3 lo = to_local * (o - glm::dvec3(tor.center));
  glm::dvec3 ld = to_local * d;
  const double R = tor.major, r = tor.minor;
  ld /= glm::length(ld);
  const double s = st.aux;
  const glm::dvec3 p = lo + s * ld;
  const double rho = std::sqrt(p.x * p.x + p.y * p.y);
  glm::dvec3 ring(R * p.x / rho, R * p.y / rho, 0.0);
  glm::dvec3 n = glm::normalize(p - ring);
  glm::dvec3 ps = ring + r * n;  // back onto the surface
  hit.t = st.t;
  hit.point = glm::dvec3(tor.center) + f * ps;
  hit.normal = f * n;
  if (uv) hit.uv = {wrap01(std::atan2(p.y, p.x)), wrap01(std::atan2(p.z, rho - R))};
}

bool intersect(const scene::Torus& tor, const glm::dmat3& f, glm::dvec3 o, glm::dvec3 d, double t_min,
               double t_max, SurfaceHit& hit) {
  return t_then_surface(tor, o, d, t_min, t_max, hit, f);
}

// ---- parametrization derivatives (the uv formulas of the hits above, differentiated) -----

SurfaceDerivatives surface_derivatives(const scene::Sphere& s, glm::dvec3 p, glm::dvec3 n) {
  // u = atan2(-n.z, n.x) / 2pi, v = 0.5 + asin(n.y) / pi.
  const double r = s.radius, c = std::sqrt(n.x * n.x + n.z * n.z);
  SurfaceDerivatives d;
  (void)p;
  d.dpdu = 2 * kPi * r * glm::dvec3(n.z, 0, -n.x);
  if (c > 0) d.dpdv = kPi * r * glm::dvec3(-n.x * n.y / c, c, -n.z * n.y / c);
  return d;
}

SurfaceDerivatives surface_derivatives(const scene::Plane& s, glm::dvec3, glm::dvec3) {
  const glm::dmat3 f = primitive_frame(s.normal);
  return {f[0], f[1]};
}

SurfaceDerivatives surface_derivatives(const scene::Box& b, glm::dvec3, glm::dvec3 n) {
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n[i]) > std::abs(n[axis])) axis = i;
  const bool at_max = n[axis] > 0;
  const glm::dvec3 sz = glm::dvec3(b.max) - glm::dvec3(b.min);
  SurfaceDerivatives d;
  if (axis == 0) {
    d.dpdu.z = at_max ? -sz.z : sz.z;
    d.dpdv.y = sz.y;
  } else if (axis == 2) {
    d.dpdu.x = at_max ? sz.x : -sz.x;
    d.dpdv.y = sz.y;
  } else {
    d.dpdu.x = sz.x;
    d.dpdv.z = at_max ? -sz.z : sz.z;
  }
  return d;
}

SurfaceDerivatives surface_derivatives(const scene::Cylinder& c, glm::dvec3 p, glm::dvec3 n) {
  const glm::dmat3 f = primitive_frame(c.axis);
  const glm::dvec3 q = glm::transpose(f) * (p - glm::dvec3(c.base)), nl = glm::transpose(f) * n;
  const double r = c.radius;
  SurfaceDerivatives d;
  if (std::abs(nl.z) < 0.5) {  // side: u = atan2(y, x) / 2pi, v = z / h
    d.dpdu = f * (2 * kPi * glm::dvec3(-q.y, q.x, 0));
    d.dpdv = f * glm::dvec3(0, 0, c.height);
  } else {  // caps: u = 0.5 + 0.5 x / r, v = 0.5 +- 0.5 y / r
    d.dpdu = f * glm::dvec3(2 * r, 0, 0);
    d.dpdv = f * glm::dvec3(0, nl.z > 0 ? 2 * r : -2 * r, 0);
  }
  return d;
}

SurfaceDerivatives surface_derivatives(const scene::Torus& t, glm::dvec3 p, glm::dvec3 n) {
  // u = atan2(y, x) / 2pi around the axis, v = atan2(z, rho - R) / 2pi around the tube.
  const glm::dmat3 f = primitive_frame(t.axis);
  const glm::dvec3 q = glm::transpose(f) * (p - glm::dvec3(t.center)), nl = glm::transpose(f) * n;
  const double rho = std::sqrt(q.x * q.x + q.y * q.y);
  SurfaceDerivatives d;
  d.dpdu = f * (2 * kPi * glm::dvec3(-q.y, q.x, 0));
  if (rho > 0) {
    const glm::dvec3 radial(q.x / rho, q.y / rho, 0);
    const double cos_v = glm::dot(nl, radial), sin_v = nl.z;
    d.dpdv = f * (2 * kPi * double(t.minor) * (cos_v * glm::dvec3(0, 0, 1) - sin_v * radial));
  }
  return d;
}

namespace {

// std::nextafter(x, +inf) by the bit pattern (the libm call was most of offset_ray_origin).
float next_float_up(float x) {
  if (!(x < std::numeric_limits<float>::infinity())) return x;  // +inf, NaN
  if (x == 0) return std::numeric_limits<float>::denorm_min();  // from +0 and -0
  const uint32_t b = std::bit_cast<uint32_t>(x);
  return std::bit_cast<float>(x > 0 ? b + 1 : b - 1);
}
float next_float_down(float x) { return -next_float_up(-x); }

}  // namespace

glm::vec3 offset_ray_origin(glm::vec3 p, glm::vec3 p_error, glm::vec3 n, glm::vec3 w) {
  float dist = glm::dot(glm::abs(n), p_error);
  glm::vec3 offset = dist * n;
  if (glm::dot(w, n) < 0) offset = -offset;
  glm::vec3 po = p + offset;
  for (int i = 0; i < 3; ++i) {
    if (offset[i] > 0) po[i] = next_float_up(po[i]);
    else if (offset[i] < 0) po[i] = next_float_down(po[i]);
  }
  return po;
}

glm::dmat3 primitive_frame(glm::vec3 axis) {
  const glm::dmat3 f(scene::frame_from_axis(axis));
  const glm::dvec3 a = glm::normalize(glm::dvec3(axis));
  const glm::dvec3 t = glm::normalize(f[0] - glm::dot(f[0], a) * a);
  return glm::dmat3(t, glm::cross(a, t), a);
}

double wrap01(double a) {
  double u = a / (2 * kPi);
  u -= std::floor(u);
  return u >= 1.0 ? 0.0 : u;
}

}  // namespace cgpipe::raytrace
