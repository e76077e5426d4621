// Texture sampling against a brute-force transcription of OpenGL 4.6 section 8.14 (in double,
// without the period reduction the implementation uses), mip levels against block averages of
// level 0, lambda at and around level boundaries, the cube-map face table (8.19) by hand cases
// and by inverting it.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <random>

#include "cgpipe/core/error.hpp"
#include "cgpipe/scene/texture.hpp"

using namespace cgpipe;
using namespace cgpipe::scene;

namespace {

ImageF random_image(int w, int h, int channels, std::mt19937& rng) {
  std::uniform_real_distribution<float> d(0, 1);
  ImageF img(w, h, channels);
  for (float& v : img.values()) v = d(rng);
  return img;
}

// ---- the reference: OpenGL's formulas, literally ----
int64_t ref_mod(int64_t a, int64_t b) { return a - b * int64_t(std::floor(double(a) / double(b))); }
int64_t ref_wrap(int64_t i, int64_t size, Wrap w) {
  switch (w) {
    case Wrap::Repeat: return ref_mod(i, size);
    case Wrap::Clamp: return i < 0 ? 0 : i > size - 1 ? size - 1 : i;
    case Wrap::Mirror: {
      int64_t a = ref_mod(i, 2 * size) - size;
      int64_t mirror = a >= 0 ? a : -(1 + a);
      return (size - 1) - mirror;
    }
  }
  return 0;
}
// The level's texel straight from a pyramid built by the reference definition below.
struct RefPyramid {
  std::vector<ImageF> levels;
};
// Level k texel = average of the block of level-0 texels it covers (see the mip test).
glm::dvec3 ref_texel(const RefPyramid& p, int k, int64_t i, int64_t j) {
  const ImageF& l = p.levels[size_t(k)];
  const float* q = l.pixel(int(i), int(j));
  return {q[0], q[1], q[2]};
}
glm::dvec3 ref_nearest(const RefPyramid& p, int k, double s, double t, Wrap w) {
  const ImageF& l = p.levels[size_t(k)];
  double u = s * l.width(), v = t * l.height();
  return ref_texel(p, k, ref_wrap(int64_t(std::floor(u)), l.width(), w), ref_wrap(int64_t(std::floor(v)), l.height(), w));
}
glm::dvec3 ref_linear(const RefPyramid& p, int k, double s, double t, Wrap w) {
  const ImageF& l = p.levels[size_t(k)];
  double u = s * l.width(), v = t * l.height();
  int64_t i0 = ref_wrap(int64_t(std::floor(u - 0.5)), l.width(), w);
  int64_t j0 = ref_wrap(int64_t(std::floor(v - 0.5)), l.height(), w);
  int64_t i1 = ref_wrap(int64_t(std::floor(u - 0.5)) + 1, l.width(), w);
  int64_t j1 = ref_wrap(int64_t(std::floor(v - 0.5)) + 1, l.height(), w);
  double a = (u - 0.5) - std::floor(u - 0.5), b = (v - 0.5) - std::floor(v - 0.5);
  return (1 - a) * (1 - b) * ref_texel(p, k, i0, j0) + a * (1 - b) * ref_texel(p, k, i1, j0) +
         (1 - a) * b * ref_texel(p, k, i0, j1) + a * b * ref_texel(p, k, i1, j1);
}
glm::dvec3 ref_sample(const RefPyramid& p, const Sampler& sm, double s, double t, double lambda) {
  if (sm.filter == Filter::Nearest) return ref_nearest(p, 0, s, t, sm.wrap);
  if (sm.filter == Filter::Bilinear || lambda <= 0) return ref_linear(p, 0, s, t, sm.wrap);
  int q = int(p.levels.size()) - 1;
  if (lambda >= q) return ref_linear(p, q, s, t, sm.wrap);
  int d1 = int(std::floor(lambda));
  double f = lambda - d1;
  return (1 - f) * ref_linear(p, d1, s, t, sm.wrap) + f * ref_linear(p, d1 + 1, s, t, sm.wrap);
}

// Level k by its closed form: size max(1, floor(w / 2^k)); texel = mean of the level-0 block
// of 2^kx x 2^ky texels, kx = halvings of the width so far (it stops at 1).
RefPyramid ref_pyramid(const ImageF& rgb) {
  RefPyramid p;
  int w = rgb.width(), h = rgb.height();
  int kx = 0, ky = 0;
  for (int k = 0;; ++k) {
    int lw = std::max(1, w >> k), lh = std::max(1, h >> k);
    while ((2 << kx) <= w && kx < k) ++kx;
    while ((2 << ky) <= h && ky < k) ++ky;
    ImageF l(lw, lh, 3);
    for (int j = 0; j < lh; ++j)
      for (int i = 0; i < lw; ++i)
        for (int c = 0; c < 3; ++c) {
          double sum = 0;
          int bw = 1 << kx, bh = 1 << ky;
          for (int y = j * bh; y < (j + 1) * bh; ++y)
            for (int x = i * bw; x < (i + 1) * bw; ++x) sum += rgb.at(x, y, c);
          l.at(i, j, c) = float(sum / (bw * bh));
        }
    p.levels.push_back(l);
    if (lw == 1 && lh == 1) break;
  }
  return p;
}

}  // namespace

