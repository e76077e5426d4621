// 3D transforms against hand-written matrices, Rodrigues' vector formula, point-by-point
// composition, and the defining property of the normal matrix.
#include "cgpipe/core/transform3d.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <numbers>

#include "cgpipe/core/error.hpp"
#include "test_util.hpp"

namespace cgpipe {
namespace {

using test::max_abs_diff3;
using test::max_abs_diff4;
using test::rows4;
using namespace xform3d;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Transform3d, TranslateScaleAsWrittenOut) {
  EXPECT_EQ(max_abs_diff4(translate({2, -3, 5}), rows4({1, 0, 0, 2,  //
                                                        0, 1, 0, -3,  //
                                                        0, 0, 1, 5,   //
                                                        0, 0, 0, 1})),
            0.0);
  EXPECT_EQ(max_abs_diff4(scale({2, -3, 0.5f}), rows4({2, 0, 0, 0,   //
                                                       0, -3, 0, 0,  //
                                                       0, 0, 0.5, 0,  //
                                                       0, 0, 0, 1})),
            0.0);
}

TEST(Transform3d, AxisRotationsAsWrittenOut) {
  for (double deg : {0.0, 17.0, 90.0, -135.0, 180.0, 270.0, 400.0}) {
    double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
    EXPECT_LT(max_abs_diff4(rotate_x(float(deg)), rows4({1, 0, 0, 0,   //
                                                         0, c, -s, 0,  //
                                                         0, s, c, 0,   //
                                                         0, 0, 0, 1})),
              1e-7);
    EXPECT_LT(max_abs_diff4(rotate_y(float(deg)), rows4({c, 0, s, 0,   //
                                                         0, 1, 0, 0,   //
                                                         -s, 0, c, 0,  //
                                                         0, 0, 0, 1})),
              1e-7);
    EXPECT_LT(max_abs_diff4(rotate_z(float(deg)), rows4({c, -s, 0, 0,  //
                                                         s, c, 0, 0,   //
                                                         0, 0, 1, 0,   //
                                                         0, 0, 0, 1})),
              1e-7);
  }
  // Right-handed: a quarter turn about z takes x to y, about x takes y to z, about y z to x,
  // exactly.
  EXPECT_EQ(apply_point(rotate_z(90), {1, 0, 0}), Vec3f(0, 1, 0));
  EXPECT_EQ(apply_point(rotate_x(90), {0, 1, 0}), Vec3f(0, 0, 1));
  EXPECT_EQ(apply_point(rotate_y(90), {0, 0, 1}), Vec3f(1, 0, 0));
  EXPECT_EQ(apply_point(rotate_y(-270), {0, 0, 1}), Vec3f(1, 0, 0));
}

// Rodrigues' formula in vector form: v cos + (k x v) sin + k (k.v)(1 - cos), unit k.
glm::dvec3 rodrigues(glm::dvec3 v, glm::dvec3 k, double deg) {
  double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
  return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1 - c);
}

TEST(Transform3d, RotateAboutAxisMatchesRodrigues) {
  Pcg32 rng(7, 1);
  for (int i = 0; i < 5000; ++i) {
    glm::dvec3 k = test::random_unit(rng);
    double len = test::uniform(rng, 0.01, 100);  // the axis need not be unit
    double deg = test::uniform(rng, -720, 720);
    glm::dvec3 v = test::random_vec(rng, -10, 10);
    Mat4f m = rotate(float(deg), Vec3f(k * len));
    glm::dvec3 want = rodrigues(v, k, double(float(deg)));
    glm::dvec3 got(apply_point(m, Vec3f(v)));
    ASSERT_LT(glm::length(got - want), 2e-5 * (1 + glm::length(v))) << i;
    // And the third implementation, glm's own (radians).
    ASSERT_LT(max_abs_diff4(m, glm::rotate(glm::dmat4(1.0), double(float(deg)) * kDeg, k)), 2e-6);
  }
  // The coordinate axes give the axis rotations.
  EXPECT_LT(max_abs_diff4(rotate(33, {2, 0, 0}), rotate_x(33)), 1e-7);
  EXPECT_LT(max_abs_diff4(rotate(33, {0, 5, 0}), rotate_y(33)), 1e-7);
  EXPECT_LT(max_abs_diff4(rotate(33, {0, 0, 0.1f}), rotate_z(33)), 1e-7);
}

TEST(Transform3d, RotateAboutPointFixesTheAxisAndRotatesAroundIt) {
  Pcg32 rng(8, 1);
  for (int i = 0; i < 2000; ++i) {
    glm::dvec3 k = test::random_unit(rng);
    glm::dvec3 q = test::random_vec(rng, -5, 5);
    double deg = double(float(test::uniform(rng, -360, 360)));
    Mat4f m = rotate_about(float(deg), Vec3f(k), Vec3f(q));
    // Points on the axis stay put.
    glm::dvec3 on_axis = q + k * test::uniform(rng, -3, 3);
    ASSERT_LT(glm::length(glm::dvec3(apply_point(m, Vec3f(on_axis))) - on_axis), 2e-5);
    // Any point turns about the axis: p' = q + R(p - q).
    glm::dvec3 p = test::random_vec(rng, -5, 5);
    glm::dvec3 want = q + rodrigues(p - q, k, deg);
    ASSERT_LT(glm::length(glm::dvec3(apply_point(m, Vec3f(p))) - want), 5e-5) << i;
  }
}

