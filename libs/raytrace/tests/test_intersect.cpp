// Analytic intersections against brute-force root finding of each primitive's implicit
// function along the ray; grazing rays on the torus; the watertight triangle test on closed
// meshes (rays through shared edges and vertices hit exactly once per crossing).
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/raytrace/intersect.hpp"
#include "cgpipe/scene/primitives.hpp"

namespace cgpipe::raytrace {
namespace {

using Implicit = std::function<double(glm::dvec3)>;  // < 0 inside (or below, for planes)

glm::dvec3 rand_dir(Pcg32& rng) {
  for (;;) {
    glm::dvec3 d(rng.uniform_double() * 2 - 1, rng.uniform_double() * 2 - 1, rng.uniform_double() * 2 - 1);
    double l = glm::length(d);
    if (l > 0.1 && l <= 1) return d / l;
  }
}

// First sign change of F along o + t d in (t_min, t_end] by marching and bisection; -1 if none.
double brute_first_root(const Implicit& F, glm::dvec3 o, glm::dvec3 d, double t_min, double t_end, int steps) {
  double dt = (t_end - t_min) / steps, a = t_min, fa = F(o + a * d);
  for (int i = 1; i <= steps; ++i) {
    double b = t_min + i * dt, fb = F(o + b * d);
    if ((fa < 0) != (fb < 0)) {
      double lo = a, hi = b;
      for (int k = 0; k < 80; ++k) {
        double m = 0.5 * (lo + hi);
        if ((F(o + m * d) < 0) == (fa < 0)) lo = m;
        else hi = m;
      }
      return 0.5 * (lo + hi);
    }
    a = b, fa = fb;
  }
  return -1;
}

glm::dvec3 gradient(const Implicit& F, glm::dvec3 p) {
  const double h = 1e-6;
  glm::dvec3 g;
  for (int i = 0; i < 3; ++i) {
    glm::dvec3 e(0);
    e[i] = h;
    g[i] = (F(p + e) - F(p - e)) / (2 * h);
  }
  return glm::normalize(g);
}

// Random rays from outside and from inside (sampled points with F < 0); the analytic hit
// must agree with the brute-force first root, lie on the surface, and carry the implicit
// gradient as normal. Tangent hits (|n·d| tiny) that marching cannot resolve are allowed.
template <class Shape>
void check_random_rays(const Shape& shape, const Implicit& F, double extent, uint64_t seed, int n = 3000) {
  Pcg32 rng(seed);
  int hits = 0, inside_rays = 0;
  for (int i = 0; i < n; ++i) {
    glm::dvec3 o;
    if (i % 3 == 0) {  // from inside
      do o = glm::dvec3(rng.uniform_double(), rng.uniform_double(), rng.uniform_double()) * (2 * extent) -
             glm::dvec3(extent);
      while (F(o) >= 0);
      ++inside_rays;
    } else {
      do o = glm::dvec3(rng.uniform_double(), rng.uniform_double(), rng.uniform_double()) * (6 * extent) -
             glm::dvec3(3 * extent);
      while (F(o) <= 0);
    }
    glm::dvec3 d = rand_dir(rng);
    if (i % 2) d *= 0.5 + 3 * rng.uniform_double();  // non-unit directions too
    const double t_end = 12 * extent / glm::length(d);
    const double tb = brute_first_root(F, o, d, 0, t_end, 20000);
    SurfaceHit h;
    const bool hit = intersect(shape, o, d, 0.0, t_end, h);
    const double tol = 1e-7 * extent / glm::length(d) + 1e-9;
    if (tb >= 0) {
      ASSERT_TRUE(hit) << "ray " << i << ": brute force hits at t=" << tb;
      EXPECT_NEAR(h.t, tb, 1e3 * tol) << "ray " << i;
    } else if (hit) {
      // A chord shorter than the marching step: must be nearly tangent.
      EXPECT_LT(std::abs(glm::dot(h.normal, glm::normalize(d))), 0.05) << "ray " << i << " t=" << h.t;
    }
    if (hit) {
      ++hits;
      EXPECT_NEAR(F(h.point), 0.0, 1e-9 * extent) << "ray " << i;
      EXPECT_NEAR(glm::length(h.point - (o + h.t * d)), 0.0, 1e-8 * extent) << "ray " << i;
      glm::dvec3 g = gradient(F, h.point);
      EXPECT_GT(glm::dot(g, h.normal), 1 - 1e-6) << "ray " << i;
    }
  }
  EXPECT_GT(hits, n / 10);
  EXPECT_GT(inside_rays, 0);
}

TEST(Intersect, SphereMatchesBruteForce) {
  scene::Sphere s{{0.3f, -0.2f, 0.5f}, 1.3f};
  check_random_rays(s, [&](glm::dvec3 p) { return glm::length(p - glm::dvec3(s.center)) - s.radius; }, 1.6, 11);
}

TEST(Intersect, SphereFarOriginNoCancellation) {
  scene::Sphere s{{0, 0, 0}, 1e-3f};
  SurfaceHit h;
  ASSERT_TRUE(intersect(s, {0, 0, 1e5}, {0, 0, -1}, 0, 1e9, h));
  EXPECT_NEAR(h.t, 1e5 - double(1e-3f), 1e-7);
}

TEST(Intersect, BoxMatchesBruteForce) {
  scene::Box b{{-1.0f, -0.5f, -0.25f}, {0.7f, 1.0f, 0.8f}};
  auto F = [&](glm::dvec3 p) {
    glm::dvec3 lo(b.min), hi(b.max);
    double m = -1e300;
    for (int i = 0; i < 3; ++i) m = std::max({m, lo[i] - p[i], p[i] - hi[i]});
    return m;
  };
  Pcg32 rng(5);
  // Normals of a box are the face's; the gradient check above uses a smooth F, so check
  // the face directly here and the distances in the shared routine with a tolerance-free F.
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    glm::dvec3 o = glm::dvec3(rng.uniform_double(), rng.uniform_double(), rng.uniform_double()) * 6.0 - 3.0;
    if (i % 3 == 0) o = glm::mix(glm::dvec3(b.min), glm::dvec3(b.max), glm::dvec3(rng.uniform_double(), rng.uniform_double(), rng.uniform_double()));
    glm::dvec3 d = rand_dir(rng);
    double tb = brute_first_root(F, o, d, 0, 20, 40000);
    SurfaceHit h;
    bool hit = intersect(b, o, d, 0, 20, h);
    if (tb >= 0) {
      ASSERT_TRUE(hit) << i;
      EXPECT_NEAR(h.t, tb, 1e-9);
      ++hits;
      // The normal is the axis of the face the point lies on.
      int axis = -1;
      for (int k = 0; k < 3; ++k)
        if (h.normal[k] != 0) axis = k;
      ASSERT_GE(axis, 0);
      EXPECT_EQ(std::abs(h.normal[axis]), 1.0);
      EXPECT_EQ(h.point[axis], h.normal[axis] > 0 ? double(b.max[axis]) : double(b.min[axis]));
    }
  }
  EXPECT_GT(hits, 500);
}

TEST(Intersect, CylinderMatchesBruteForce) {
  scene::Cylinder c{{0.2f, -0.3f, 0.1f}, glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f)), 0.6f, 1.4f};
  // A frame built here in double (the surface does not depend on the choice of t, b).
  const glm::dvec3 ax = glm::normalize(glm::dvec3(c.axis));
  const glm::dvec3 tx = glm::normalize(glm::cross(ax, glm::dvec3(1, 0, 0)));
  const glm::dmat3 f(tx, glm::cross(ax, tx), ax);
  auto local = [&](glm::dvec3 p) { return glm::transpose(f) * (p - glm::dvec3(c.base)); };
  // Smooth away from rims: the max of the side and cap functions.
  auto F = [&](glm::dvec3 p) {
    glm::dvec3 q = local(p);
    return std::max({std::sqrt(q.x * q.x + q.y * q.y) - c.radius, -q.z, q.z - c.height});
  };
  Pcg32 rng(7);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    glm::dvec3 o;
    do o = glm::dvec3(rng.uniform_double(), rng.uniform_double(), rng.uniform_double()) * 5.0 - 2.5;
    while (i % 3 == 0 && F(o) >= 0);
    glm::dvec3 d = rand_dir(rng);
    double tb = brute_first_root(F, o, d, 0, 20, 40000);
    SurfaceHit h;
    bool hit = intersect(c, o, d, 0, 20, h);
    if (tb >= 0) {
      ASSERT_TRUE(hit) << i;
      EXPECT_NEAR(h.t, tb, 1e-8) << i;
      ++hits;
      glm::dvec3 q = local(h.point), nl = glm::transpose(f) * h.normal;
      if (std::abs(nl.z) > 0.5) {  // a cap
        EXPECT_NEAR(std::abs(nl.z), 1.0, 1e-12);
        EXPECT_NEAR(q.z, nl.z > 0 ? c.height : 0.0, 1e-9);
      } else {  // the side: radial
        EXPECT_NEAR(nl.z, 0.0, 1e-12);
        EXPECT_NEAR(std::hypot(q.x, q.y), c.radius, 1e-9);
        EXPECT_NEAR(glm::dot(glm::dvec2(nl), glm::normalize(glm::dvec2(q))), 1.0, 1e-9);
      }
    } else if (hit) {
      EXPECT_LT(std::abs(glm::dot(h.normal, d)), 0.05) << i;
    }
  }
  EXPECT_GT(hits, 500);
}

