// Environment maps against independent definitions. Seamless cube filtering: a cube map of an
// analytic smooth function f(direction) sampled at texel-center directions must reproduce f
// within the bilinear interpolation error bound of f on the unfolded face plane (derived
// below from f's second derivatives and the kink of the unfolding at edges), where the per-face lookup
// of OpenGL without TEXTURE_CUBE_MAP_SEAMLESS does not near edges; lookups along paths
// across edges are continuous; inside a face it is the per-face lookup bit for bit; the
// corner rule (mean of three) and the mip levels by hand. Equirect and sphere-map
// coordinates against their inverse formulas; the loader end to end with hand-written PPM
// files (top row first, so the file orientation is checked without the image library).
#include <gtest/gtest.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/scene/scene_loader.hpp"
#include "cgpipe/scene/texture.hpp"

using namespace cgpipe;
using namespace cgpipe::scene;

namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

// ---- the cube's geometry, from table 8.19 read backwards ----
// The point of face f at face-plane coordinates (sc, tc) in [-1, 1] (and beyond, on the
// face's plane), m the major-axis coordinate (1 on the plane).
glm::dvec3 face_dir(int f, double sc, double tc, double m = 1.0) {
  switch (f) {
    case 0: return {m, -tc, -sc};
    case 1: return {-m, -tc, sc};
    case 2: return {sc, m, tc};
    case 3: return {sc, -m, -tc};
    case 4: return {sc, -tc, m};
    default: return {-sc, -tc, -m};
  }
}
// Image texel (i, j) of an n x n face: row 0 is the bottom of our image, which is t = 1
// (the face file's top row is t = 0).
glm::dvec3 texel_dir(int f, int n, int i, int j) {
  return face_dir(f, (2.0 * i + 1) / n - 1.0, 1.0 - (2.0 * j + 1) / n);
}

// ---- the analytic environment ----
// f_c(d) = c_c + a_c . d + b_c * q_c(d) with q a product of two components; on the unit ball
// |grad q| <= 1, so f_c is Lipschitz (chord distance) with L_c = |a_c| + |b_c|.
glm::dvec3 f_env(glm::dvec3 d) {
  d = glm::normalize(d);
  return {0.5 + 0.40 * d.x - 0.15 * d.z + 0.20 * d.y * d.z,
          0.5 + 0.30 * d.y + 0.25 * d.z - 0.20 * d.x * d.y,
          0.5 - 0.35 * d.z + 0.20 * d.x + 0.15 * d.z * d.x};
}
const glm::dvec3 kLipschitz{std::hypot(0.40, 0.15) + 0.20, std::hypot(0.30, 0.25) + 0.20,
                            std::hypot(0.35, 0.20) + 0.15};

CubeMap analytic_cube(int n) {
  std::array<ImageF, 6> faces;
  for (int f = 0; f < 6; ++f) {
    faces[size_t(f)] = ImageF(n, n, 3);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        glm::dvec3 v = f_env(texel_dir(f, n, i, j));
        float* p = faces[size_t(f)].pixel(i, j);
        p[0] = float(v.x), p[1] = float(v.y), p[2] = float(v.z);
      }
  }
  return make_cube_map(std::move(faces));
}

double max_abs(glm::dvec3 v) { return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}); }
glm::dvec3 abs3(glm::dvec3 v) { return {std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}; }
bool le3(glm::dvec3 a, glm::dvec3 b) { return a.x <= b.x && a.y <= b.y && a.z <= b.z; }

