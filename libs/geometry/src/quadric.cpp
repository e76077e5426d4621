// Quadric planes, RMS distance and minimization (evaluate is inline in the header). The
// minimizer first tries a direct solve by the adjugate (cheap, the common case); when
// det(A) / (m2(A) tr(A)) -- a lower bound of λmin/λmax within a factor 9 of it, from the
// invariants of the characteristic polynomial -- is below the tolerance, it falls back to a
// Jacobi eigen-decomposition and the truncated pseudo-inverse.
#include "cgpipe/geometry/quadric.hpp"

#include <algorithm>
#include <cmath>

namespace cgpipe::geometry {

Quadric Quadric::from_plane(const glm::dvec3& n, double d, double w) {
  Quadric q;
  q.a00 = w * n.x * n.x;
  q.a01 = w * n.x * n.y;
  q.a02 = w * n.x * n.z;
  q.a11 = w * n.y * n.y;
  q.a12 = w * n.y * n.z;
  q.a22 = w * n.z * n.z;
  q.b0 = w * d * n.x;
  q.b1 = w * d * n.y;
  q.b2 = w * d * n.z;
  q.c = w * d * d;
  q.weight = w;
  return q;
}

double Quadric::rms_distance(const glm::dvec3& p) const {
  return weight > 0 ? std::sqrt(evaluate(p) / weight) : 0.0;
}

namespace {

// Cyclic Jacobi rotations on a symmetric 3x3 matrix: m becomes diagonal (the eigenvalues),
// v collects the eigenvectors as columns.
void jacobi_eigen(double m[3][3], double v[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v[i][j] = i == j ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 12; ++sweep) {
    double off = std::abs(m[0][1]) + std::abs(m[0][2]) + std::abs(m[1][2]);
    double diag = std::abs(m[0][0]) + std::abs(m[1][1]) + std::abs(m[2][2]);
    if (off <= 1e-15 * diag || off == 0) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (m[p][q] == 0) continue;
        double theta = (m[q][q] - m[p][p]) / (2 * m[p][q]);
        double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // m = Jᵀ m J
          double mkp = m[k][p], mkq = m[k][q];
          m[k][p] = c * mkp - s * mkq;
          m[k][q] = s * mkp + c * mkq;
        }
        for (int k = 0; k < 3; ++k) {
          double mpk = m[p][k], mqk = m[q][k];
          m[p][k] = c * mpk - s * mqk;
          m[q][k] = s * mpk + c * mqk;
        }
        for (int k = 0; k < 3; ++k) {
          double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
}

}  // namespace

QuadricMinimum minimize(const Quadric& q, const glm::dvec3& reference, double relative_tolerance) {
  // Residual right-hand side r = −b − A·ref; the answer is ref + A⁺ r.
  const glm::dvec3& x0 = reference;
  double r0 = -q.b0 - (q.a00 * x0.x + q.a01 * x0.y + q.a02 * x0.z);
  double r1 = -q.b1 - (q.a01 * x0.x + q.a11 * x0.y + q.a12 * x0.z);
  double r2 = -q.b2 - (q.a02 * x0.x + q.a12 * x0.y + q.a22 * x0.z);
  double norm2 = q.a00 * q.a00 + q.a11 * q.a11 + q.a22 * q.a22 +
                 2 * (q.a01 * q.a01 + q.a02 * q.a02 + q.a12 * q.a12);
  if (!(norm2 > 0)) return {reference, 0};
  // Adjugate (cofactors) of the symmetric matrix.
  double c00 = q.a11 * q.a22 - q.a12 * q.a12;
  double c01 = q.a02 * q.a12 - q.a01 * q.a22;
  double c02 = q.a01 * q.a12 - q.a02 * q.a11;
  double c11 = q.a00 * q.a22 - q.a02 * q.a02;
  double c12 = q.a01 * q.a02 - q.a00 * q.a12;
  double c22 = q.a00 * q.a11 - q.a01 * q.a01;
  double det = q.a00 * c00 + q.a01 * c01 + q.a02 * c02;
  // A is positive semi-definite with eigenvalues l1 >= l2 >= l3 >= 0. Its invariants bound the
  // condition from below: tr = l1 + l2 + l3 >= l1 and m2 = l1 l2 + l1 l3 + l2 l3 >= l1 l2, so
  // det / (m2 tr) <= l1 l2 l3 / (l1 l2 l1) = l3 / l1, and it is at least (l3 / l1) / 9. When it
  // clears the tolerance every eigenvalue does, and the direct solve is the truncated
  // pseudo-inverse itself; the eigen-decomposition is left for A within a factor 9 of the
  // tolerance (nearly flat or straight neighbourhoods), not for every curved one. In floating
  // point m2 and det carry absolute errors of a few ulps of tr² and tr³, so the bound is only
  // trusted when m2 itself clears tolerance · tr² (as it does when l2 / l1 > 9 · tolerance):
  // then both thresholds stand far above the rounding (rank-1 and rank-2 quadrics, whose m2 or
  // det are pure rounding, go to the decomposition).
  double tr = q.a00 + q.a11 + q.a22;
  double m2 = c00 + c11 + c22;
  if (m2 > relative_tolerance * tr * tr && det > relative_tolerance * m2 * tr) {
    double inv = 1 / det;
    glm::dvec3 dx((c00 * r0 + c01 * r1 + c02 * r2) * inv, (c01 * r0 + c11 * r1 + c12 * r2) * inv,
                  (c02 * r0 + c12 * r1 + c22 * r2) * inv);
    return {reference + dx, 3};
  }
  double m[3][3] = {{q.a00, q.a01, q.a02}, {q.a01, q.a11, q.a12}, {q.a02, q.a12, q.a22}};
  double v[3][3];
  jacobi_eigen(m, v);
  double lmax = std::max({std::abs(m[0][0]), std::abs(m[1][1]), std::abs(m[2][2])});
  glm::dvec3 dx(0.0);
  int rank = 0;
  double r[3] = {r0, r1, r2};
  for (int k = 0; k < 3; ++k) {
    double l = m[k][k];
    if (!(l > relative_tolerance * lmax)) continue;  // A is positive semi-definite
    ++rank;
    double proj = (v[0][k] * r[0] + v[1][k] * r[1] + v[2][k] * r[2]) / l;
    dx += proj * glm::dvec3(v[0][k], v[1][k], v[2][k]);
  }
  return {reference + dx, rank};
}

}  // namespace cgpipe::geometry
