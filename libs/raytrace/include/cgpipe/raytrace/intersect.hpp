// Ray-surface intersection for the Whitted ray tracer: the watertight ray/triangle test of
// Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection" (JCGT 2(1), 2013) with a
// top-left tie rule on edges (one hit where triangles share an edge or vertex), and exact
// analytic intersections of the primitives of scene/primitives.hpp (pbrt-v4 ch. 6; the torus
// quartic by recursive isolation of the roots between the critical points, Newton-bisection).
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "cgpipe/scene/primitives.hpp"

namespace cgpipe::raytrace {

// The per-ray constants of the watertight test: the axis kz of the largest |direction|
// component, kx, ky the others (swapped to keep the winding when dir[kz] < 0) and the shear.
struct WatertightRay {
  glm::vec3 origin;
  int kx, ky, kz;
  float sx, sy, sz;
  explicit WatertightRay(glm::vec3 origin, glm::vec3 direction) : origin(origin) {
    set_axes(direction);
    set_shear(direction);
  }
  void set_axes(glm::vec3 direction) {  // kx, ky, kz
    const float ax = direction.x < 0 ? -direction.x : direction.x, ay = direction.y < 0 ? -direction.y : direction.y,
                az = direction.z < 0 ? -direction.z : direction.z;
    kz = ax >= ay ? (ax >= az ? 0 : 2) : (ay >= az ? 1 : 2);
    kx = kz == 2 ? 0 : kz + 1;
    ky = kx == 2 ? 0 : kx + 1;
    if (direction[kz] < 0) {
      const int k = kx;
      kx = ky, ky = k;
    }
  }
  void set_shear(glm::vec3 direction) {  // sx, sy, sz (after set_axes)
    sx = direction[kx] / direction[kz];
    sy = direction[ky] / direction[kz];
    sz = 1.0f / direction[kz];
  }
  WatertightRay() = default;  // unset: for queries that test no triangles
};

struct TriangleHit {
  float t;
  float b0, b1, b2;  // barycentrics of v0, v1, v2
};

// Nearest hit with 0 < t < t_max (both faces). A ray through a shared edge or vertex of a
// consistently oriented mesh hits exactly one of the triangles there: edge functions that are
// exactly 0 count as inside only for "top-left" edges of the sheared 2D projection.
bool intersect_triangle(const WatertightRay& ray, glm::vec3 v0, glm::vec3 v1, glm::vec3 v2, float t_max,
                        TriangleHit& hit);

// Analytic hits in the primitive's own space, in double precision.
struct SurfaceHit {
  double t = 0;
  glm::dvec3 point{0};   // on the surface (re-projected onto it)
  glm::dvec3 normal{0};  // unit, outward (planes: the plane's normal)
  glm::dvec2 uv{0};      // the parametrization of primitives.hpp's tessellations
};

// Nearest hit with t_min < t < t_max of origin + t * direction (direction need not be unit).
bool intersect(const scene::Sphere& s, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit);
bool intersect(const scene::Plane& p, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit);
bool intersect(const scene::Box& b, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit);
bool intersect(const scene::Cylinder& c, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit);
bool intersect(const scene::Torus& t, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceHit& hit);
// The same with the primitive's frame (primitive_frame of its normal or axis) computed once by
// the caller: identical results, without re-deriving the frame on every ray.
bool intersect(const scene::Plane& p, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, double t_min,
               double t_max, SurfaceHit& hit);
bool intersect(const scene::Cylinder& c, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, double t_min,
               double t_max, SurfaceHit& hit);
bool intersect(const scene::Torus& t, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, double t_min,
               double t_max, SurfaceHit& hit);

// intersect() in two halves, for callers that need the surface only at the nearest of several
// candidates (or never, as shadow rays): intersect_t finds the hit's t (and what the surface
// needs: `aux`, `part`), surface_at completes it from the same o, d. intersect() is exactly
// intersect_t followed by surface_at (bit for bit). surface_at with uv = false leaves hit.uv
// unset (for untextured surfaces: the round primitives' uv costs two atan2s).
struct SurfaceT {
  double t = 0;
  double aux = 0;  // torus: the distance along the normalized local direction
  int part = 0;    // box: the slab axis; cylinder: 0 side, 1 base, 2 top
};
bool intersect_t(const scene::Sphere& s, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceT& st);
bool intersect_t(const scene::Plane& p, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, double t_min,
                 double t_max, SurfaceT& st);
bool intersect_t(const scene::Box& b, glm::dvec3 o, glm::dvec3 d, double t_min, double t_max, SurfaceT& st);
bool intersect_t(const scene::Cylinder& c, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, double t_min,
                 double t_max, SurfaceT& st);
bool intersect_t(const scene::Torus& t, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, double t_min,
                 double t_max, SurfaceT& st);
void surface_at(const scene::Sphere& s, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st, SurfaceHit& hit,
                bool uv = true);
void surface_at(const scene::Plane& p, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st,
                SurfaceHit& hit, bool uv = true);
void surface_at(const scene::Box& b, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st, SurfaceHit& hit,
                bool uv = true);
void surface_at(const scene::Cylinder& c, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st,
                SurfaceHit& hit, bool uv = true);
void surface_at(const scene::Torus& t, const glm::dmat3& frame, glm::dvec3 o, glm::dvec3 d, const SurfaceT& st,
                SurfaceHit& hit, bool uv = true);

// The derivatives dp/du and dp/dv (object space, not normalized) of the uv parametrization
// that intersect() reports, at surface point p with outward unit normal n of the primitive;
// zero where it is singular (sphere poles, cylinder cap and torus centers). Bump and normal
// maps take their tangent frame from them. Every parametrization is upright as seen from
// outside: cross(n, dp/du) points along +dp/dv.
struct SurfaceDerivatives {
  glm::dvec3 dpdu{0}, dpdv{0};
};
SurfaceDerivatives surface_derivatives(const scene::Sphere& s, glm::dvec3 p, glm::dvec3 n);
SurfaceDerivatives surface_derivatives(const scene::Plane& s, glm::dvec3 p, glm::dvec3 n);
SurfaceDerivatives surface_derivatives(const scene::Box& s, glm::dvec3 p, glm::dvec3 n);
SurfaceDerivatives surface_derivatives(const scene::Cylinder& s, glm::dvec3 p, glm::dvec3 n);
SurfaceDerivatives surface_derivatives(const scene::Torus& s, glm::dvec3 p, glm::dvec3 n);

// Real roots of sum c[i] x^i (degree n <= 4, c[n] != 0) in [lo, hi], ascending; returns the
// count. Roots are isolated between the critical points (roots of the derivative, found the
// same way) and refined by safeguarded Newton; a critical point where the polynomial is zero
// to rounding (|p| <= 1e-12 sum |c_i x^i|, or <= zero_tol: the caller's bound on the rounding
// of the coefficients themselves) is a (double) root, so grazing rays touch.
// At most max_roots are returned: the smallest ones, the same as without the limit.
int solve_polynomial(const double* c, int n, double lo, double hi, double* roots, double zero_tol = 0,
                     int max_roots = 4);

// Smallest x > 0 with x >= |computed - exact| bounds for n float operations: pbrt's gamma(n).
inline constexpr float gamma_bound(int n) {
  constexpr float eps = 0x1p-24f;
  return float(n) * eps / (1.0f - float(n) * eps);
}

// pbrt-v4's OffsetRayOrigin: moves p (with absolute error bound p_error per axis) along the
// geometric normal n just past its error box, to the side of w, rounding away from p.
glm::vec3 offset_ray_origin(glm::vec3 p, glm::vec3 p_error, glm::vec3 n, glm::vec3 w);

// Shared by the exact primitives and CSG leaves:
// primitives.hpp's frame for an axis, re-orthonormalized in double so that its transpose
// inverts it to rounding (the float frame is orthonormal only to ~1e-7).
glm::dmat3 primitive_frame(glm::vec3 axis);
// An angle in radians as a fraction of the turn in [0, 1) (texture u of round primitives).
double wrap01(double angle);

}  // namespace cgpipe::raytrace