// The error bounds for an n x n cube of f_env, per channel.
struct Bounds {
  glm::dvec3 edge;    // footprint in one face or across one edge: second order plus the kink
  glm::dvec3 corner;  // footprint across a corner: first order
};
// The face plane of f extended across its edges by unfolding the neighbours: beyond x = 1
// (or -1, or in y) the point at distance e past the edge is the neighbour's point at distance
// e from it, with the same coordinate along the edge. Texel centers across an edge are where
// this puts them, so seamless filtering is bilinear interpolation of g = f o unfold.
glm::dvec3 unfolded(int f, double x, double y) {
  if (std::fabs(x) > 1) return f_env(face_dir(f, x > 0 ? 1 : -1, y, 2 - std::fabs(x)));
  if (std::fabs(y) > 1) return f_env(face_dir(f, x, y > 0 ? 1 : -1, 2 - std::fabs(y)));
  return f_env(face_dir(f, x, y));
}
Bounds derive_bounds(int n) {
  // Bilinear interpolation on an h x h cell, by the tensor split g - Ix Iy g = (g - Ix g) +
  // Ix (g - Iy g) with |Ix| = 1 in max norm and the 1D bounds: |g - Iy g| <= h^2/8 max|g_yy|
  // (g is smooth along an edge), and in x, where g has a kink at the edge (its x-derivative
  // jumps by c there: the unfolding is only continuous), |g - Ix g| <= h^2/8 max|g_xx| +
  // h/4 |c| (subtract c (x - edge)_+, whose interpolation error is at most h/4). So
  //   |g - I g| <= h^2/8 (max|g_xx| + max|g_yy|) + h/4 max|c|,   h = 2/n plane units.
  // Second derivatives by central differences on a grid over each smooth piece; c by
  // one-sided differences at the edges. (f is smooth; the grid is dense against its
  // curvature scale, 2% margin for the sampling of the maxima.)
  const double h = 2.0 / n, lim = 1.0 + h, step = 1e-4;
  glm::dvec3 gxx(0), gyy(0), kink(0);
  const int grid = 40;
  auto piece = [](double v) { return v < -1 ? -1 : v > 1 ? 1 : 0; };
  for (int f = 0; f < 6; ++f) {
    auto g = [&](double px, double py) { return unfolded(f, px, py); };
    for (int a = 0; a <= grid; ++a)
      for (int b = 0; b <= grid; ++b) {
        double x = -lim + 2 * lim * a / grid, y = -lim + 2 * lim * b / grid;
        if (std::fabs(x) > 1 && std::fabs(y) > 1) continue;  // no such texels (corners: below)
        glm::dvec3 c = g(x, y);
        if (piece(x - step) == piece(x + step))
          gxx = glm::max(gxx, abs3((g(x + step, y) - 2.0 * c + g(x - step, y)) / (step * step)));
        if (piece(y - step) == piece(y + step))
          gyy = glm::max(gyy, abs3((g(x, y + step) - 2.0 * c + g(x, y - step)) / (step * step)));
      }
    for (int a = 0; a <= 4 * grid; ++a) {  // the kinks, along each edge
      double along = -1 + 2.0 * a / (4 * grid);
      for (double e : {-1.0, 1.0}) {
        glm::dvec3 in_x = (g(e, along) - g(e - e * step, along)) / step;
        glm::dvec3 out_x = (g(e + e * step, along) - g(e, along)) / step;
        glm::dvec3 in_y = (g(along, e) - g(along, e - e * step)) / step;
        glm::dvec3 out_y = (g(along, e + e * step) - g(along, e)) / step;
        kink = glm::max(kink, glm::max(abs3(out_x - in_x), abs3(out_y - in_y)));
      }
    }
  }
  const double eps = 2e-6;  // float texels and arithmetic
  Bounds b;
  b.edge = (h * h / 8.0) * (gxx + gyy) * 1.02 + (h / 4.0) * kink * 1.02 + eps;
  // Corner: the sample lies within half a texel (1/n plane units) of two edges. Every texel
  // of its footprint is within a cube-surface path of sqrt(5)/n of it (the face's corner
  // texel within sqrt(2)/n, the two across the edges within sqrt((2/n)^2 + (1/n)^2)), and
  // the fourth is their mean; radial projection onto the sphere is 1-Lipschitz outside the
  // unit ball, so the result is a convex combination of f within L sqrt(5)/n of f(d).
  b.corner = kLipschitz * (std::sqrt(5.0) / n) + eps;
  return b;
}

// Where a direction falls in its face, in texels from the nearest s and t edges.
struct Place {
  bool near_s, near_t;  // within half a texel of an edge in s / t (footprint leaves the face)
};
Place place(glm::vec3 d, int n) {
  CubeCoord c = cube_face(d);
  double s = c.st.x * double(n), t = c.st.y * double(n);
  return {s < 0.5 || s > n - 0.5, t < 0.5 || t > n - 0.5};
}

glm::dvec3 to_d(glm::vec3 v) { return glm::dvec3(v); }

// Uniform directions and directions concentrated within `band` plane units of the edges.
std::vector<glm::vec3> test_directions(std::mt19937& rng, double band, int count) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1, 1), off(0, 1);
  std::uniform_int_distribution<int> face(0, 5), side(0, 3);
  std::vector<glm::vec3> out;
  for (int k = 0; k < count; ++k) out.push_back(glm::vec3(glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)))));
  for (int k = 0; k < count; ++k) {  // near an edge
    double along = u(rng), across = 1.0 - band * off(rng);
    int sd = side(rng);
    double sc = sd < 2 ? (sd == 0 ? across : -across) : along;
    double tc = sd < 2 ? along : (sd == 2 ? across : -across);
    out.push_back(glm::vec3(glm::normalize(face_dir(face(rng), sc, tc))));
  }
  for (int k = 0; k < count / 4; ++k) {  // near a corner
    double sc = (off(rng) < 0.5 ? 1 : -1) * (1.0 - band * off(rng));
    double tc = (off(rng) < 0.5 ? 1 : -1) * (1.0 - band * off(rng));
    out.push_back(glm::vec3(glm::normalize(face_dir(face(rng), sc, tc))));
  }
  return out;
}

}  // namespace

// ---- seamless cube filtering ----