TEST(Intersect, PlaneMatchesClosedForm) {
  scene::Plane p{{0.5f, -1.0f, 0.2f}, glm::normalize(glm::vec3(0.2f, 1.0f, 0.1f))};
  check_random_rays(p, [&](glm::dvec3 x) { return glm::dot(x - glm::dvec3(p.point), glm::dvec3(p.normal)); }, 1.0, 13);
}

scene::Torus test_torus() { return {{0.1f, 0.2f, -0.3f}, glm::normalize(glm::vec3(0.2f, 1.0f, 0.4f)), 1.0f, 0.3f}; }

double torus_F(const scene::Torus& t, glm::dvec3 p) {
  // Independent of any frame: axial and radial parts of p - center.
  const glm::dvec3 a = glm::normalize(glm::dvec3(t.axis)), q = p - glm::dvec3(t.center);
  const double z = glm::dot(q, a), rho = glm::length(q - z * a);
  return std::sqrt((rho - t.major) * (rho - t.major) + z * z) - t.minor;
}

TEST(Intersect, TorusMatchesBruteForce) {
  scene::Torus t = test_torus();
  check_random_rays(t, [&](glm::dvec3 p) { return torus_F(t, p); }, 1.4, 17, 4000);
}

TEST(Intersect, TorusGrazingRays) {
  // Axis +y through the origin: frame t = +x, b = -z. Rays tangent to the outer equator and
  // to the top circle, and rays just above the top (must miss).
  scene::Torus t{{0, 0, 0}, {0, 1, 0}, 1.0f, 0.25f};
  const double R = 1.0, r = double(0.25f);
  SurfaceHit h;
  ASSERT_TRUE(intersect(t, {R + r, 0, -5}, {0, 0, 1}, 0, 100, h));
  EXPECT_NEAR(h.t, 5.0, 1e-4);
  ASSERT_TRUE(intersect(t, {-5, r, 0}, {1, 0, 0}, 0, 100, h));
  EXPECT_NEAR(h.t, 5.0 - R, 1e-4);
  EXPECT_NEAR(h.normal.y, 1.0, 1e-6);
  EXPECT_FALSE(intersect(t, {-5, r + 1e-6, 0}, {1, 0, 0}, 0, 100, h));
  EXPECT_FALSE(intersect(t, {R + r + 1e-6, 0, -5}, {0, 0, 1}, 0, 100, h));
  // Nearly grazing at many heights: hits agree with brute force on a fine march.
  Pcg32 rng(3);
  for (int i = 0; i < 500; ++i) {
    double y = r * (1 - 1e-3 * rng.uniform_double());
    glm::dvec3 o(-5, y, (rng.uniform_double() - 0.5) * 0.01), d(1, 0, 0);
    double tb = brute_first_root([&](glm::dvec3 p) { return torus_F(t, p); }, o, d, 0, 10, 200000);
    bool hit = intersect(t, o, d, 0, 100, h);
    if (tb >= 0) {
      ASSERT_TRUE(hit) << i;
      EXPECT_NEAR(h.t, tb, 1e-6) << i;
    }
  }
  // Along the axis through the hole: no hit; from inside the tube: hits the tube wall.
  EXPECT_FALSE(intersect(t, {0, -5, 0}, {0, 1, 0}, 0, 100, h));
  ASSERT_TRUE(intersect(t, {R, 0, 0}, {0, 1, 0}, 0, 100, h));
  EXPECT_NEAR(h.t, r, 1e-9);
}