TEST(Transform3d, ShearFollowsItsDefinition) {
  Shear s{.xy = 0.5f, .xz = -1, .yx = 2, .yz = 0.25f, .zx = -0.5f, .zy = 3};
  Mat4f m = shear(s);
  EXPECT_EQ(max_abs_diff4(m, rows4({1, 0.5, -1, 0,   //
                                    2, 1, 0.25, 0,   //
                                    -0.5, 3, 1, 0,   //
                                    0, 0, 0, 1})),
            0.0);
  Vec3f p(1.5f, -2, 4);
  Vec3f want(p.x + s.xy * p.y + s.xz * p.z, p.y + s.yx * p.x + s.yz * p.z,
             p.z + s.zx * p.x + s.zy * p.y);
  EXPECT_LT(glm::length(apply_point(m, p) - want), 1e-6f);
  // A single shear moves points parallel to one axis only: volume is kept (det 1).
  EXPECT_NEAR(glm::determinant(shear({.xy = 3})), 1.0f, 1e-6f);
}

TEST(Transform3d, ReflectAcrossPlane) {
  Pcg32 rng(9, 1);
  for (int i = 0; i < 2000; ++i) {
    glm::dvec3 n = test::random_unit(rng);
    glm::dvec3 q = test::random_vec(rng, -5, 5);
    Mat4f m = reflect(Vec3f(q), Vec3f(n * test::uniform(rng, 0.1, 10)));
    glm::dvec3 p = test::random_vec(rng, -5, 5);
    glm::dvec3 want = p - 2 * glm::dot(p - q, n) * n;
    ASSERT_LT(glm::length(glm::dvec3(apply_point(m, Vec3f(p))) - want), 2e-5);
    // Mirror images: twice is the identity, the determinant is -1.
    ASSERT_LT(max_abs_diff4(m * m, glm::mat4(1.0f)), 5e-5);
    ASSERT_NEAR(glm::determinant(glm::dmat3(glm::mat3(m))), -1.0, 1e-5);
  }
  // The plane z = 2: (1, 2, 5) goes to (1, 2, -1).
  EXPECT_LT(glm::length(apply_point(reflect({0, 0, 2}, {0, 0, 1}), {1, 2, 5}) - Vec3f(1, 2, -1)),
            1e-6f);
}

TEST(Transform3d, DegenerateAxesAndNormalsThrow) {
  EXPECT_THROW(rotate(30, {0, 0, 0}), Error);
  EXPECT_THROW(rotate(30, {0, std::nanf(""), 1}), Error);
  EXPECT_THROW(rotate_about(30, {0, 0, 0}, {1, 2, 3}), Error);
  EXPECT_THROW(reflect({1, 2, 3}, {0, 0, 0}), Error);
  EXPECT_THROW(reflect({1, 2, 3}, {INFINITY, 0, 0}), Error);
}

TEST(Transform3d, ComposeAppliesLastListedFirst) {
  Mat4f t = translate({1, 2, 3}), r = rotate_z(90), s = scale({2, 1, 1});
  // SPEC: [translate, rotate, scale] scales the object first, then rotates, then translates.
  Vec3f p(1, 0, 0);
  Vec3f by_hand = apply_point(t, apply_point(r, apply_point(s, p)));  // (2,0,0)->(0,2,0)->(1,4,3)
  EXPECT_LT(glm::length(by_hand - Vec3f(1, 4, 3)), 1e-6f);
  EXPECT_LT(glm::length(apply_point(compose({t, r, s}), p) - by_hand), 1e-6f);
  EXPECT_EQ(compose({}), glm::mat4(1.0f));

  Pcg32 rng(10, 1);
  for (int i = 0; i < 1000; ++i) {
    std::vector<Mat4f> list;
    int n = int(rng.uniform_int(1, 6));
    for (int j = 0; j < n; ++j) {
      switch (rng.uniform_int(0, 3)) {
        case 0: list.push_back(translate(Vec3f(test::random_vec(rng, -3, 3)))); break;
        case 1: list.push_back(scale(Vec3f(test::random_vec(rng, 0.2, 3)))); break;
        case 2:
          list.push_back(rotate(float(test::uniform(rng, -180, 180)),
                                Vec3f(test::random_unit(rng))));
          break;
        default: list.push_back(shear({.xy = float(test::uniform(rng, -1, 1))})); break;
      }
    }
    Vec3f x(test::random_vec(rng, -2, 2));
    glm::dvec3 q(x);
    for (size_t j = list.size(); j-- > 0;) q = glm::dvec3(glm::dmat4(list[j]) * glm::dvec4(q, 1));
    glm::dvec3 got(apply_point(compose(list), x));
    ASSERT_LT(glm::length(got - q), 1e-4 * (1 + glm::length(q))) << i;
  }
}

