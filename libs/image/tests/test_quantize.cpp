// Quantization against its definition: round(clamp(c)·255) exactly at the rounding
// boundaries, sRGB against IEC 61966-2-1 values, Bayer matrices against their recursion,
// ordered dithering's exact coverage, Floyd–Steinberg against a plain second
// implementation and its mean-preserving property.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/quantize.hpp"

using namespace cgpipe;

namespace {
uint8_t q1(float v, const QuantizeOptions& opt = {}) {
  ImageF img(1, 1, 1, v);
  return to_8bit(img, opt).at(0, 0);
}
}  // namespace

TEST(Quantize, RoundingAtExactBoundaries) {
  for (int k = 0; k < 255; ++k) {
    // The floats around the boundary (k + 0.5) / 255; v·255 is exact in double.
    float b = float((k + 0.5) / 255.0);
    float v = b;
    for (int i = 0; i < 4; ++i) v = std::nextafter(v, 0.0f);
    for (int i = 0; i < 9; ++i, v = std::nextafter(v, 2.0f)) {
      int expect = double(v) * 255.0 >= k + 0.5 ? k + 1 : k;
      ASSERT_EQ(q1(v), expect) << "k=" << k << " v=" << v;
    }
    ASSERT_EQ(q1(float(k) / 255.0f), k);
  }
  EXPECT_EQ(q1(1.0f), 255);
  EXPECT_EQ(q1(7.0f), 255);
  EXPECT_EQ(q1(-3.0f), 0);
  EXPECT_EQ(q1(std::numeric_limits<float>::infinity()), 255);
  EXPECT_EQ(q1(-std::numeric_limits<float>::infinity()), 0);
  EXPECT_EQ(q1(std::numeric_limits<float>::quiet_NaN()), 0);
}

// A whole image (rows quantized in parallel) against the definition per value with the
// library's lround: linear and sRGB, 256 and 7 levels, values spread over [-0.1, 1.1].
TEST(Quantize, ImageMatchesDefinitionPerValue) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-0.1f, 1.1f);
  ImageF img(301, 203, 3);
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = (x + y) % 17 == 0 ? float(x % 256) / 255.0f : u(rng);
  for (Encoding enc : {Encoding::Linear, Encoding::Srgb})
    for (int levels : {256, 7}) {
      const Image8 out = to_8bit(img, {.encoding = enc, .levels = levels});
      const int top = levels - 1;
      for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
          for (int c = 0; c < 3; ++c) {
            float v = img.at(x, y, c);
            v = !(v > 0.0f) ? 0.0f : std::min(v, 1.0f);
            if (enc == Encoding::Srgb) v = srgb_encode(v);
            const long q = std::lround(double(v) * top);
            ASSERT_EQ(out.at(x, y, c), uint8_t(std::lround(double(q) * (255.0 / top)))) << x << "," << y << "," << c;
          }
    }
}

TEST(Quantize, ToFloatInverse) {
  Image8 img(256, 1, 1);
  for (int i = 0; i < 256; ++i) img.at(i, 0) = uint8_t(i);
  EXPECT_EQ(to_8bit(to_float(img)), img);
}