TEST(Polynomial, RootsOfKnownQuartics) {
  Pcg32 rng(21);
  for (int i = 0; i < 2000; ++i) {
    double z[4];
    for (double& x : z) x = rng.uniform_double() * 10 - 5;
    std::sort(z, z + 4);
    // (x - z0)(x - z1)(x - z2)(x - z3)
    double c[5] = {1, 0, 0, 0, 0};
    int deg = 0;
    for (double root : z) {
      double n[5] = {0, 0, 0, 0, 0};
      for (int k = 0; k <= deg; ++k) {
        n[k + 1] += c[k];
        n[k] -= root * c[k];
      }
      ++deg;
      std::copy(n, n + 5, c);
    }
    double roots[4];
    int k = solve_polynomial(c, 4, -6, 6, roots);
    bool close = false;
    for (int j = 0; j + 1 < 4; ++j) close |= z[j + 1] - z[j] < 1e-3;
    if (close) continue;  // near-double roots are checked by the grazing test
    ASSERT_EQ(k, 4) << i;
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(roots[j], z[j], 1e-9) << i;
    // With a limit: the smallest roots, bit for bit those of the full solve (over a range
    // that cuts some off too).
    for (double lo : {-6.0, z[1] - 0.5 * (z[1] - z[0])})
      for (int max = 1; max <= 4; ++max) {
        double full[4], first[4];
        const int kf = solve_polynomial(c, 4, lo, 6, full), kl = solve_polynomial(c, 4, lo, 6, first, 0, max);
        ASSERT_EQ(kl, std::min(kf, max)) << i;
        for (int j = 0; j < kl; ++j) EXPECT_EQ(first[j], full[j]) << i;
      }
  }
  // A double root (x - 1)^2 (x + 2)(x - 3) touches.
  double c[5] = {-6, 11, -3, -3, 1};  // (x^2 - 2x + 1)(x^2 - x - 6)
  double roots[4];
  int k = solve_polynomial(c, 4, -5, 5, roots);
  ASSERT_EQ(k, 3);
  EXPECT_NEAR(roots[0], -2, 1e-12);
  EXPECT_NEAR(roots[1], 1, 1e-7);
  EXPECT_NEAR(roots[2], 3, 1e-12);
}