TEST(Texture, MipLevelsAreBlockAverages) {
  std::mt19937 rng(7);
  for (auto [w, h] : {std::pair{1, 1}, {2, 2}, {8, 8}, {5, 3}, {3, 5}, {7, 1}, {1, 9}, {16, 4}, {13, 11}, {64, 6}}) {
    ImageF img = random_image(w, h, 3, rng);
    Texture tex(img);
    RefPyramid ref = ref_pyramid(img);
    ASSERT_EQ(tex.num_levels(), int(ref.levels.size())) << w << "x" << h;
    for (int k = 0; k < tex.num_levels(); ++k) {
      ASSERT_EQ(tex.width(k), ref.levels[size_t(k)].width());
      ASSERT_EQ(tex.height(k), ref.levels[size_t(k)].height());
      for (int j = 0; j < tex.height(k); ++j)
        for (int i = 0; i < tex.width(k); ++i)
          for (int c = 0; c < 3; ++c) ASSERT_NEAR(tex.level(k).at(i, j, c), ref.levels[size_t(k)].at(i, j, c), 1e-5);
    }
  }
}

TEST(Texture, ChannelsAndBadInput) {
  ImageF gray(2, 1, 1);
  gray.at(0, 0) = 0.25f;
  gray.at(1, 0) = 0.75f;
  Texture t(gray);
  EXPECT_EQ(t.texel(0, 1, 0), glm::vec3(0.75f));
  ImageF rgba(1, 1, 4, 0.5f);
  rgba.at(0, 0, 3) = 0.0f;  // alpha ignored
  EXPECT_EQ(Texture(rgba).texel(0, 0, 0), glm::vec3(0.5f));
  ImageF ga(1, 1, 2, 0.3f);
  EXPECT_NEAR(Texture(ga).texel(0, 0, 0).y, 0.3f, 1e-7);
  EXPECT_THROW(Texture{ImageF{}}, Error);
  ImageF nan(1, 1, 3, std::nanf(""));
  EXPECT_THROW(Texture{nan}, Error);
  ImageF srgb(1, 1, 4, 0.5f);
  decode_srgb(srgb);
  EXPECT_NEAR(srgb.at(0, 0, 0), 0.21404f, 1e-4);
  EXPECT_EQ(srgb.at(0, 0, 3), 0.5f);  // alpha untouched
}

TEST(Texture, WrapTexelMatchesTheTable) {
  for (int size : {1, 2, 3, 5, 8})
    for (int i = -40; i <= 40; ++i)
      for (Wrap w : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror})
        ASSERT_EQ(wrap_texel(i, size, w), ref_wrap(i, size, w)) << i << " " << size;
  // Mirrored repeat by hand for size 3: ... 2 1 0 | 0 1 2 | 2 1 0 | 0 1 2
  const int expect[] = {0, 1, 2, 2, 1, 0, 0, 1, 2, 2, 1, 0};
  for (int i = -6; i < 6; ++i) EXPECT_EQ(wrap_texel(i, 3, Wrap::Mirror), expect[i + 6]) << i;
}

TEST(Texture, SamplingMatchesOpenGLFormulas) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> coord(-3.0f, 4.0f), lam(-1.5f, 7.0f);
  int checked = 0;
  for (auto [w, h] : {std::pair{1, 1}, {4, 4}, {5, 3}, {16, 8}, {7, 13}, {32, 1}}) {
    ImageF img = random_image(w, h, 3, rng);
    Texture tex(img);
    RefPyramid ref = ref_pyramid(img);
    for (Filter f : {Filter::Nearest, Filter::Bilinear, Filter::Trilinear})
      for (Wrap wr : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror}) {
        Sampler sm{wr, f};
        for (int n = 0; n < 400; ++n) {
          float s = coord(rng), t = coord(rng), l = lam(rng);
          if (n % 10 == 0) l = float(int(l));   // exactly on level boundaries
          if (n % 17 == 0) s = float(int(s * w)) / float(w);  // exactly on texel edges
          glm::vec3 got = sample(tex, sm, {s, t}, l);
          glm::dvec3 want = ref_sample(ref, sm, s, t, l);
          ASSERT_NEAR(got.x, want.x, 2e-5) << w << "x" << h << " s=" << s << " t=" << t << " l=" << l;
          ASSERT_NEAR(got.y, want.y, 2e-5);
          ASSERT_NEAR(got.z, want.z, 2e-5);
          ++checked;
        }
      }
  }
  EXPECT_EQ(checked, 6 * 9 * 400);
}

