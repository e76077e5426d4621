// Quaternions against the rotation matrices of xform3d (Rodrigues), matrix round trips over
// thousands of seeded and adversarial rotations, and slerp against analytic interpolation
// of the rotation angle.
#include "cgpipe/core/quaternion.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <numbers>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "test_util.hpp"

namespace cgpipe {
namespace {

using test::max_abs_diff3;

// Uniform on the unit 3-sphere (normalized 4D Gaussian), w >= 0 not enforced.
Quat random_quat(Pcg32& rng) {
  for (;;) {
    double w = test::gaussian(rng), x = test::gaussian(rng), y = test::gaussian(rng),
           z = test::gaussian(rng);
    double n = std::sqrt(w * w + x * x + y * y + z * z);
    if (n > 1e-3) return {float(w / n), float(x / n), float(y / n), float(z / n)};
  }
}

// Distance between rotations ignoring the sign of the quaternion.
double quat_distance(Quat a, Quat b) {
  double plus = 0, minus = 0;
  double av[4] = {a.w, a.x, a.y, a.z}, bv[4] = {b.w, b.x, b.y, b.z};
  for (int i = 0; i < 4; ++i) {
    plus = std::max(plus, std::abs(av[i] - bv[i]));
    minus = std::max(minus, std::abs(av[i] + bv[i]));
  }
  return std::min(plus, minus);
}

double norm(Quat q) { return std::sqrt(double(dot(q, q))); }

TEST(Quaternion, AxisAngleGivesTheSameRotationAsRodrigues) {
  Pcg32 rng(21, 1);
  for (int i = 0; i < 5000; ++i) {
    glm::vec3 axis(test::random_unit(rng) * test::uniform(rng, 0.01, 50));
    float deg = float(test::uniform(rng, -540, 540));
    Quat q = quat_from_axis_angle(axis, deg);
    ASSERT_NEAR(norm(q), 1.0, 1e-6);
    glm::mat3 want(xform3d::rotate(deg, axis));
    ASSERT_LT(max_abs_diff3(to_mat3(q), want), 2e-6) << i;
    glm::vec3 v(test::random_vec(rng, -5, 5));
    ASSERT_LT(glm::length(rotate(q, v) - want * v), 2e-5f) << i;
  }
  // Known values: a half turn about z is (0, 0, 0, 1); a quarter turn about x.
  Quat h = quat_from_axis_angle({0, 0, 3}, 180);
  EXPECT_NEAR(h.w, 0, 1e-7);
  EXPECT_NEAR(h.z, 1, 1e-7);
  Quat qx = quat_from_axis_angle({1, 0, 0}, 90);
  EXPECT_NEAR(qx.w, std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(qx.x, std::sqrt(0.5), 1e-7);
  EXPECT_LT(glm::length(rotate(qx, {0, 1, 0}) - glm::vec3(0, 0, 1)), 1e-6f);
}

TEST(Quaternion, MatrixRoundTripsOnRandomRotations) {
  Pcg32 rng(22, 1);
  for (int i = 0; i < 20000; ++i) {
    Quat q = random_quat(rng);
    glm::mat3 r = to_mat3(q);
    // r is a rotation.
    ASSERT_LT(max_abs_diff3(glm::transpose(r) * r, glm::mat3(1.0f)), 1e-6);
    ASSERT_NEAR(glm::determinant(r), 1.0f, 1e-5f);
    Quat back = quat_from_matrix(r);
    ASSERT_GE(back.w, 0.0f);
    ASSERT_NEAR(norm(back), 1.0, 1e-6);
    ASSERT_LT(quat_distance(back, q), 2e-6) << i << " " << q.w << " " << q.x;
    ASSERT_LT(max_abs_diff3(to_mat3(back), r), 2e-6);
    // The 4x4 forms agree.
    ASSERT_LT(quat_distance(quat_from_matrix(to_mat4(q)), q), 2e-6);
  }
}

TEST(Quaternion, MatrixRoundTripsOnAdversarialRotations) {
  // Half turns (w = 0, trace -1), quarter turns, tiny angles and angles close to a half
  // turn exercise every branch of Shepperd's method.
  Pcg32 rng(23, 1);
  std::vector<std::pair<glm::vec3, float>> cases;
  glm::vec3 axes[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 1, 1}, {-1, 2, -3}};
  for (glm::vec3 a : axes)
    for (float deg : {0.0f, 1e-4f, 0.01f, 90.0f, 179.9f, 179.999f, 180.0f, 180.001f, 270.0f,
                      359.999f, -180.0f})
      cases.push_back({a, deg});
  for (int i = 0; i < 3000; ++i) {
    float deg = rng.uniform_int(0, 1) ? float(180 + test::uniform(rng, -1e-3, 1e-3))
                                      : float(test::uniform(rng, -1e-3, 1e-3));
    cases.push_back({glm::vec3(test::random_unit(rng)), deg});
  }
  for (auto [axis, deg] : cases) {
    glm::mat3 r(xform3d::rotate(deg, axis));
    Quat q = quat_from_matrix(r);
    ASSERT_NEAR(norm(q), 1.0, 1e-6);
    ASSERT_LT(max_abs_diff3(to_mat3(q), r), 3e-6) << axis.x << " " << axis.y << " " << deg;
    ASSERT_LT(quat_distance(q, quat_from_axis_angle(axis, deg)), 3e-6) << deg;
  }
  // Slightly non-orthonormal input gives a unit quaternion near the rotation.
  glm::mat3 r = glm::mat3(xform3d::rotate(40, {1, 2, 3})) * 1.001f;
  Quat q = quat_from_matrix(r);
  EXPECT_NEAR(norm(q), 1.0, 1e-6);
  EXPECT_LT(quat_distance(q, quat_from_axis_angle({1, 2, 3}, 40)), 1e-3);
}

TEST(Quaternion, DegenerateInputThrows) {
  EXPECT_THROW(quat_from_axis_angle({0, 0, 0}, 10), Error);
  EXPECT_THROW(to_mat3(Quat{0, 0, 0, 0}), Error);
  EXPECT_THROW(normalize(Quat{0, 0, 0, 0}), Error);
  EXPECT_THROW(normalize(Quat{std::nanf(""), 0, 0, 0}), Error);
  glm::mat3 nan(1.0f);
  nan[0][1] = std::nanf("");
  EXPECT_THROW(quat_from_matrix(nan), Error);
}

TEST(Quaternion, ProductComposesRotations) {
  Pcg32 rng(24, 1);
  for (int i = 0; i < 5000; ++i) {
    Quat a = random_quat(rng), b = random_quat(rng);
    // (a * b) rotates by b first: its matrix is R(a) R(b).
    ASSERT_LT(max_abs_diff3(to_mat3(a * b), to_mat3(a) * to_mat3(b)), 3e-6) << i;
    glm::vec3 v(test::random_vec(rng, -3, 3));
    ASSERT_LT(glm::length(rotate(a * b, v) - rotate(a, rotate(b, v))), 3e-5f);
    // q q* = 1.
    Quat one = a * conjugate(a);
    ASSERT_NEAR(one.w, 1, 1e-6);
    ASSERT_NEAR(std::abs(one.x) + std::abs(one.y) + std::abs(one.z), 0, 1e-6);
  }
  // i j = k (Hamilton).
  Quat k = Quat{0, 1, 0, 0} * Quat{0, 0, 1, 0};
  EXPECT_EQ(k.w, 0);
  EXPECT_EQ(k.z, 1);
}

TEST(Quaternion, NormalizeAndNonUnitMatrix) {
  Quat q = normalize({2, 0, 0, 2});
  EXPECT_NEAR(q.w, std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(q.z, std::sqrt(0.5), 1e-7);
  // to_mat3 of a scaled quaternion is the rotation of its direction.
  Pcg32 rng(25, 1);
  for (int i = 0; i < 1000; ++i) {
    Quat u = random_quat(rng);
    float s = float(test::uniform(rng, 0.1, 10));
    Quat scaled{u.w * s, u.x * s, u.y * s, u.z * s};
    ASSERT_LT(max_abs_diff3(to_mat3(scaled), to_mat3(u)), 3e-6);
    ASSERT_LT(quat_distance(normalize(scaled), u), 2e-7 * 4);
  }
}

TEST(Quaternion, SlerpInterpolatesTheAngleLinearly) {
  Pcg32 rng(26, 1);
  for (int i = 0; i < 5000; ++i) {
    Quat a = random_quat(rng);
    glm::vec3 axis(test::random_unit(rng));
    // theta up to just under a half turn of the rotation (a full 360 of the quaternion arc
    // would flip the shorter path).
    double deg = test::uniform(rng, -179, 179);
    if (i % 10 == 0) deg = test::uniform(rng, -0.05, 0.05);  // the lerp fallback
    Quat b = a * quat_from_axis_angle(axis, float(deg));
    if (i % 2) b = {-b.w, -b.x, -b.y, -b.z};  // same rotation, other hemisphere
    for (float t : {0.0f, 0.1f, 0.25f, 0.5f, 0.77f, 1.0f}) {
      Quat s = slerp(a, b, t);
      ASSERT_NEAR(norm(s), 1.0, 1e-6);
      // Analytic: a followed by the rotation by t·theta about the same axis.
      Quat want = a * quat_from_axis_angle(axis, float(t * deg));
      ASSERT_LT(quat_distance(s, want), 5e-6) << i << " t=" << t << " deg=" << deg;
    }
  }
  // Constant angular speed: equal steps of t give equal angles between successive results.
  Quat a = quat_from_axis_angle({0, 1, 0}, 10), b = quat_from_axis_angle({1, 0, 1}, 150);
  double prev = -1;
  for (int k = 0; k < 10; ++k) {
    Quat p = slerp(a, b, float(k) / 10), q = slerp(a, b, float(k + 1) / 10);
    double step = 2 * std::acos(std::min(1.0, double(std::abs(dot(p, q)))));
    if (prev >= 0) {
      EXPECT_NEAR(step, prev, 1e-5);
    }
    prev = step;
  }
}

TEST(Quaternion, SlerpTakesTheShorterArc) {
  // 10 degrees to 350 degrees about z: the short way is through 0 (20 degrees long), not
  // through 180.
  Quat a = quat_from_axis_angle({0, 0, 1}, 10), b = quat_from_axis_angle({0, 0, 1}, 350);
  Quat mid = slerp(a, b, 0.5f);
  EXPECT_LT(quat_distance(mid, Quat{}), 1e-6);
  glm::mat3 r = to_mat3(slerp(a, b, 0.25f));
  EXPECT_NEAR(std::atan2(r[0][1], r[0][0]) * 180 / std::numbers::pi, 5.0, 1e-4);
  // Identical and opposite-sign inputs give the input.
  EXPECT_LT(quat_distance(slerp(a, a, 0.3f), a), 1e-7);
  EXPECT_LT(quat_distance(slerp(a, Quat{-a.w, -a.x, -a.y, -a.z}, 0.3f), a), 1e-7);
}

}  // namespace
}  // namespace cgpipe
