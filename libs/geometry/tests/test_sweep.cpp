// Sweeps and revolutions: frames, twist, cylinder area, sphere volume (sweep.hpp).
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/sweep.hpp"
#include "cgpipe/mesh/topology.hpp"

using namespace cgpipe;
using namespace cgpipe::geometry;

namespace {
constexpr double kPi = std::numbers::pi;

// A helix of radius a and pitch 2πb sampled analytically: C(t) = (a cos t, a sin t, b t).
SpineSamples helix(double a, double b, double turns, size_t n) {
  SpineSamples s;
  for (size_t i = 0; i < n; ++i) {
    const double t = 2 * kPi * turns * double(i) / double(n - 1);
    s.points.push_back(Point(a * std::cos(t), a * std::sin(t), b * t));
    s.tangents.push_back(glm::normalize(Point(-a * std::sin(t), a * std::cos(t), b)));
    s.second.push_back(Point(-a * std::cos(t), -a * std::sin(t), 0));
  }
  return s;
}

std::vector<glm::dvec2> circle(double r, int n) {
  std::vector<glm::dvec2> c;
  for (int i = 0; i < n; ++i) c.push_back(r * glm::dvec2(std::cos(2 * kPi * i / n), std::sin(2 * kPi * i / n)));
  return c;
}
}  // namespace

TEST(Sweep, RotationMinimizingFramesStayOrthonormalOnRandomSpines) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> d(-1, 1);
  auto check = [](const std::vector<Frame>& f) {
    for (const Frame& fr : f) {
      EXPECT_NEAR(glm::length(fr.normal), 1, 1e-12);
      EXPECT_NEAR(glm::length(fr.binormal), 1, 1e-12);
      EXPECT_NEAR(glm::dot(fr.normal, fr.tangent), 0, 1e-12);
      EXPECT_NEAR(glm::dot(fr.binormal, fr.tangent), 0, 1e-12);
      EXPECT_LT(glm::length(glm::cross(fr.normal, fr.binormal) - fr.tangent), 1e-12);
    }
    // No flips: on a densely sampled smooth spine consecutive normals stay close.
    for (size_t i = 0; i + 1 < f.size(); ++i) EXPECT_GT(glm::dot(f[i].normal, f[i + 1].normal), 0.99);
  };
  for (int c = 0; c < 50; ++c) {
    // Random smooth closed curves: low-frequency Fourier sums, analytic tangents.
    double a[3][3], ph[3][3];
    for (auto& row : a) for (double& x : row) x = d(rng);
    for (auto& row : ph) for (double& x : row) x = 3 * d(rng);
    SpineSamples s;
    for (int i = 0; i < 2000; ++i) {
      const double t = 2 * kPi * i / 1999.0;
      Point p(0.0), dp(0.0);
      for (int ax = 0; ax < 3; ++ax)
        for (int k = 0; k < 3; ++k) {
          p[ax] += a[ax][k] * std::sin((k + 1) * t + ph[ax][k]);
          dp[ax] += a[ax][k] * (k + 1) * std::cos((k + 1) * t + ph[ax][k]);
        }
      s.points.push_back(p);
      s.tangents.push_back(glm::normalize(dp));
    }
    check(rotation_minimizing_frames(s, Point(d(rng), d(rng), d(rng))));
  }
  // From a Bezier spine (an S-shaped cubic pair), uniform and by arc length.
  PiecewiseBezier curve{3, {Point(0, 0, 0), Point(1, 0, 0), Point(1, 1, 0.5), Point(2, 1, 1),
                            Point(3, 1, 1.5), Point(3, 0, 2), Point(4, 0, 2)}};
  check(rotation_minimizing_frames(sample_spine(curve, 500, false)));
  check(rotation_minimizing_frames(sample_spine(curve, 500, true)));
}

TEST(Sweep, HelixTwistRmfVersusFrenet) {
  const double a = 1.0, b = 0.5, turns = 2;
  const SpineSamples s = helix(a, b, turns, 2001);
  const double tau = b / (a * a + b * b);
  const double length = 2 * kPi * turns * std::sqrt(a * a + b * b);
  const double frenet = total_twist(frenet_frames(s));
  const double rmf = total_twist(rotation_minimizing_frames(s));
  EXPECT_NEAR(frenet, tau * length, 1e-3 * tau * length);  // Frenet twists by ∫τ ds
  EXPECT_LT(rmf, 1e-4 * frenet);
  // The RMF's normal turns about the tangent at −τ relative to Frenet's: after the whole helix
  // the two differ by the angle τ·L (mod 2π).
  const auto fr = frenet_frames(s);
  const auto rm = rotation_minimizing_frames(s, fr[0].normal);
  const Frame& fe = fr.back();
  const Frame& re = rm.back();
  const double ang = std::atan2(glm::dot(glm::cross(re.normal, fe.normal), fe.tangent), glm::dot(re.normal, fe.normal));
  const double want = std::remainder(tau * length, 2 * kPi);
  EXPECT_NEAR(std::remainder(ang - want, 2 * kPi), 0.0, 2e-3);
}