TEST(Texture, LambdaBoundaries) {
  std::mt19937 rng(3);
  ImageF img = random_image(16, 16, 3, rng);
  Texture tex(img);
  Sampler tri{Wrap::Repeat, Filter::Trilinear};
  glm::vec2 st(0.37f, 0.61f);
  // lambda <= 0: level 0 bilinear (magnification); NaN as 0; >= q: the last level.
  EXPECT_EQ(sample(tex, tri, st, -3.0f), sample_bilinear(tex, 0, st, Wrap::Repeat));
  EXPECT_EQ(sample(tex, tri, st, 0.0f), sample_bilinear(tex, 0, st, Wrap::Repeat));
  EXPECT_EQ(sample(tex, tri, st, std::nanf("")), sample_bilinear(tex, 0, st, Wrap::Repeat));
  EXPECT_EQ(sample(tex, tri, st), sample_bilinear(tex, 0, st, Wrap::Repeat));
  EXPECT_EQ(sample(tex, tri, st, 4.0f), sample_bilinear(tex, 4, st, Wrap::Repeat));
  EXPECT_EQ(sample(tex, tri, st, 100.0f), sample_bilinear(tex, 4, st, Wrap::Repeat));
  EXPECT_EQ(sample(tex, tri, st, INFINITY), sample_bilinear(tex, 4, st, Wrap::Repeat));
  for (int k = 1; k < 4; ++k) {
    EXPECT_EQ(sample(tex, tri, st, float(k)), sample_bilinear(tex, k, st, Wrap::Repeat));
    // continuous across the boundary
    glm::vec3 below = sample(tex, tri, st, float(k) - 1e-4f), above = sample(tex, tri, st, float(k) + 1e-4f);
    EXPECT_LT(glm::length(below - above), 1e-3f);
    // halfway: the mean of the two levels
    glm::vec3 mid = sample(tex, tri, st, float(k) + 0.5f);
    glm::vec3 want = 0.5f * (sample_bilinear(tex, k, st, Wrap::Repeat) + sample_bilinear(tex, k + 1, st, Wrap::Repeat));
    EXPECT_LT(glm::length(mid - want), 1e-6f);
  }
  // Bilinear and nearest ignore lambda.
  EXPECT_EQ(sample(tex, {Wrap::Repeat, Filter::Bilinear}, st, 3.0f), sample_bilinear(tex, 0, st, Wrap::Repeat));
  EXPECT_EQ(sample(tex, {Wrap::Clamp, Filter::Nearest}, st, 3.0f), sample_nearest(tex, 0, st, Wrap::Clamp));
}

TEST(Texture, MipLambdaFromDerivatives) {
  // One texel per pixel: lambda 0; four texels per pixel along x: 2.
  EXPECT_NEAR(mip_lambda({1.0f / 64, 0}, {0, 1.0f / 64}, 64, 64), 0.0f, 1e-6);
  EXPECT_NEAR(mip_lambda({4.0f / 64, 0}, {0, 1.0f / 64}, 64, 64), 2.0f, 1e-6);
  EXPECT_NEAR(mip_lambda({0, 0}, {3.0f / 32, 4.0f / 16}, 32, 16), std::log2(5.0f), 1e-6);
  EXPECT_EQ(mip_lambda({0, 0}, {0, 0}, 8, 8), -INFINITY);
}

TEST(Texture, HugeAndNonFiniteCoordinates) {
  std::mt19937 rng(5);
  Texture tex(random_image(8, 8, 3, rng));
  for (Wrap w : {Wrap::Repeat, Wrap::Clamp, Wrap::Mirror})
    for (float s : {1e30f, -1e30f, INFINITY, -INFINITY, std::nanf("")}) {
      glm::vec3 v = sample(tex, {w, Filter::Trilinear}, {s, 0.5f}, 2.5f);
      EXPECT_TRUE(std::isfinite(v.x) && v.x >= 0 && v.x <= 1);
      v = sample(tex, {w, Filter::Nearest}, {0.5f, s});
      EXPECT_TRUE(std::isfinite(v.x));
    }
  // Repeat is periodic: s and s + 7 give the same texel.
  for (float s : {0.1f, 0.33f, 0.9f})
    EXPECT_LT(glm::length(sample(tex, {Wrap::Repeat, Filter::Bilinear}, {s, 0.2f}) -
                          sample(tex, {Wrap::Repeat, Filter::Bilinear}, {s + 7, 0.2f})), 1e-5f);
}

