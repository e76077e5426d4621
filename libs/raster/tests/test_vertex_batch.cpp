// The vertex stage's AVX2 transform against its scalar path (the pipeline's original loop):
// bit-identical world and clip positions, outcodes, win_ok and, where win_ok, window vertices,
// over random vertices around and far outside the view volume, behind the eye, at the eye
// (w = 0), huge, infinite and NaN, for perspective and orthographic views and odd run
// lengths (the scalar tail).
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "cgpipe/raster/vertex_batch.hpp"

namespace cgpipe::raster {
namespace {

struct Outputs {
  std::vector<glm::vec3> world;
  std::vector<glm::vec4> clip;
  std::vector<uint8_t> outcode, win_ok;
  std::vector<WindowVertex> win;
  explicit Outputs(size_t n) : world(n), clip(n), outcode(n), win_ok(n), win(n) {}
  VertexOutputs view() { return {world.data(), clip.data(), outcode.data(), win_ok.data(), win.data()}; }
};

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

TEST(VertexBatch, Avx2PathMatchesScalarPathBitForBit) {
  if (!vertex_simd_available()) GTEST_SKIP() << "no AVX2 on this CPU";
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const glm::mat4 views[] = {
      glm::perspective(0.8f, 16.0f / 9.0f, 0.1f, 50.0f) * glm::lookAt(glm::vec3(0.3f, 0.5f, 4), glm::vec3(0), glm::vec3(0, 1, 0)),
      glm::ortho(-2.0f, 2.0f, -1.5f, 1.5f, 0.5f, 9.0f) * glm::lookAt(glm::vec3(1, 2, 3), glm::vec3(0), glm::vec3(0, 1, 0)),
  };
  glm::mat4 model = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.2f, -0.1f, 0.3f)), 0.7f, glm::vec3(1, 2, 3));
  model = glm::scale(model, glm::vec3(1.3f, 0.8f, 1.1f));
  glm::mat4 projective = model;
  projective[0][3] = 0.05f;  // a world_from_object with a non-trivial w row
  projective[2][3] = -0.03f;
  for (const glm::mat4& view : views)
    for (const glm::mat4& m : {glm::mat4(1.0f), model, projective})
      for (size_t n : {size_t(1), size_t(7), size_t(8), size_t(9), size_t(1000), size_t(4099)}) {
        std::vector<glm::vec3> p(n);
        for (size_t i = 0; i < n; ++i) {
          const float scale = i % 5 == 0 ? 40.0f : i % 7 == 0 ? 1e20f : 2.5f;
          p[i] = scale * glm::vec3(u(rng), u(rng), u(rng));
          if (i % 97 == 3) p[i].x = nan;
          if (i % 89 == 5) p[i].y = inf;
          if (i % 83 == 7) p[i].z = -inf;
        }
        if (n > 20) {
          p[10] = glm::vec3(0.3f, 0.5f, 4.0f);  // the perspective eye: w = 0
          p[11] = glm::vec3(0.0f);
        }
        VertexTransform t{m, view, {0, 0, 1920, 1080, 0, 1}, {1.0f + 2.0f * 1048576.0f / 1920.0f, 1.0f + 2.0f * 1048576.0f / 1080.0f}};
        Outputs a(n), b(n);
        transform_vertices(t, p.data(), n, a.view(), VertexPath::Auto);
        transform_vertices(t, p.data(), n, b.view(), VertexPath::Scalar);
        size_t ok = 0;
        for (size_t i = 0; i < n; ++i) {
          ASSERT_TRUE(same_bits(a.world[i], b.world[i])) << "vertex " << i << " of " << n;
          ASSERT_TRUE(same_bits(a.clip[i], b.clip[i])) << "vertex " << i << " of " << n;
          ASSERT_EQ(a.outcode[i], b.outcode[i]) << "vertex " << i << " of " << n;
          ASSERT_EQ(a.win_ok[i], b.win_ok[i]) << "vertex " << i << " of " << n;
          if (b.win_ok[i]) {
            ++ok;
            ASSERT_TRUE(same_bits(a.win[i], b.win[i])) << "vertex " << i << " of " << n;
          }
        }
        if (n >= 1000) {
          EXPECT_GT(ok, n / 10);
        }
      }
}

// The scalar path against its definition: outcode bits of the six planes, window position
// from the divide and the viewport.
TEST(VertexBatch, ScalarPathFollowsTheDefinition) {
  const glm::mat4 view = glm::perspective(0.8f, 1.5f, 0.1f, 50.0f);
  VertexTransform t{glm::mat4(1.0f), view, {0, 0, 300, 200, 0, 1}, {1.0f, 1.0f}};
  const glm::vec3 p[3] = {{0, 0, -1}, {0, 0, 1}, {100, 0, -2}};
  Outputs o(3);
  transform_vertices(t, p, 3, o.view(), VertexPath::Scalar);
  EXPECT_EQ(o.outcode[0], 0);
  EXPECT_EQ(o.win_ok[0], 1);
  EXPECT_EQ(o.win[0].x, 150 * 256);
  EXPECT_EQ(o.win[0].y, 100 * 256);
  EXPECT_FLOAT_EQ(o.win[0].inv_w, 1.0f);
  EXPECT_EQ(o.outcode[1] & 1, 1);  // behind the eye: outside the near plane
  EXPECT_EQ(o.win_ok[1], 0);
  EXPECT_EQ(o.outcode[2], 1 << 3);  // far to the right only
}

}  // namespace
}  // namespace cgpipe::raster
