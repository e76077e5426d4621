// 2D homogeneous transforms against hand-written matrices and their definitions, and
// window-to-viewport against SPEC.md section 4's formula.
#include "cgpipe/core/transform2d.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <numbers>

#include "test_util.hpp"

namespace cgpipe {
namespace {

using namespace xform2d;

glm::dmat3 rows3(std::initializer_list<double> v) {
  glm::dmat3 m(0.0);
  auto it = v.begin();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[c][r] = *it++;
  return m;
}
double diff(const Mat3d& a, const Mat3d& b) { return test::max_abs_diff3(a, b); }

TEST(Transform2d, AsWrittenOut) {
  EXPECT_EQ(diff(translate({3, -4}), rows3({1, 0, 3, 0, 1, -4, 0, 0, 1})), 0.0);
  EXPECT_EQ(diff(scale({2, 0.5}), rows3({2, 0, 0, 0, 0.5, 0, 0, 0, 1})), 0.0);
  double a = 30 * std::numbers::pi / 180;
  EXPECT_LT(diff(rotate(30), rows3({std::cos(a), -std::sin(a), 0,  //
                                    std::sin(a), std::cos(a), 0,   //
                                    0, 0, 1})),
            1e-15);
  EXPECT_EQ(diff(shear(2, 3), rows3({1, 2, 0, 3, 1, 0, 0, 0, 1})), 0.0);
  // Quarter turns are exact (integer drawings stay on the grid), counter-clockwise.
  EXPECT_EQ(apply(rotate(90), {5, 2}), Vec2d(-2, 5));
  EXPECT_EQ(apply(rotate(-90), {5, 2}), Vec2d(2, -5));
  EXPECT_EQ(apply(rotate(180), {5, 2}), Vec2d(-5, -2));
  EXPECT_EQ(apply(rotate(450), {5, 2}), Vec2d(-2, 5));
}

TEST(Transform2d, RotateAboutAPoint) {
  Pcg32 rng(51, 1);
  for (int i = 0; i < 2000; ++i) {
    Vec2d c(test::uniform(rng, -50, 50), test::uniform(rng, -50, 50));
    Vec2d p(test::uniform(rng, -50, 50), test::uniform(rng, -50, 50));
    double deg = test::uniform(rng, -400, 400);
    Mat3d m = rotate_about(deg, c);
    ASSERT_LT(glm::length(apply(m, c) - c), 1e-12);
    double a = deg * std::numbers::pi / 180;
    Vec2d d = p - c;
    Vec2d want = c + Vec2d(d.x * std::cos(a) - d.y * std::sin(a), d.x * std::sin(a) + d.y * std::cos(a));
    ASSERT_LT(glm::length(apply(m, p) - want), 1e-10);
    // Distances to the center are kept.
    ASSERT_NEAR(glm::length(apply(m, p) - c), glm::length(d), 1e-10);
  }
}

TEST(Transform2d, ShearAndReflectByDefinition) {
  Pcg32 rng(52, 1);
  for (int i = 0; i < 2000; ++i) {
    double shx = test::uniform(rng, -3, 3), shy = test::uniform(rng, -3, 3);
    Vec2d p(test::uniform(rng, -10, 10), test::uniform(rng, -10, 10));
    ASSERT_LT(glm::length(apply(shear(shx, shy), p) - Vec2d(p.x + shx * p.y, p.y + shy * p.x)), 1e-12);
    double ang = test::uniform(rng, 0, 2 * std::numbers::pi);
    Vec2d u(std::cos(ang), std::sin(ang));
    Mat3d r = reflect(u * test::uniform(rng, 0.1, 10));
    // p = a u + b u_perp  ->  a u - b u_perp.
    Vec2d perp(-u.y, u.x);
    double a = glm::dot(p, u), b = glm::dot(p, perp);
    ASSERT_LT(glm::length(apply(r, p) - (a * u - b * perp)), 1e-11);
    ASSERT_LT(diff(r * r, Mat3d(1.0)), 1e-14);
    // Directions ignore translation.
    ASSERT_LT(glm::length(apply_vector(translate({5, 5}) * r, p) - apply(r, p)), 1e-11);
  }
  // Across the x axis.
  EXPECT_LT(glm::length(apply(reflect({3, 0}), {2, 7}) - Vec2d(2, -7)), 1e-15);
}

TEST(Transform2d, WindowToViewportIsTheSpecFormula) {
  // SPEC 4: px = (x - min.x) * W / (max.x - min.x), likewise y, no half-pixel shift.
  Pcg32 rng(53, 1);
  for (int i = 0; i < 2000; ++i) {
    Vec2d wmin(test::uniform(rng, -100, 100), test::uniform(rng, -100, 100));
    Vec2d wmax = wmin + Vec2d(test::uniform(rng, 0.1, 300), test::uniform(rng, 0.1, 300));
    double w = double(rng.uniform_int(1, 4000)), h = double(rng.uniform_int(1, 4000));
    Mat3d m = window_to_viewport(wmin, wmax, {0, 0}, {w, h});
    Vec2d p(test::uniform(rng, -200, 400), test::uniform(rng, -200, 400));
    Vec2d want((p.x - wmin.x) * w / (wmax.x - wmin.x), (p.y - wmin.y) * h / (wmax.y - wmin.y));
    ASSERT_LT(glm::length(apply(m, p) - want), 1e-9 * (1 + glm::length(want)));
    ASSERT_LT(glm::length(apply(m, wmin)), 1e-9 * w);
    ASSERT_LT(glm::length(apply(m, wmax) - Vec2d(w, h)), 1e-9 * (w + h));
  }
  // A general viewport, and a flipped window (max < min mirrors).
  Mat3d m = window_to_viewport({0, 0}, {10, 20}, {100, 50}, {200, 90});
  EXPECT_LT(glm::length(apply(m, {5, 10}) - Vec2d(150, 70)), 1e-12);
  Mat3d f = window_to_viewport({10, 0}, {0, 10}, {0, 0}, {100, 100});
  EXPECT_LT(glm::length(apply(f, {10, 0}) - Vec2d(0, 0)), 1e-12);
  EXPECT_LT(glm::length(apply(f, {0, 10}) - Vec2d(100, 100)), 1e-12);
  // The default window [0,0]-[W,H] is the identity.
  EXPECT_LT(diff(window_to_viewport({0, 0}, {320, 240}, {0, 0}, {320, 240}), Mat3d(1.0)), 0.0 + 1e-15);
}

TEST(Transform2d, CompositionOrder) {
  // [rotate 90, scale (2, 1)] applies the scale first: (1, 0) -> (2, 0) -> (0, 2).
  Mat3d m = rotate(90) * scale({2, 1});
  EXPECT_EQ(apply(m, {1, 0}), Vec2d(0, 2));
  Mat3d n = scale({2, 1}) * rotate(90);
  EXPECT_EQ(apply(n, {1, 0}), Vec2d(0, 1));
  // Inverses compose in reverse order.
  Mat3d t = translate({3, 4}) * rotate(37) * scale({2, 5});
  Mat3d inv = scale({0.5, 0.2}) * rotate(-37) * translate({-3, -4});
  EXPECT_LT(diff(t * inv, Mat3d(1.0)), 1e-14);
  EXPECT_LT(diff(glm::inverse(t), inv), 1e-14);
}

}  // namespace
}  // namespace cgpipe