TEST(Seamless, ApproximatesTheSmoothFunctionEverywhere) {
  for (int n : {7, 16}) {  // odd and even sizes
    CubeMap cube = analytic_cube(n);
    Bounds b = derive_bounds(n);
    std::mt19937 rng(7);
    int edges = 0, corners = 0;
    glm::dvec3 worst_edge(0), worst_corner(0);
    for (glm::vec3 d : test_directions(rng, 2.0 / n, 6000)) {
      glm::dvec3 err = abs3(to_d(sample_seamless(cube, d)) - f_env(to_d(d)));
      Place p = place(d, n);
      if (p.near_s && p.near_t) {
        ++corners;
        worst_corner = glm::max(worst_corner, err);
        EXPECT_TRUE(le3(err, b.corner)) << n << ": " << d.x << " " << d.y << " " << d.z;
      } else {
        edges += p.near_s || p.near_t;
        worst_edge = glm::max(worst_edge, err);
        EXPECT_TRUE(le3(err, b.edge)) << n << ": " << d.x << " " << d.y << " " << d.z << " err " << max_abs(err);
      }
    }
    EXPECT_GT(edges, 1000);
    EXPECT_GT(corners, 100);
    // The bounds are not vacuous: each is within a small factor of what is observed.
    EXPECT_GT(max_abs(worst_edge), 0.2 * max_abs(b.edge)) << n;
    EXPECT_GT(max_abs(worst_corner), 0.04 * max_abs(b.corner)) << n;  // a crude first-order bound
  }
}

TEST(Seamless, BeatsThePerFaceLookupAtEdges) {
  const int n = 16;
  CubeMap cube = analytic_cube(n);
  Bounds b = derive_bounds(n);
  std::mt19937 rng(11);
  double seam_max = 0, face_max = 0, seam_sum = 0, face_sum = 0;
  int count = 0, face_violations = 0;
  // Directions between the last texel center and the edge (not at corners): the footprint
  // leaves the face.
  for (glm::vec3 d : test_directions(rng, 1.0 / n, 4000)) {
    Place p = place(d, n);
    if (p.near_s == p.near_t) continue;
    glm::dvec3 ref = f_env(to_d(d));
    double es = max_abs(to_d(sample_seamless(cube, d)) - ref);
    glm::dvec3 ef3 = abs3(to_d(sample(cube, d)) - ref);
    double ef = max_abs(ef3);
    seam_max = std::max(seam_max, es), face_max = std::max(face_max, ef);
    seam_sum += es, face_sum += ef, ++count;
    face_violations += !le3(ef3, b.edge);
  }
  ASSERT_GT(count, 1000);
  EXPECT_LT(seam_max, max_abs(b.edge));
  EXPECT_GT(face_max, 1.3 * max_abs(b.edge));  // clamping to the face: a larger first-order error
  EXPECT_GT(face_violations, count / 20);
  EXPECT_LT(seam_sum, 0.5 * face_sum);
}

TEST(Seamless, ContinuousAcrossEdgesAndCorners) {
  // Paths crossing the +x/+z edge (x = z) at heights y0 (0.995: next to the corner), the
  // +x/+y edge, and through the cube corner (1, 1, 1). Bound on one step: the seamless result
  // is bilinear in the unfolded plane between texels whose values differ by at most
  // L * 2/n (adjacent centers are 2/n apart on the cube's surface; the corner texel is a
  // mean, within the same bound of its neighbours times sqrt 2), so its gradient in plane
  // units is <= sqrt(2) L per axis; plane coordinates move at most 3x the chord on the
  // sphere (the gnomonic projection stretches by at most |p|^2 <= 3 on a face): |dS| <=
  // sqrt(2) L (|dx| + |dy|) <= 2 L |dp| <= 6 L |dd|; allowed: sqrt(2) more (chord vs. arc).
  const int n = 16;
  CubeMap cube = analytic_cube(n);
  const glm::dvec3 slope = 6.0 * std::sqrt(2.0) * kLipschitz;
  struct Path {
    glm::dvec3 a, b;
  };
  std::vector<Path> paths;
  for (double y0 : {0.0, 0.3, -0.7, 0.95, 0.995})
    paths.push_back({{1.0, y0, 0.9}, {0.9, y0, 1.0}});
  paths.push_back({{1.0, 0.9, 0.2}, {0.9, 1.0, 0.2}});
  paths.push_back({{1.0, 0.97, 0.99}, {0.97, 1.0, 0.99}});  // crosses near the corner
  paths.push_back({{1.0, 0.98, 0.96}, {0.96, 0.98, 1.0}});
  int face_jumps = 0;
  for (const Path& p : paths) {
    const int steps = 4000;
    glm::dvec3 prev_d = glm::normalize(p.a);
    glm::dvec3 prev_s = to_d(sample_seamless(cube, glm::vec3(prev_d)));
    glm::dvec3 prev_f = to_d(sample(cube, glm::vec3(prev_d)));
    bool face_jumped = false;
    for (int k = 1; k <= steps; ++k) {
      glm::dvec3 d = glm::normalize(glm::mix(p.a, p.b, double(k) / steps));
      glm::dvec3 s = to_d(sample_seamless(cube, glm::vec3(d)));
      glm::dvec3 fl = to_d(sample(cube, glm::vec3(d)));
      double chord = glm::length(d - prev_d);
      glm::dvec3 allowed = abs3(f_env(d) - f_env(prev_d)) + slope * chord + 1e-6;
      EXPECT_TRUE(le3(abs3(s - prev_s), allowed)) << "path " << (&p - paths.data()) << " step " << k;
      face_jumped |= !le3(abs3(fl - prev_f), allowed);
      prev_d = d, prev_s = s, prev_f = fl;
    }
    face_jumps += face_jumped;
  }
  // The same bound catches the per-face lookup's seam on every path.
  EXPECT_EQ(face_jumps, int(paths.size()));
}