// ---- watertightness ---------------------------------------------------------------------

int count_hits(const mesh::IndexedMesh& m, glm::vec3 o, glm::vec3 d) {
  WatertightRay r(o, d);
  int n = 0;
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto fv = m.face(mesh::FaceHandle(f));
    TriangleHit h;
    n += intersect_triangle(r, m.positions[fv[0]], m.positions[fv[1]], m.positions[fv[2]],
                            std::numeric_limits<float>::infinity(), h);
  }
  return n;
}

TEST(Watertight, RaysThroughEdgesAndVerticesOfACube) {
  // Box tessellation with dyadic grid coordinates: v - o is exact, so each ray passes exactly
  // through the aimed-at vertex or edge midpoint.
  mesh::IndexedMesh m = scene::tessellate(scene::Box{}, 32);  // 4x4 quads per face
  Pcg32 rng(9);
  int checked = 0;
  for (int i = 0; i < 4000; ++i) {
    glm::vec3 o(float(rng.uniform_int(-6, 6)), float(rng.uniform_int(-6, 6)), float(rng.uniform_int(-6, 6)));
    if (std::max({std::abs(o.x), std::abs(o.y), std::abs(o.z)}) <= 1.5f) continue;
    // Target: a vertex or an edge midpoint or the center of a quad (on its diagonal).
    uint32_t f = uint32_t(rng.uniform_int(0, m.num_faces() - 1));
    auto fv = m.face(mesh::FaceHandle(f));
    glm::vec3 a = m.positions[fv[0]], b = m.positions[fv[1]], c = m.positions[fv[2]];
    int pick = int(rng.uniform_int(0, 3));
    glm::vec3 target = pick == 0 ? a : pick == 1 ? 0.5f * (a + b) : pick == 2 ? 0.5f * (b + c) : 0.5f * (c + a);
    glm::vec3 d = target - o;
    // The exact crossing count of the line with the solid cube [-1, 1]^3 (slab test in double).
    double t0 = -1e300, t1 = 1e300;
    for (int k = 0; k < 3; ++k) {
      if (d[k] == 0) {
        if (std::abs(o[k]) > 1) t0 = 1, t1 = 0;
        continue;
      }
      double ta = (-1.0 - o[k]) / d[k], tb = (1.0 - o[k]) / d[k];
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    }
    int hits = count_hits(m, o, d);
    EXPECT_EQ(hits % 2, 0) << "odd crossings: ray " << i;
    if (t1 > t0 + 1e-9) {
      // Through the interior: exactly enter once, leave once (unless the ray runs inside a face).
      bool in_face = false;
      for (int k = 0; k < 3; ++k) in_face |= d[k] == 0 && std::abs(o[k]) == 1;
      if (!in_face) {
        EXPECT_EQ(hits, 2) << "ray " << i;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 2000);
}

TEST(Watertight, RaysThroughVerticesOfASphereMesh) {
  mesh::IndexedMesh m = scene::tessellate(scene::Sphere{{0, 0, 0}, 1}, 24);
  for (uint32_t v = 0; v < m.num_vertices(); ++v) {
    glm::vec3 p = m.positions[v];
    EXPECT_EQ(count_hits(m, 3.0f * p, p - 3.0f * p), 2) << "vertex " << v;  // through the center
  }
}

TEST(Offset, PointMovesPastItsErrorBox) {
  glm::vec3 p(1e6f, 1e-6f, 3.0f), err(0.5f, 0.0f, 1e-6f), n(0, 0, 1);
  glm::vec3 q = offset_ray_origin(p, err, n, {0, 0, 1});
  EXPECT_GT(q.z, p.z + err.z);
  q = offset_ray_origin(p, err, n, {0, 0.2f, -1});
  EXPECT_LT(q.z, p.z - err.z);
}

TEST(Offset, BitForBitTheNextafterDefinition) {
  // pbrt's OffsetRayOrigin written with std::nextafter: the reference for the bit-pattern steps.
  auto reference = [](glm::vec3 p, glm::vec3 e, glm::vec3 n, glm::vec3 w) {
    glm::vec3 off = glm::dot(glm::abs(n), e) * n;
    if (glm::dot(w, n) < 0) off = -off;
    glm::vec3 po = p + off;
    for (int i = 0; i < 3; ++i) {
      if (off[i] > 0) po[i] = std::nextafter(po[i], std::numeric_limits<float>::infinity());
      else if (off[i] < 0) po[i] = std::nextafter(po[i], -std::numeric_limits<float>::infinity());
    }
    return po;
  };
  auto same_bits = [](glm::vec3 a, glm::vec3 b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  Pcg32 rng(5);
  const float special[] = {0.0f, -0.0f, std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::denorm_min(),
                           std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), 1e-40f};
  for (int i = 0; i < 20000; ++i) {
    auto pick = [&](float scale) {
      const uint32_t k = rng.next_u32() % 16;
      return k < 9 ? special[k] : (rng.uniform_float() - 0.5f) * scale;
    };
    const glm::vec3 p(pick(1e3f), pick(1.0f), pick(1e-30f));
    const glm::vec3 e = glm::abs(glm::vec3(pick(1e-3f), pick(1e-38f), pick(0.0f)));
    const glm::vec3 n(rand_dir(rng)), w(rand_dir(rng));
    if (!std::isfinite(glm::dot(glm::abs(n), e))) continue;
    EXPECT_TRUE(same_bits(offset_ray_origin(p, e, n, w), reference(p, e, n, w))) << i;
  }
}

}  // namespace
}  // namespace cgpipe::raytrace
