// Gouraud's per-vertex lighting: the AVX2 path of light_vertices against its scalar path
// (normal matrix, normalize, evaluate_lighting per vertex), bit for bit, for every light type,
// spot exponents 0, 1 and integers, cones of 90 and 26 degrees, both reflection models, with and
// without specular, front and back sides, sparse `used` flags and odd lengths (the scalar
// tail); and the scalar path against evaluate_lighting called directly.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "cgpipe/raster/lighting_batch.hpp"

namespace cgpipe::raster {
namespace {

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

std::vector<LightSource> test_lights(float spot_exponent) {
  std::vector<LightSource> L(6);
  L[0].type = LightType::Ambient;
  L[0].diffuse = {0.12f, 0.12f, 0.14f};
  L[1].type = LightType::Directional;
  L[1].direction = glm::normalize(glm::vec3(-0.3f, -1, -0.6f));
  L[1].diffuse = {0.22f, 0.22f, 0.25f};
  L[2].type = LightType::Point;
  L[2].position = {3.5f, 4.5f, 3.5f};
  L[2].attenuation = {1, 0.05f, 0.012f};
  L[3].type = LightType::Spot;
  L[3].position = {-2.6f, 5.5f, 2.2f};
  L[3].direction = glm::normalize(glm::vec3(0.28f, -1, -0.42f));
  L[3].cos_cutoff = std::cos(26.0f * 0.017453292519943295f);
  L[3].exponent = spot_exponent;
  L[3].attenuation = {1, 0.02f, 0.004f};
  L[4].type = LightType::Spot;  // a half-space cone
  L[4].position = {0.5f, -3.0f, 1.0f};
  L[4].direction = {0, 1, 0};
  L[4].cos_cutoff = 0.0f;
  L[4].exponent = 1.0f;
  L[4].specular = glm::vec3(0.0f);  // no specular term from this one
  L[5].type = LightType::Point;  // at a vertex (distance 0) and without attenuation terms
  L[5].position = {0.25f, 0.5f, -0.75f};
  L[5].attenuation = {0, 0, 0};
  return L;
}

TEST(LightingBatch, Avx2PathMatchesScalarPathBitForBit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const glm::mat4 model = glm::scale(glm::rotate(glm::mat4(1.0f), 0.9f, glm::vec3(1, -2, 0.5f)), glm::vec3(1.5f, 0.7f, 1.2f));
  const glm::mat3 normal_matrix = glm::inverseTranspose(glm::mat3(model));
  int simd_runs = 0;
  for (float spot_exponent : {0.0f, 1.0f, 12.0f, 128.0f})
    for (Reflection refl : {Reflection::BlinnPhong, Reflection::Phong})
      for (bool spec : {true, false})
        for (size_t n : {size_t(5), size_t(8), size_t(13), size_t(777)}) {
          const std::vector<LightSource> lights = test_lights(spot_exponent);
          SurfaceMaterial m;
          m.ka = {0.8f, 0.3f, 0.25f};
          m.kd = {0.85f, 0.3f, 0.25f};
          m.ks = spec ? glm::vec3(0.7f, 0.6f, 0.5f) : glm::vec3(0.0f);
          m.ke = {0.01f, 0.0f, 0.02f};
          m.shininess = 48;
          const VertexLighting vl{m, lights, refl, glm::vec3(0.4f, 1.2f, 5.0f), normal_matrix};
          std::vector<glm::vec3> world(n), normals(n);
          std::vector<uint8_t> used(n);
          for (size_t i = 0; i < n; ++i) {
            world[i] = 2.0f * glm::vec3(u(rng), u(rng), u(rng));
            normals[i] = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0.0f, 0.0f, 1e-3f));
            used[i] = (i % 3 != 1) ? 1 : 0;
          }
          if (n > 12) {
            normals[3] = glm::vec3(0.0f);  // a zero normal stays zero
            world[4] = lights[5].position;
            world[6] = vl.eye;  // at the eye: v falls back to n
            normals[9] = glm::vec3(std::numeric_limits<float>::quiet_NaN(), 0.0f, 1.0f);
          }
          std::vector<glm::vec3> na(n), nb(n);
          std::vector<LightingResult> fa(n), fb(n), ba(n), bb(n);
          light_vertices(vl, world.data(), normals.data(), used.data(), n, na.data(), fa.data(), ba.data(), VertexPath::Auto);
          light_vertices(vl, world.data(), normals.data(), used.data(), n, nb.data(), fb.data(), bb.data(),
                         VertexPath::Scalar);
          simd_runs += light_vertices_simd(vl) ? 1 : 0;
          for (size_t i = 0; i < n; ++i) {
            if (!used[i]) continue;
            ASSERT_TRUE(same_bits(na[i], nb[i])) << "vertex " << i << " of " << n;
            ASSERT_TRUE(same_bits(fa[i], fb[i])) << "vertex " << i << " of " << n << " exponent " << spot_exponent;
            ASSERT_TRUE(same_bits(ba[i], bb[i])) << "vertex " << i << " of " << n << " exponent " << spot_exponent;
          }
          // The scalar path is evaluate_lighting on the normalized world normal.
          for (size_t i = 0; i < n; ++i) {
            if (!used[i] || i == 9) continue;
            glm::vec3 nw = normal_matrix * normals[i];
            const float len = glm::length(nw);
            nw = len > 0 ? nw / len : glm::vec3(0.0f);
            const LightingResult r = evaluate_lighting({world[i], nw, vl.eye}, m, lights, refl);
            ASSERT_TRUE(same_bits(r, fb[i])) << "vertex " << i;
          }
        }
  if (__builtin_cpu_supports("avx2")) {
    EXPECT_GT(simd_runs, 0);
  }
}

// A non-integer shininess is std::pow's: the scalar path is taken for it.
TEST(LightingBatch, InexactExponentsTakeTheScalarPath) {
  const std::vector<LightSource> lights = test_lights(12.0f);
  SurfaceMaterial m;
  m.ks = glm::vec3(0.5f);
  m.shininess = 10.5f;
  EXPECT_FALSE(light_vertices_simd({m, lights, Reflection::BlinnPhong, glm::vec3(0, 0, 5), glm::mat3(1.0f)}));
  m.shininess = 10.0f;
  EXPECT_EQ(light_vertices_simd({m, lights, Reflection::BlinnPhong, glm::vec3(0, 0, 5), glm::mat3(1.0f)}),
            bool(__builtin_cpu_supports("avx2")));
}

}  // namespace
}  // namespace cgpipe::raster