TEST(Seamless, InsideAFaceIsThePerFaceLookupBitForBit) {
  const int n = 32;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> val(0, 1);
  std::array<ImageF, 6> faces;
  for (ImageF& f : faces) {
    f = ImageF(n, n, 3);
    for (float& v : f.values()) v = val(rng);
  }
  CubeMap cube = make_cube_map(faces);
  std::normal_distribution<float> g;
  int checked0 = 0, checked_mip = 0;
  // Inside at level k: the footprint's four texels in the face, s in [1/2, n_k - 1/2) texels
  // (with margin against the boundary's rounding).
  auto inside = [](glm::vec2 st, int nk) {
    float lo = 0.6f / float(nk), hi = 1.0f - 0.6f / float(nk);
    return st.x > lo && st.x < hi && st.y > lo && st.y < hi;
  };
  for (int k = 0; k < 20000; ++k) {
    glm::vec3 d{g(rng), g(rng), g(rng)};
    CubeCoord c = cube_face(d);
    if (!inside(c.st, n)) continue;
    glm::vec3 a = sample_seamless(cube, d), b = sample(cube, d);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.z, b.z);
    ++checked0;
    // Trilinear: the face texture's own sample (clamp, t flipped) at levels inside too.
    for (float lambda : {0.5f, 1.0f, 1.75f, 2.5f}) {
      int lo = int(std::floor(lambda)), hi = std::min(lo + 1, cube.faces[0].num_levels() - 1);
      if (!inside(c.st, n >> lo) || !inside(c.st, n >> hi)) continue;
      glm::vec3 s = sample_seamless(cube, d, lambda);
      glm::vec3 r = sample(cube.faces[size_t(c.face)], Sampler{Wrap::Clamp, Filter::Trilinear},
                           {c.st.x, 1.0f - c.st.y}, lambda);
      EXPECT_EQ(s.x, r.x);
      EXPECT_EQ(s.y, r.y);
      EXPECT_EQ(s.z, r.z);
      ++checked_mip;
    }
  }
  EXPECT_GT(checked0, 10000);
  EXPECT_GT(checked_mip, 10000);
}

TEST(Seamless, CubeCornerIsTheMeanOfItsThreeTexels) {
  // Direction (1, 1, 1): face +x (ties go to x) at s = 0, t = 0, so the footprint is +x's
  // texel at column 0 of the file's top row, +z's (file top row, last column: s = 1, t = 0)
  // and +y's (file bottom row, last column: s = 1, t = 1), and the missing fourth is their
  // mean: the result is the mean of the three. Our rows are bottom-up: file top = row n-1.
  for (int n : {1, 2, 5, 8}) {
    std::mt19937 rng(n);
    std::uniform_real_distribution<float> val(0, 1);
    std::array<ImageF, 6> faces;
    for (ImageF& f : faces) {
      f = ImageF(n, n, 3);
      for (float& v : f.values()) v = val(rng);
    }
    CubeMap cube = make_cube_map(faces);
    glm::vec3 expect = (cube.faces[0].texel(0, 0, n - 1) + cube.faces[4].texel(0, n - 1, n - 1) +
                        cube.faces[2].texel(0, n - 1, 0)) / 3.0f;
    glm::vec3 got = sample_seamless(cube, {1, 1, 1});
    EXPECT_NEAR(got.x, expect.x, 1e-6) << n;
    EXPECT_NEAR(got.y, expect.y, 1e-6) << n;
    EXPECT_NEAR(got.z, expect.z, 1e-6) << n;
    // The opposite corner (-1, -1, -1), by the table: -x: sc = rz, tc = -ry give s = 0, t = 1
    // (file bottom row, column 0); -y: sc = rx, tc = -rz give s = 0, t = 1 (bottom row,
    // column 0); -z: sc = -rx, tc = -ry give s = 1, t = 1 (bottom row, last column).
    expect = (cube.faces[1].texel(0, 0, 0) + cube.faces[3].texel(0, 0, 0) + cube.faces[5].texel(0, n - 1, 0)) / 3.0f;
    got = sample_seamless(cube, {-1, -1, -1});
    EXPECT_NEAR(got.x, expect.x, 1e-6) << n;
    EXPECT_NEAR(got.y, expect.y, 1e-6) << n;
    EXPECT_NEAR(got.z, expect.z, 1e-6) << n;
  }
}