TEST(Sweep, StraightSweepOfACircleIsACylinder) {
  const double r = 0.5, h = 3.0;
  const int n = 96;
  const SpineSamples spine = polyline_spine(std::vector<Point>{Point(0, 0, 0), Point(0, h / 2, 0), Point(0, h, 0)});
  const mesh::IndexedMesh m = sweep(circle(r, n), spine);
  m.check();
  const mesh::MeshInfo info = mesh::mesh_info(m);
  EXPECT_TRUE(info.closed);
  EXPECT_TRUE(info.manifold);
  EXPECT_TRUE(info.oriented);
  EXPECT_EQ(info.genus, 0);
  // Exact for the inscribed n-gon prism; within tessellation error of the cylinder.
  const double ngon_area = 0.5 * n * r * r * std::sin(2 * kPi / n);
  const double ngon_perimeter = 2 * n * r * std::sin(kPi / n);
  EXPECT_NEAR(info.area, ngon_perimeter * h + 2 * ngon_area, 1e-4);
  EXPECT_NEAR(info.area, 2 * kPi * r * h + 2 * kPi * r * r, 2e-3 * (2 * kPi * r * h));
  ASSERT_TRUE(info.volume.has_value());
  EXPECT_NEAR(*info.volume, ngon_area * h, 1e-4);  // positive: outward orientation
  // Side normals are radial.
  for (uint32_t c = 0; c < m.num_corners(); ++c) {
    const glm::vec3 nn = m.normals.values[m.normals.indices[c]];
    const glm::vec3 p = m.positions[m.face_vertices[c]];
    if (std::abs(nn.y) < 0.5) {
      EXPECT_NEAR(nn.x, p.x / r, 1e-4);
      EXPECT_NEAR(nn.z, p.z / r, 1e-4);
    }
  }
  // An open section without caps: an open tube strip; not closed.
  const mesh::IndexedMesh open = sweep(circle(r, n), spine, {.closed_section = false});
  EXPECT_FALSE(mesh::mesh_info(open).closed);
}

TEST(Sweep, ScaleAndTwistAlongTheSpine) {
  const SpineSamples spine = polyline_spine(std::vector<Point>{Point(0, 0, 0), Point(0, 0, 1), Point(0, 0, 2)});
  const std::vector<glm::dvec2> sq{{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  const mesh::IndexedMesh m = sweep(sq, spine, {.scale_begin = 1, .scale_end = 2, .twist_degrees = 90});
  const auto f = rotation_minimizing_frames(spine);
  // End ring: section point 0 rotated by 90° and scaled by 2, in the last frame.
  const Point want = f[2].origin + 2.0 * (0.0 * f[2].normal + 1.0 * f[2].binormal);
  EXPECT_LT(glm::length(Point(m.positions[8]) - want), 1e-6);
  const Point mid = f[1].origin + 1.5 * (std::cos(kPi / 4) * f[1].normal + std::sin(kPi / 4) * f[1].binormal);
  EXPECT_LT(glm::length(Point(m.positions[4]) - mid), 1e-6);
  EXPECT_TRUE(mesh::mesh_info(m).closed);
  EXPECT_THROW(sweep(std::vector<glm::dvec2>{{0, 0}, {1, 0}}, spine), Error);
  EXPECT_THROW(polyline_spine(std::vector<Point>{Point(1, 1, 1), Point(1, 1, 1)}), Error);
}

TEST(Revolution, HalfCircleMakesASphere) {
  const double r = 1.5;
  for (int n : {16, 64}) {
    std::vector<glm::dvec2> profile;
    for (int i = 0; i <= n; ++i) {
      const double phi = -kPi / 2 + kPi * i / n;
      profile.push_back({i == 0 || i == n ? 0.0 : r * std::cos(phi), r * std::sin(phi)});
    }
    const mesh::IndexedMesh m = revolve(profile, {.segments = 2 * n});
    m.check();
    const mesh::MeshInfo info = mesh::mesh_info(m);
    EXPECT_TRUE(info.closed) << n;
    EXPECT_TRUE(info.manifold);
    EXPECT_EQ(info.genus, 0);
    ASSERT_TRUE(info.volume.has_value());
    const double v = 4.0 / 3.0 * kPi * r * r * r;
    // Inscribed polyhedron: slightly less than the sphere, error O(1/n²).
    EXPECT_LT(*info.volume, v);
    EXPECT_GT(*info.volume, v * (1 - 8.0 / (n * n)));
    EXPECT_EQ(info.vertices, uint32_t((n - 1) * 2 * n + 2));  // poles welded
    // Normals point outward (radially).
    for (uint32_t i = 0; i < m.num_vertices(); ++i)
      EXPECT_GT(glm::dot(m.normals.values[i], glm::normalize(m.positions[i])), 0.99f);
  }
  // A partial revolution is open; a quarter of a cylinder of radius 1, height 2.
  const mesh::IndexedMesh q = revolve(std::vector<glm::dvec2>{{1, 0}, {1, 2}}, {.angle_degrees = 90, .segments = 64});
  EXPECT_NEAR(mesh::mesh_info(q).area, 2 * kPi / 4 * 2, 2e-3);
  EXPECT_THROW(revolve(std::vector<glm::dvec2>{{-1, 0}, {1, 1}}), Error);
  EXPECT_THROW(revolve(std::vector<glm::dvec2>{{1, 0}, {1, 1}}, {.angle_degrees = 0}), Error);
}