TEST(Srgb, KnownValuesAndInverse) {
  EXPECT_FLOAT_EQ(srgb_encode(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(srgb_encode(1.0f), 1.0f);
  EXPECT_NEAR(srgb_encode(0.5f), 0.735357, 1e-5);
  EXPECT_NEAR(srgb_encode(0.18f), 0.461356, 1e-5);
  EXPECT_NEAR(srgb_encode(0.0031308f), 0.04045, 1e-5);  // the two pieces meet
  EXPECT_NEAR(srgb_decode(0.04045f), 0.0031308, 1e-6);
  EXPECT_NEAR(srgb_decode(0.5f), 0.214041, 1e-5);
  for (int i = 0; i <= 1000; ++i) {
    float x = float(i) / 1000.0f;
    EXPECT_NEAR(srgb_decode(srgb_encode(x)), x, 2e-6f) << x;
  }
  // Every 8-bit sRGB code survives decode -> encode -> quantize; alpha is not encoded.
  ImageF img(256, 1, 2);
  for (int i = 0; i < 256; ++i) {
    img.at(i, 0, 0) = srgb_decode(float(i) / 255.0f);
    img.at(i, 0, 1) = float(i) / 255.0f;
  }
  Image8 q = to_8bit(img, {.encoding = Encoding::Srgb});
  for (int i = 0; i < 256; ++i) {
    EXPECT_EQ(q.at(i, 0, 0), i);
    EXPECT_EQ(q.at(i, 0, 1), i);
  }
}

TEST(Quantize, LevelsWithoutDither) {
  EXPECT_EQ(q1(0.49f, {.levels = 2}), 0);
  EXPECT_EQ(q1(0.5f, {.levels = 2}), 255);
  EXPECT_EQ(q1(0.3f, {.levels = 4}), 85);   // round(0.9) = 1 -> 255/3
  EXPECT_EQ(q1(0.9f, {.levels = 4}), 255);  // round(2.7) = 3
  EXPECT_EQ(q1(0.5f, {.levels = 3}), 128);  // level 1 of 0..2 -> round(127.5)
  EXPECT_THROW(q1(0.5f, {.levels = 1}), Error);
  EXPECT_THROW(q1(0.5f, {.levels = 257}), Error);
  EXPECT_THROW(q1(0.5f, {.dither = Dither::Ordered, .bayer_size = 3}), Error);
}

// M_2n = [4M + 0, 4M + 2; 4M + 3, 4M + 1], built as a table.
std::vector<std::vector<int>> bayer_by_recursion(int n) {
  std::vector<std::vector<int>> m = {{0}};
  for (int s = 1; s < n; s *= 2) {
    std::vector<std::vector<int>> next(size_t(2 * s), std::vector<int>(size_t(2 * s)));
    for (int y = 0; y < s; ++y)
      for (int x = 0; x < s; ++x) {
        int v = 4 * m[size_t(y)][size_t(x)];
        next[size_t(y)][size_t(x)] = v;
        next[size_t(y)][size_t(x + s)] = v + 2;
        next[size_t(y + s)][size_t(x)] = v + 3;
        next[size_t(y + s)][size_t(x + s)] = v + 1;
      }
    m = next;
  }
  return m;
}

TEST(Ordered, BayerMatrixMatchesRecursion) {
  for (int n : {2, 4, 8}) {
    auto m = bayer_by_recursion(n);
    std::vector<int> seen(size_t(n * n), 0);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        EXPECT_EQ(bayer_index(x, y, n), m[size_t(y)][size_t(x)]) << n << " " << x << "," << y;
        ++seen[size_t(bayer_index(x, y, n))];
        EXPECT_EQ(bayer_index(x + n, y + 3 * n, n), bayer_index(x, y, n));  // tiles
      }
    for (int s : seen) EXPECT_EQ(s, 1);
  }
  EXPECT_EQ(bayer_index(1, 0, 4), 8);  // first row of the classic 4x4: 0 8 2 10
  EXPECT_EQ(bayer_index(3, 0, 4), 10);
}

TEST(Ordered, ConstantHalfGivesHalfOnesAndExactCoverage) {
  for (int n : {4, 8}) {
    ImageF half(64, 48, 1, 0.5f);
    Image8 q = to_8bit(half, {.dither = Dither::Ordered, .levels = 2, .bayer_size = n});
    int ones = 0;
    for (auto v : q.values()) {
      ASSERT_TRUE(v == 0 || v == 255);
      ones += v == 255;
    }
    EXPECT_EQ(ones, 64 * 48 / 2);
    // A constant k/n² turns on exactly k pixels in every n x n tile.
    for (int k = 0; k <= n * n; ++k) {
      ImageF c(n, n, 1, float(k) / float(n * n));
      Image8 t = to_8bit(c, {.dither = Dither::Ordered, .levels = 2, .bayer_size = n});
      int on = 0;
      for (auto v : t.values()) on += v == 255;
      EXPECT_EQ(on, k) << "n=" << n << " k=" << k;
    }
  }
}

// A plain second Floyd–Steinberg (left to right, top to bottom), in doubles on a 2D grid.
Image8 reference_fs(const ImageF& img, int levels) {
  const int w = img.width(), h = img.height(), top = levels - 1;
  std::vector<std::vector<double>> v(static_cast<size_t>(h), std::vector<double>(static_cast<size_t>(w)));
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x) v[size_t(r)][size_t(x)] = std::clamp(double(img.at(x, h - 1 - r)), 0.0, 1.0) * top;
  Image8 out(w, h, 1);
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x) {
      double old = v[size_t(r)][size_t(x)];
      int q = std::clamp(int(std::lround(old)), 0, top);
      out.at(x, h - 1 - r) = uint8_t(std::lround(q * 255.0 / top));
      double e = old - q;
      auto add = [&](int rr, int xx, double f) {
        if (rr < h && xx >= 0 && xx < w) v[size_t(rr)][size_t(xx)] += e * f;
      };
      add(r, x + 1, 7.0 / 16);
      add(r + 1, x - 1, 3.0 / 16);
      add(r + 1, x, 5.0 / 16);
      add(r + 1, x + 1, 1.0 / 16);
    }
  return out;
}

TEST(FloydSteinberg, MatchesReferenceImplementation) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.1f, 1.1f);
  for (int trial = 0; trial < 50; ++trial) {
    int w = 1 + int(rng() % 40), h = 1 + int(rng() % 30), levels = 2 + int(rng() % 10);
    ImageF img(w, h, 1);
    for (auto& v : img.values()) v = u(rng);
    EXPECT_EQ(to_8bit(img, {.dither = Dither::FloydSteinberg, .levels = levels, .serpentine = false}),
              reference_fs(img, levels))
        << trial;
  }
}

TEST(FloydSteinberg, PreservesMeanIntensityOfGradient) {
  for (bool serp : {false, true})
    for (int levels : {2, 4}) {
      const int w = 256, h = 128;
      ImageF g(w, h, 3);
      double mean_in = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int c = 0; c < 3; ++c) {
            float v = (float(x) + 0.5f) / float(w) * (c == 1 ? 0.5f : 1.0f);
            g.at(x, y, c) = v;
            mean_in += v;
          }
      mean_in /= double(g.size());
      Image8 q = to_8bit(g, {.dither = Dither::FloydSteinberg, .levels = levels, .serpentine = serp});
      double mean_out = 0;
      for (auto v : q.values()) mean_out += v / 255.0;
      mean_out /= double(q.size());
      EXPECT_NEAR(mean_out, mean_in, 0.002) << "serpentine " << serp << " levels " << levels;
      // Locally too: each 16-column strip keeps its mean (the error stays nearby).
      for (int x0 = 0; x0 < w; x0 += 16) {
        double a = 0, b = 0;
        for (int y = 0; y < h; ++y)
          for (int x = x0; x < x0 + 16; ++x) {
            a += g.at(x, y, 0);
            b += q.at(x, y, 0) / 255.0;
          }
        EXPECT_NEAR(b / (16 * h), a / (16 * h), 0.02) << x0;
      }
    }
}