TEST(Texture, CheckerTexture) {
  Texture c = checker_texture(8, 2, glm::vec3(1), glm::vec3(0));
  EXPECT_EQ(c.texel(0, 0, 0), glm::vec3(1));
  EXPECT_EQ(c.texel(0, 3, 3), glm::vec3(1));
  EXPECT_EQ(c.texel(0, 4, 0), glm::vec3(0));
  EXPECT_EQ(c.texel(0, 4, 4), glm::vec3(1));
  EXPECT_EQ(c.num_levels(), 4);
  EXPECT_EQ(c.texel(3, 0, 0), glm::vec3(0.5f));
  EXPECT_THROW(checker_texture(0, 1, {}, {}), Error);
}

TEST(CubeMap, FaceTableHandCases) {
  struct Case {
    glm::vec3 dir;
    CubeFace face;
    glm::vec2 st;
  };
  const Case cases[] = {
      {{1, 0, 0}, CubeFace::PosX, {0.5f, 0.5f}},
      {{1, 0.5f, -0.5f}, CubeFace::PosX, {0.75f, 0.25f}},
      {{-1, 0.2f, 0.4f}, CubeFace::NegX, {0.7f, 0.4f}},
      {{0, 1, 0.2f}, CubeFace::PosY, {0.5f, 0.6f}},
      {{0.5f, -2, 0.2f}, CubeFace::NegY, {0.625f, 0.45f}},
      {{0.2f, 0.1f, 1}, CubeFace::PosZ, {0.6f, 0.45f}},
      {{0.3f, 0, -1}, CubeFace::NegZ, {0.35f, 0.5f}},
      {{1, 1, 1}, CubeFace::PosX, {0.0f, 0.0f}},   // ties: x first
      {{0, -1, 1}, CubeFace::NegY, {0.5f, 0.0f}},  // then y
  };
  for (const Case& c : cases) {
    CubeCoord got = cube_face(c.dir);
    EXPECT_EQ(got.face, c.face) << c.dir.x << "," << c.dir.y << "," << c.dir.z;
    EXPECT_NEAR(got.st.x, c.st.x, 1e-6);
    EXPECT_NEAR(got.st.y, c.st.y, 1e-6);
  }
}

TEST(CubeMap, FaceTableInverts) {
  // Reconstruct the direction from (face, s, t) with the table solved for r.
  std::mt19937 rng(9);
  std::normal_distribution<float> g;
  for (int n = 0; n < 5000; ++n) {
    glm::vec3 d(g(rng), g(rng), g(rng));
    if (glm::length(d) < 1e-3f) continue;
    CubeCoord c = cube_face(d);
    float sc = 2 * c.st.x - 1, tc = 2 * c.st.y - 1;
    glm::vec3 r(0.0f);
    switch (c.face) {
      case CubeFace::PosX: r = {1, -tc, -sc}; break;
      case CubeFace::NegX: r = {-1, -tc, sc}; break;
      case CubeFace::PosY: r = {sc, 1, tc}; break;
      case CubeFace::NegY: r = {sc, -1, -tc}; break;
      case CubeFace::PosZ: r = {sc, -tc, 1}; break;
      case CubeFace::NegZ: r = {-sc, -tc, -1}; break;
    }
    ASSERT_LT(glm::distance(glm::normalize(r), glm::normalize(d)), 1e-5f);
    ASSERT_GE(c.st.x, 0);
    ASSERT_LE(c.st.x, 1);
  }
}

TEST(CubeMap, SamplingUsesFileOrderRows) {
  std::array<ImageF, 6> faces;
  for (int f = 0; f < 6; ++f) {
    faces[size_t(f)] = ImageF(4, 4, 3, 0.1f * float(f + 1));
    // The file's top-left texel is our (0, h - 1).
    faces[size_t(f)].at(0, 3, 0) = faces[size_t(f)].at(0, 3, 1) = faces[size_t(f)].at(0, 3, 2) = 1.0f;
  }
  CubeMap cube = make_cube_map(faces);
  for (int f = 0; f < 6; ++f) {
    glm::vec3 axis(0);
    axis[f / 2] = (f % 2) ? -1.0f : 1.0f;
    EXPECT_NEAR(sample(cube, axis).x, 0.1f * float(f + 1), 1e-6) << f;
  }
  // s = t = 0 on +x (the file's top-left): direction (1, 1, 1) minus a hair toward +x.
  EXPECT_NEAR(sample(cube, {1, 0.999f, 0.999f}).x, 1.0f, 1e-6);
  // On +z the top-left is (-1, +1): up and left seen from inside looking at +z.
  EXPECT_NEAR(sample(cube, {-0.999f, 0.999f, 1}).y, 1.0f, 1e-6);
  faces[3] = ImageF(4, 2, 3);
  EXPECT_THROW(make_cube_map(faces), Error);
  faces[3] = ImageF(2, 2, 3);
  EXPECT_THROW(make_cube_map(faces), Error);
}