TEST(Seamless, EdgeMidpointBlendsTheTwoFacesHalfAndHalf) {
  // Direction (1, 0, 1) (x wins the tie): +x at s = 0, t = 1/2; with n even the footprint is
  // rows n/2 - 1 and n/2 of +x's column 0 and, across the edge, of +z's last column (same
  // rows: both faces have t = -y), each weighted 1/4.
  const int n = 6;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> val(0, 1);
  std::array<ImageF, 6> faces;
  for (ImageF& f : faces) {
    f = ImageF(n, n, 3);
    for (float& v : f.values()) v = val(rng);
  }
  CubeMap cube = make_cube_map(faces);
  glm::vec3 expect = 0.25f * (cube.faces[0].texel(0, 0, n / 2 - 1) + cube.faces[0].texel(0, 0, n / 2) +
                              cube.faces[4].texel(0, n - 1, n / 2 - 1) + cube.faces[4].texel(0, n - 1, n / 2));
  for (glm::vec3 d : {glm::vec3(1, 0, 1), glm::vec3(1, 0, 1.0000001f)}) {  // from either face
    glm::vec3 got = sample_seamless(cube, d);
    EXPECT_NEAR(got.x, expect.x, 1e-5);
    EXPECT_NEAR(got.y, expect.y, 1e-5);
    EXPECT_NEAR(got.z, expect.z, 1e-5);
  }
}

TEST(Seamless, MipLevels) {
  // Level 0 of each face alternates c_f +- 1/4 in a checkerboard, so level 1 (2x2 means) is
  // exactly c_f. With lambda = 1 a footprint inside a face gives c_f; with every c_f equal,
  // every direction (edges, corners) gives it.
  const int n = 16;
  auto build = [&](std::array<float, 6> c) {
    std::array<ImageF, 6> faces;
    for (int f = 0; f < 6; ++f) {
      faces[size_t(f)] = ImageF(n, n, 3);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          for (int ch = 0; ch < 3; ++ch)
            faces[size_t(f)].pixel(i, j)[ch] = c[size_t(f)] + ((i + j + ch) % 2 ? 0.25f : -0.25f);
    }
    return make_cube_map(std::move(faces));
  };
  std::array<float, 6> cs{0.5f, 0.75f, 1.0f, 1.25f, 1.5f, 2.0f};
  CubeMap cube = build(cs);
  std::mt19937 rng(9);
  std::normal_distribution<float> g;
  int inside = 0;
  for (int k = 0; k < 3000; ++k) {
    glm::vec3 d{g(rng), g(rng), g(rng)};
    CubeCoord c = cube_face(d);
    float lo = 0.6f / (n / 2), hi = 1 - lo;
    if (!(c.st.x > lo && c.st.x < hi && c.st.y > lo && c.st.y < hi)) continue;
    ++inside;
    glm::vec3 v = sample_seamless(cube, d, 1.0f);
    float want = cs[size_t(c.face)];
    EXPECT_NEAR(v.x, want, 1e-6);
    EXPECT_NEAR(v.z, want, 1e-6);
    // Trilinear between levels 0 and 1 is linear in lambda.
    glm::vec3 v0 = sample_seamless(cube, d, 0.0f), vq = sample_seamless(cube, d, 0.25f);
    EXPECT_NEAR(vq.y, 0.75f * v0.y + 0.25f * want, 1e-5);
  }
  EXPECT_GT(inside, 1000);
  CubeMap uniform = build({0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f});
  for (glm::vec3 d : test_directions(rng, 2.0 / n, 1000)) {
    glm::vec3 v = sample_seamless(uniform, d, 1.0f);
    EXPECT_NEAR(v.x, 0.5f, 1e-6);
    EXPECT_NEAR(v.y, 0.5f, 1e-6);
    EXPECT_NEAR(sample_seamless(uniform, d, 1.5f).z, 0.5f, 1e-6);  // levels 1, 2 both 0.5
  }
  // Lambda beyond the last level: the 1x1 levels, each face's mean; at a face center that
  // face's mean alone, at (1, 1, 1) the mean of +x, +y, +z's means.
  std::mt19937 r2(1);
  std::uniform_real_distribution<float> val(0, 1);
  std::array<ImageF, 6> faces;
  std::array<double, 6> mean{};
  for (int f = 0; f < 6; ++f) {
    faces[size_t(f)] = ImageF(n, n, 3);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        float v = val(r2);
        for (int ch = 0; ch < 3; ++ch) faces[size_t(f)].pixel(i, j)[ch] = v;
        mean[size_t(f)] += v / double(n * n);
      }
  }
  CubeMap rnd = make_cube_map(faces);
  const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int f = 0; f < 6; ++f) EXPECT_NEAR(sample_seamless(rnd, axes[f], 50.0f).x, mean[size_t(f)], 1e-5);
  EXPECT_NEAR(sample_seamless(rnd, {1, 1, 1}, 50.0f).x, (mean[0] + mean[2] + mean[4]) / 3, 1e-5);
  // NaN lambda is level 0.
  EXPECT_EQ(sample_seamless(rnd, {0.3f, 0.2f, 1}, NAN).x, sample_seamless(rnd, {0.3f, 0.2f, 1}, 0.0f).x);
}

