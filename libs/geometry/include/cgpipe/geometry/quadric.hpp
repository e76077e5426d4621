// The quadric error metric of Garland & Heckbert, "Surface Simplification Using Quadric Error
// Metrics" (SIGGRAPH 1997): Q(p) = pᵀAp + 2bᵀp + c, the weighted sum of squared distances of p
// to a set of planes, and its minimizer (Lindstrom, "Out-of-core simplification of large
// polygonal models", 2000: the pseudo-inverse restricted to the well-conditioned subspace).
#pragma once

#include <glm/vec3.hpp>

namespace cgpipe::geometry {

struct Quadric {
  // Symmetric A (upper triangle), b and c of Q(p) = pᵀAp + 2bᵀp + c; `weight` is the total
  // weight of the face planes summed in (constraint planes excluded), used to turn Q into an
  // RMS distance.
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
  double b0 = 0, b1 = 0, b2 = 0, c = 0;
  double weight = 0;

  // The plane n·p + d = 0 (n of unit length) with weight w: w (n·p + d)².
  static Quadric from_plane(const glm::dvec3& n, double d, double w);
  // The plane through `point` with unit normal n.
  static Quadric from_point_normal(const glm::dvec3& point, const glm::dvec3& n, double w) {
    return from_plane(n, -(n.x * point.x + n.y * point.y + n.z * point.z), w);
  }

  Quadric& operator+=(const Quadric& q) {
    a00 += q.a00; a01 += q.a01; a02 += q.a02; a11 += q.a11; a12 += q.a12; a22 += q.a22;
    b0 += q.b0; b1 += q.b1; b2 += q.b2; c += q.c; weight += q.weight;
    return *this;
  }
  friend Quadric operator+(Quadric a, const Quadric& b) { return a += b; }

  // Q(p), clamped at 0 (it is a sum of squares; rounding can make it slightly negative).
  // Inline: decimation calls it once or more for every edge it evaluates.
  double evaluate(const glm::dvec3& p) const {
    double x = p.x, y = p.y, z = p.z;
    double v = a00 * x * x + a11 * y * y + a22 * z * z +
               2 * (a01 * x * y + a02 * x * z + a12 * y * z) + 2 * (b0 * x + b1 * y + b2 * z) + c;
    return v > 0 ? v : 0;
  }
  // sqrt(Q(p) / weight): the RMS distance of p to the face planes (0 when weight is 0).
  double rms_distance(const glm::dvec3& p) const;
};

struct QuadricMinimum {
  glm::dvec3 point;
  int rank = 0;  // directions in which Q was well conditioned (3: a unique minimum)
};

// The minimizer of Q closest to `reference`: x = reference + A⁺(−b − A·reference), where A⁺
// inverts only the eigen-directions whose eigenvalue exceeds `relative_tolerance` times the
// largest one (so a flat or straight neighbourhood keeps the point at the reference along the
// free directions instead of running off). A direct solve is used when A is well conditioned.
QuadricMinimum minimize(const Quadric& q, const glm::dvec3& reference,
                        double relative_tolerance = 1e-6);

}  // namespace cgpipe::geometry
