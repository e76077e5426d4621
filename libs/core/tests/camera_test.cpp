// Projection matrices against the red book's formulas written out, against glm's RH_NO
// versions, and against what they must do to the corners of the view volume.
#include "cgpipe/core/camera.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <numbers>

#include "cgpipe/core/error.hpp"
#include "test_util.hpp"

namespace cgpipe {
namespace {

using test::max_abs_diff4;
using test::rows4;

glm::dvec3 project(const glm::mat4& m, glm::dvec3 p) {
  glm::dvec4 c = glm::dmat4(m) * glm::dvec4(p, 1);
  return glm::dvec3(c) / c.w;
}

TEST(Camera, PerspectiveIsGluPerspective) {
  struct P {
    double fov, aspect, n, f;
  };
  for (P p : {P{45, 4.0 / 3, 0.1, 100}, P{90, 1, 1, 2}, P{10, 0.5, 0.01, 1e4}, P{170, 2, 3, 7}}) {
    double f = 1 / std::tan(p.fov * std::numbers::pi / 360);
    glm::dmat4 want = rows4({f / p.aspect, 0, 0, 0,                                    //
                             0, f, 0, 0,                                               //
                             0, 0, (p.f + p.n) / (p.n - p.f), 2 * p.f * p.n / (p.n - p.f),  //
                             0, 0, -1, 0});
    glm::mat4 m = perspective(float(p.fov), float(p.aspect), float(p.n), float(p.f));
    EXPECT_LT(max_abs_diff4(m, want), 1e-6 * (1 + std::abs(want[2][2]) + std::abs(want[3][2])));
    EXPECT_LT(max_abs_diff4(m, glm::perspectiveRH_NO(glm::radians(p.fov), p.aspect, p.n, p.f)),
              1e-5 * (1 + std::abs(want[3][2])));
    // The near plane goes to depth -1, the far plane to +1, the top of the view at the
    // near plane to y = +1.
    double top = p.n * std::tan(p.fov * std::numbers::pi / 360);
    glm::dvec3 c = project(m, {-top * p.aspect, top, -p.n});
    EXPECT_NEAR(c.x, -1, 1e-5);
    EXPECT_NEAR(c.y, 1, 1e-5);
    EXPECT_NEAR(c.z, -1, 1e-4);
    EXPECT_NEAR(project(m, {0, 0, -p.f}).z, 1, 1e-4);
    // gluPerspective is the symmetric glFrustum.
    EXPECT_LT(max_abs_diff4(m, frustum(float(-top * p.aspect), float(top * p.aspect), float(-top),
                                       float(top), float(p.n), float(p.f))),
              1e-4 * (1 + std::abs(want[3][2])));
  }
}

TEST(Camera, OrthographicIsGlOrtho) {
  double l = -3, r = 5, b = -1, t = 2, n = 0.5, f = 20;
  glm::dmat4 want = rows4({2 / (r - l), 0, 0, -(r + l) / (r - l),  //
                           0, 2 / (t - b), 0, -(t + b) / (t - b),  //
                           0, 0, -2 / (f - n), -(f + n) / (f - n),  //
                           0, 0, 0, 1});
  glm::mat4 m = orthographic(float(l), float(r), float(b), float(t), float(n), float(f));
  EXPECT_LT(max_abs_diff4(m, want), 1e-7);
  EXPECT_LT(max_abs_diff4(m, glm::orthoRH_NO(l, r, b, t, n, f)), 1e-6);
  // The corners of the box go to the corners of the NDC cube.
  for (int i = 0; i < 8; ++i) {
    glm::dvec3 p(i & 1 ? r : l, i & 2 ? t : b, i & 4 ? -f : -n);
    glm::dvec3 c = project(m, p);
    EXPECT_NEAR(c.x, i & 1 ? 1 : -1, 1e-6);
    EXPECT_NEAR(c.y, i & 2 ? 1 : -1, 1e-6);
    EXPECT_NEAR(c.z, i & 4 ? 1 : -1, 1e-6);
  }
  // glOrtho allows near < 0 and near > far.
  EXPECT_NO_THROW(orthographic(-1, 1, -1, 1, -5, 5));
  EXPECT_NEAR(project(orthographic(-1, 1, -1, 1, 5, -5), {0, 0, -5}).z, -1, 1e-6);
}

TEST(Camera, FrustumIsGlFrustum) {
  double l = -1, r = 3, b = -2, t = 0.5, n = 1.5, f = 50;
  glm::dmat4 want = rows4({2 * n / (r - l), 0, (r + l) / (r - l), 0,       //
                           0, 2 * n / (t - b), (t + b) / (t - b), 0,       //
                           0, 0, -(f + n) / (f - n), -2 * f * n / (f - n),  //
                           0, 0, -1, 0});
  glm::mat4 m = frustum(float(l), float(r), float(b), float(t), float(n), float(f));
  EXPECT_LT(max_abs_diff4(m, want), 1e-6);
  EXPECT_LT(max_abs_diff4(m, glm::frustumRH_NO(l, r, b, t, n, f)), 1e-5);
  // The near window's corners and the far window's (scaled by f / n) go to the NDC cube.
  for (int i = 0; i < 8; ++i) {
    double d = i & 4 ? f : n;
    glm::dvec3 p((i & 1 ? r : l) * d / n, (i & 2 ? t : b) * d / n, -d);
    glm::dvec3 c = project(m, p);
    EXPECT_NEAR(c.x, i & 1 ? 1 : -1, 1e-5);
    EXPECT_NEAR(c.y, i & 2 ? 1 : -1, 1e-5);
    EXPECT_NEAR(c.z, i & 4 ? 1 : -1, 1e-4);
  }
}

TEST(Camera, LookAtIsGluLookAt) {
  Pcg32 rng(31, 1);
  for (int i = 0; i < 2000; ++i) {
    glm::dvec3 eye = test::random_vec(rng, -10, 10), target = test::random_vec(rng, -10, 10);
    glm::dvec3 up = test::random_unit(rng);
    glm::dvec3 fwd = glm::normalize(target - eye);
    if (glm::length(target - eye) < 0.1 || std::abs(glm::dot(fwd, up)) > 0.99) continue;
    glm::mat4 v = look_at(glm::vec3(eye), glm::vec3(target), glm::vec3(up));
    ASSERT_LT(max_abs_diff4(v, glm::lookAtRH(glm::vec3(eye), glm::vec3(target), glm::vec3(up))),
              1e-4);
    // The eye goes to the origin, the target onto -z at its distance, up into y >= 0 of the
    // x = 0 plane; the rotation is proper and orthonormal.
    glm::dvec3 e = project(v, eye), tg = project(v, target);
    ASSERT_LT(glm::length(e), 1e-4);
    ASSERT_LT(glm::length(tg - glm::dvec3(0, 0, -glm::length(target - eye))), 1e-4);
    glm::dvec3 u = glm::dmat3(glm::mat3(v)) * up;
    ASSERT_NEAR(u.x, 0, 1e-5);
    ASSERT_GT(u.y, 0);
    glm::dmat3 r = glm::dmat3(glm::mat3(v));
    ASSERT_LT(test::max_abs_diff3(glm::transpose(r) * r, glm::dmat3(1.0)), 1e-5);
    ASSERT_NEAR(glm::determinant(r), 1, 1e-5);
  }
  // The default OpenGL camera: at the origin looking down -z with y up is the identity.
  EXPECT_LT(max_abs_diff4(look_at({0, 0, 0}, {0, 0, -1}, {0, 1, 0}), glm::dmat4(1.0)), 1e-7);
}

TEST(Camera, BadParametersThrow) {
  EXPECT_THROW(look_at({1, 2, 3}, {1, 2, 3}, {0, 1, 0}), Error);
  EXPECT_THROW(look_at({0, 0, 0}, {0, 5, 0}, {0, 1, 0}), Error);
  EXPECT_THROW(look_at({0, 0, 0}, {0, 0, -1}, {0, 0, 0}), Error);
  EXPECT_THROW(look_at({0, 0, std::nanf("")}, {0, 0, -1}, {0, 1, 0}), Error);
  EXPECT_THROW(perspective(0, 1, 0.1f, 10), Error);
  EXPECT_THROW(perspective(180, 1, 0.1f, 10), Error);
  EXPECT_THROW(perspective(45, 0, 0.1f, 10), Error);
  EXPECT_THROW(perspective(45, 1, 0, 10), Error);
  EXPECT_THROW(perspective(45, 1, 10, 10), Error);
  EXPECT_THROW(perspective(45, 1, 1, INFINITY), Error);
  EXPECT_THROW(perspective(std::nanf(""), 1, 1, 10), Error);
  EXPECT_THROW(orthographic(1, 1, 0, 1, 0, 1), Error);
  EXPECT_THROW(orthographic(0, 1, 0, 1, 2, 2), Error);
  EXPECT_THROW(frustum(0, 1, 0, 1, -1, 2), Error);
  EXPECT_THROW(frustum(0, 1, 1, 1, 1, 2), Error);
}

TEST(Camera, ViewportMapsNdcToWindowWithDepthZeroToOne) {
  Viewport vp{.x = 10, .y = 20, .width = 640, .height = 480};
  glm::mat4 m = window_from_ndc(vp);
  EXPECT_LT(max_abs_diff4(m, rows4({320, 0, 0, 330,  //
                                    0, 240, 0, 260,  //
                                    0, 0, 0.5, 0.5,  //
                                    0, 0, 0, 1})),
            0.0 + 1e-9);
  EXPECT_LT(glm::length(project(m, {-1, -1, -1}) - glm::dvec3(10, 20, 0)), 1e-9);
  EXPECT_LT(glm::length(project(m, {1, 1, 1}) - glm::dvec3(650, 500, 1)), 1e-9);
  // The same through window_from_clip, for clip points with any w.
  Pcg32 rng(32, 1);
  for (int i = 0; i < 1000; ++i) {
    glm::dvec4 c(test::random_vec(rng, -3, 3), test::uniform(rng, 0.5, 4));
    glm::dvec3 want = project(m, glm::dvec3(c) / c.w);
    glm::vec3 got = window_from_clip(vp, glm::vec4(c));
    ASSERT_LT(glm::length(glm::dvec3(got) - want), 1e-3);
  }
  // A custom depth range (glDepthRange(0.25, 0.75)).
  Viewport d{.x = 0, .y = 0, .width = 2, .height = 2, .depth_near = 0.25f, .depth_far = 0.75f};
  EXPECT_NEAR(project(window_from_ndc(d), {0, 0, -1}).z, 0.25, 1e-7);
  EXPECT_NEAR(project(window_from_ndc(d), {0, 0, 1}).z, 0.75, 1e-7);
  EXPECT_NEAR(window_from_clip(d, {0, 0, 2, 2}).z, 0.75f, 1e-7f);
}

}  // namespace
}  // namespace cgpipe