// ---- equirectangular and sphere-map coordinates ----

namespace {
// Inverse of equirect_coord: longitude phi = 2 pi (s - 1/2) from -z toward +x, latitude
// theta = pi (t - 1/2).
glm::dvec3 equirect_dir(double s, double t) {
  double phi = 2 * kPi * (s - 0.5), theta = kPi * (t - 0.5);
  return {std::sin(phi) * std::cos(theta), std::sin(theta), -std::cos(phi) * std::cos(theta)};
}
// Inverse of sphere_map_coord: (2s - 1, 2t - 1) is the mirror sphere's normal n seen from +z
// (n = normalize(r + z)), and r reflects the view direction -z about it: r = 2 nz n - z.
glm::dvec3 sphere_dir(double s, double t) {
  double nx = 2 * s - 1, ny = 2 * t - 1, nz = std::sqrt(std::max(0.0, 1 - nx * nx - ny * ny));
  return glm::dvec3(2 * nz * nx, 2 * nz * ny, 2 * nz * nz - 1);
}
}  // namespace

TEST(EnvironmentCoords, EquirectRoundTrips) {
  std::mt19937 rng(2);
  std::normal_distribution<double> g;
  for (int k = 0; k < 5000; ++k) {
    glm::dvec3 d = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
    glm::vec2 st = equirect_coord(glm::vec3(d));
    ASSERT_GE(st.x, 0.0f);
    ASSERT_LE(st.x, 1.0f);
    ASSERT_GE(st.y, 0.0f);
    ASSERT_LE(st.y, 1.0f);
    glm::dvec3 back = equirect_dir(st.x, st.y);
    EXPECT_LT(glm::length(back - d), 2e-6);
  }
  std::uniform_real_distribution<double> u(0.001, 0.999);
  for (int k = 0; k < 5000; ++k) {
    double s = u(rng), t = u(rng);
    glm::vec2 st = equirect_coord(glm::vec3(equirect_dir(s, t)));
    EXPECT_NEAR(st.x, s, 2e-6);
    // asin's condition number grows toward the poles: float y is off by ~1e-7.
    EXPECT_NEAR(st.y, t, 2e-6 + 1e-7 / (kPi * std::cos(kPi * (t - 0.5))));
  }
  auto at = [](glm::vec3 d) { return equirect_coord(d); };
  EXPECT_NEAR(at({0, 0, -1}).x, 0.5f, 1e-7);  // -z: the map's center
  EXPECT_NEAR(at({0, 0, -1}).y, 0.5f, 1e-7);
  EXPECT_NEAR(at({1, 0, 0}).x, 0.75f, 1e-7);
  EXPECT_NEAR(at({-1, 0, 0}).x, 0.25f, 1e-7);
  EXPECT_NEAR(at({0, 1, 0}).y, 1.0f, 1e-7);  // +y: the file's top row
  EXPECT_NEAR(at({0, -1, 0}).y, 0.0f, 1e-7);
}

TEST(EnvironmentCoords, SphereMapRoundTrips) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g;
  for (int k = 0; k < 5000; ++k) {
    glm::dvec3 d = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
    if (d.z < -0.999) continue;  // next to the rim point the inverse is ill-conditioned
    glm::vec2 st = sphere_map_coord(glm::vec3(d));
    EXPECT_LE(glm::length(glm::dvec2(st) - 0.5), 0.5 + 1e-6);
    EXPECT_LT(glm::length(sphere_dir(st.x, st.y) - d), 1e-4 / std::sqrt(1 + d.z));
  }
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 5000; ++k) {
    double s = u(rng), t = u(rng);
    if (std::hypot(s - 0.5, t - 0.5) > 0.49) continue;
    glm::vec2 st = sphere_map_coord(glm::vec3(sphere_dir(s, t)));
    EXPECT_NEAR(st.x, s, 2e-6);
    EXPECT_NEAR(st.y, t, 2e-6);
  }
  glm::vec2 c = sphere_map_coord({0, 0, 1});
  EXPECT_EQ(c.x, 0.5f);
  EXPECT_EQ(c.y, 0.5f);
  glm::vec2 side = sphere_map_coord({1, 0, 0});  // 45 degrees on the mirror sphere
  EXPECT_NEAR(side.x, 0.5 + 0.5 / std::sqrt(2.0), 1e-7);
  glm::vec2 rim = sphere_map_coord({0, 0, -1});
  EXPECT_NEAR(std::hypot(rim.x - 0.5, rim.y - 0.5), 0.5, 1e-7);
}