TEST(Transform3d, InverseUndoesAndSingularThrows) {
  Pcg32 rng(11, 1);
  for (int i = 0; i < 1000; ++i) {
    Mat4f m = compose({translate(Vec3f(test::random_vec(rng, -10, 10))),
                       rotate(float(test::uniform(rng, -180, 180)), Vec3f(test::random_unit(rng))),
                       scale(Vec3f(test::random_vec(rng, 0.1, 5))),
                       shear({.yz = float(test::uniform(rng, -2, 2))})});
    ASSERT_TRUE(is_invertible(m));
    Mat4f inv = inverse(m);
    ASSERT_LT(max_abs_diff4(glm::dmat4(inv) * glm::dmat4(m), glm::dmat4(1.0)), 1e-5) << i;
    Vec3f p(test::random_vec(rng, -5, 5));
    ASSERT_LT(glm::length(apply_point(inv, apply_point(m, p)) - p), 1e-4f);
  }
  EXPECT_FALSE(is_invertible(scale({1, 0, 1})));
  EXPECT_THROW(inverse(scale({1, 0, 1})), Error);
  glm::mat4 nan(1.0f);
  nan[1][2] = std::nanf("");
  EXPECT_FALSE(is_invertible(nan));
  EXPECT_THROW(inverse(nan), Error);
  // Invertible in double but the inverse overflows float.
  EXPECT_THROW(inverse(scale({1e-39f, 1, 1})), Error);
  // A projective (non-affine) matrix inverts too.
  glm::mat4 proj = glm::frustum(-1.0f, 1.0f, -1.0f, 1.0f, 1.0f, 10.0f);
  EXPECT_LT(max_abs_diff4(glm::dmat4(inverse(proj)) * glm::dmat4(proj), glm::dmat4(1.0)), 1e-5);
}

TEST(Transform3d, NormalMatrixKeepsNormalsPerpendicularToTangents) {
  Pcg32 rng(12, 1);
  for (int i = 0; i < 5000; ++i) {
    // Strongly non-uniform scales, rotations, shears and reflections.
    Vec3f s(test::random_vec(rng, 0.05, 20));
    if (rng.uniform_int(0, 3) == 0) s.y = -s.y;
    Mat4f m = compose({translate(Vec3f(test::random_vec(rng, -10, 10))),
                       rotate(float(test::uniform(rng, -180, 180)), Vec3f(test::random_unit(rng))),
                       scale(s), shear({.xz = float(test::uniform(rng, -2, 2))}),
                       rotate(float(test::uniform(rng, -180, 180)), Vec3f(test::random_unit(rng)))});
    glm::dvec3 t1 = test::random_unit(rng), t2 = test::random_unit(rng);
    glm::dvec3 n = glm::cross(t1, t2);
    if (glm::length(n) < 0.1) continue;
    n = glm::normalize(n);
    glm::dvec3 n2 = glm::normalize(glm::dvec3(normal_matrix(m) * Vec3f(n)));
    glm::dvec3 mt1 = glm::normalize(glm::dvec3(apply_vector(m, Vec3f(t1))));
    glm::dvec3 mt2 = glm::normalize(glm::dvec3(apply_vector(m, Vec3f(t2))));
    ASSERT_LT(std::abs(glm::dot(n2, mt1)), 1e-4) << i;
    ASSERT_LT(std::abs(glm::dot(n2, mt2)), 1e-4) << i;
    // The inverse transpose keeps orientation: the normal stays on the side the transformed
    // (t1, t2, n) frame puts it, also through reflections.
    double side = glm::dot(n2, glm::cross(mt1, mt2)) * glm::determinant(glm::dmat3(glm::mat3(m)));
    ASSERT_GT(side, 0) << i;
    // The defining formula, evaluated by glm.
    glm::dmat3 it = glm::transpose(glm::inverse(glm::dmat3(glm::mat3(m))));
    ASSERT_LT(max_abs_diff3(normal_matrix(m), it), 1e-4 * (1 + max_abs_diff3(it, glm::dmat3(0.0))));
  }
  // A point on the unit sphere mirrored across x = 0 keeps its outward normal.
  Vec3f n = normal_matrix(reflect({0, 0, 0}, {1, 0, 0})) * Vec3f(1, 0, 0);
  EXPECT_LT(glm::length(n - Vec3f(-1, 0, 0)), 1e-6f);
  // Flattening onto the plane y = 0: the normal of what is left is +-y.
  Vec3f flat = normal_matrix(scale({2, 0, 3})) * glm::normalize(Vec3f(1, 1, 1));
  EXPECT_GT(std::abs(glm::normalize(flat).y), 0.99999f);
}

}  // namespace
}  // namespace cgpipe