// ---- sampling the three kinds ----

namespace {
Texture random_texture(int w, int h, std::mt19937& rng) {
  std::uniform_real_distribution<float> val(0, 1);
  ImageF img(w, h, 3);
  for (float& v : img.values()) v = val(rng);
  return Texture(img);
}
void expect_vec(glm::vec3 a, glm::vec3 b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}
}  // namespace

TEST(EnvironmentSample, EquirectWrapsInLongitudeAndClampsAtThePoles) {
  std::mt19937 rng(6);
  const int w = 16, h = 8;
  Environment env;
  env.kind = EnvironmentKind::Equirect;
  env.map = random_texture(w, h, rng);
  // Texel centers give their texels.
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      expect_vec(sample_environment(env, glm::vec3(equirect_dir((i + 0.5) / w, (j + 0.5) / h))),
                 env.map.texel(0, i, j), 2e-4f);
  // +y (t = 1): the top row alone (clamped; REPEAT in t would mix in the bottom row). The
  // direction (0, 1, -1e-6) has s = 1/2 + atan2(0, 1e-6) / (2 pi) = 1/2: columns w/2 - 1 and
  // w/2 of row h - 1, half each.
  glm::vec3 pole = sample_environment(env, {0, 1, -1e-6f});
  expect_vec(pole, 0.5f * (env.map.texel(0, w / 2 - 1, h - 1) + env.map.texel(0, w / 2, h - 1)), 1e-5f);
  glm::vec3 south = sample_environment(env, {0, -1, -1e-6f});
  expect_vec(south, 0.5f * (env.map.texel(0, w / 2 - 1, 0) + env.map.texel(0, w / 2, 0)), 1e-5f);
  // +z (s = 1 = 0, t = 1/2): the first and last columns, rows h/2 - 1 and h/2, a quarter each.
  glm::vec3 seam = sample_environment(env, {0, 0, 1});
  expect_vec(seam,
             0.25f * (env.map.texel(0, 0, h / 2 - 1) + env.map.texel(0, w - 1, h / 2 - 1) + env.map.texel(0, 0, h / 2) +
                      env.map.texel(0, w - 1, h / 2)),
             1e-5f);
  // Lambda past the last level: the 1x1 level, the mean.
  glm::dvec3 mean(0);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) mean += glm::dvec3(env.map.texel(0, i, j)) / double(w * h);
  expect_vec(sample_environment(env, {0.3f, -0.4f, 0.2f}, 20.0f), glm::vec3(mean), 1e-5f);
}

TEST(EnvironmentSample, SphereMapTexelCentersAndBlackForBadDirections) {
  std::mt19937 rng(8);
  const int n = 16;
  Environment env;
  env.kind = EnvironmentKind::Sphere;
  env.map = random_texture(n, n, rng);
  int checked = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double s = (i + 0.5) / n, t = (j + 0.5) / n;
      if (std::hypot(s - 0.5, t - 0.5) > 0.45) continue;
      expect_vec(sample_environment(env, glm::vec3(sphere_dir(s, t))), env.map.texel(0, i, j), 2e-4f);
      ++checked;
    }
  EXPECT_GT(checked, 100);
  // (0, 0, 1) is the center, between the four middle texels.
  expect_vec(sample_environment(env, {0, 0, 1}),
             0.25f * (env.map.texel(0, n / 2 - 1, n / 2 - 1) + env.map.texel(0, n / 2, n / 2 - 1) +
                      env.map.texel(0, n / 2 - 1, n / 2) + env.map.texel(0, n / 2, n / 2)),
             1e-6f);
  Environment cube_env;
  cube_env.kind = EnvironmentKind::Cube;
  cube_env.cube = analytic_cube(4);
  for (const Environment* e : {&env, &cube_env}) {
    for (glm::vec3 bad : {glm::vec3(0), glm::vec3(NAN, 0, 1), glm::vec3(INFINITY, 0, 0), glm::vec3(1, -INFINITY, 0)})
      EXPECT_EQ(sample_environment(*e, bad), glm::vec3(0));
  }
  // A huge finite direction is a direction like any other.
  expect_vec(sample_environment(cube_env, {3e38f, 1e38f, -2e38f}), sample_environment(cube_env, {3, 1, -2}), 1e-6f);
  // The cube kind is the seamless lookup of the unit direction.
  EXPECT_EQ(sample_environment(cube_env, {0.2f, 0.9f, -0.4f}, 0.5f),
            sample_seamless(cube_env.cube, glm::normalize(glm::vec3(0.2f, 0.9f, -0.4f)), 0.5f));
}

// ---- through the loader ----

namespace {
fs::path scratch(const std::string& name) {
  const char* out = std::getenv("CGPIPE_TEST_OUT");
  fs::path dir = fs::path(out ? out : fs::temp_directory_path().string()) / "scene_environment_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}
// A binary PPM written by hand, top row first as the format says; rgb(x, y_from_top).
template <typename F>
void write_ppm_by_hand(const fs::path& path, int w, int h, F rgb) {
  std::ofstream f(path, std::ios::binary);
  f << "P6\n" << w << " " << h << "\n255\n";
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto c = rgb(x, y);
      f.put(char(c[0])).put(char(c[1])).put(char(c[2]));
    }
}
void write_text(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }
std::array<int, 3> byte_color(int x, int y, int salt) {
  return {(x * 37 + y * 11 + salt * 53) % 256, (x * 5 + y * 71 + salt * 29) % 256, (x * 91 + y * 3 + salt) % 256};
}
glm::vec3 as_color(std::array<int, 3> c) { return glm::vec3(c[0], c[1], c[2]) / 255.0f; }
}  // namespace

TEST(EnvironmentLoader, EquirectAndSphereScenes) {
  fs::path dir = scratch("maps");
  const int w = 12, h = 6, n = 10;
  write_ppm_by_hand(dir / "latlong.ppm", w, h, [](int x, int y) { return byte_color(x, y, 1); });
  write_ppm_by_hand(dir / "probe.ppm", n, n, [](int x, int y) { return byte_color(x, y, 2); });
  write_text(dir / "eq.json", R"({"environment": {"equirect": "latlong.ppm"}})");
  write_text(dir / "sp.json", R"({"environment": {"sphere": "probe.ppm"}})");

  Scene eq = load_scene((dir / "eq.json").string());
  ASSERT_TRUE(eq.environment);
  EXPECT_EQ(eq.environment->kind, EnvironmentKind::Equirect);
  // File row y (from the top) is t = 1 - (y + 1/2) / h: the top row looks up (+y).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      glm::dvec3 d = equirect_dir((x + 0.5) / w, 1.0 - (y + 0.5) / h);
      expect_vec(sample_environment(*eq.environment, glm::vec3(d)), as_color(byte_color(x, y, 1)), 2e-4f);
    }

  Scene sp = load_scene((dir / "sp.json").string());
  ASSERT_TRUE(sp.environment);
  EXPECT_EQ(sp.environment->kind, EnvironmentKind::Sphere);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double s = (x + 0.5) / n, t = 1.0 - (y + 0.5) / n;
      if (std::hypot(s - 0.5, t - 0.5) > 0.45) continue;
      expect_vec(sample_environment(*sp.environment, glm::vec3(sphere_dir(s, t))), as_color(byte_color(x, y, 2)),
                 2e-4f);
    }
}

TEST(EnvironmentLoader, CubeSceneIsSeamlessWithFileOrientation) {
  fs::path dir = scratch("cube");
  const int n = 4;
  const char* names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
  std::string list;
  for (int f = 0; f < 6; ++f) {
    write_ppm_by_hand(dir / (std::string(names[f]) + ".ppm"), n, n,
                      [f](int x, int y) { return byte_color(x, y, 10 + f); });
    list += std::string(f ? ", " : "") + "\"" + names[f] + ".ppm\"";
  }
  write_text(dir / "c.json", "{\"environment\": {\"cube\": [" + list + "]}}");
  Scene s = load_scene((dir / "c.json").string());
  ASSERT_TRUE(s.environment);
  EXPECT_EQ(s.environment->kind, EnvironmentKind::Cube);
  // (1, 1, 1): +x's file pixel (0, top), +z's (last, top), +y's (last, bottom): t = 0 is the
  // top row of every face file; their mean.
  glm::vec3 expect = (as_color(byte_color(0, 0, 10)) + as_color(byte_color(n - 1, 0, 14)) +
                      as_color(byte_color(n - 1, n - 1, 12))) / 3.0f;
  expect_vec(sample_environment(*s.environment, {1, 1, 1}), expect, 1e-6f);
}

TEST(EnvironmentLoader, TwoKindsAtOnceIsAnErrorWithItsLine) {
  const char* texts[] = {
      ("{\"image\": {},\n\"environment\": {\"cube\": [\"a\", \"b\", \"c\", \"d\", \"e\", \"f\"],\n"
       "\"equirect\": \"x.ppm\"}}"),
      "{\"image\": {},\n\"environment\": {\"equirect\": \"x.ppm\", \"sphere\": \"y.ppm\"}}",
      "{\"image\": {},\n\"environment\": {}}",
  };
  for (const char* text : texts) {
    try {
      load_scene_text(text, {.path = "inline.json", .allow_files = false});
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.line(), 2) << e.formatted();
      EXPECT_NE(e.message().find("exactly one"), std::string::npos) << e.formatted();
    }
  }
}
