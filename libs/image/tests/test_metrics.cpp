// Metrics on constructed differences with hand-computed answers; the framebuffer planes;
// channel conversion.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/framebuffer.hpp"
#include "cgpipe/image/metrics.hpp"

using namespace cgpipe;

TEST(Metrics, ConstructedDifferences) {
  std::mt19937 rng(3);
  Image8 a(20, 10, 3);
  for (auto& v : a.values()) v = uint8_t(64 + rng() % 128);
  Image8 b = a;
  ImageDiff same = compare_images(a, b);
  EXPECT_EQ(same.max_abs, 0);
  EXPECT_EQ(same.mean_abs, 0);
  EXPECT_EQ(same.differing_pixels, 0);
  EXPECT_TRUE(std::isinf(same.psnr));
  EXPECT_EQ(same.pixels, 200);
  // Three pixels changed: (+5 in r), (-3 in g and +4 in b), (+10 in r).
  b.at(0, 0, 0) += 5;
  b.at(7, 3, 1) -= 3;
  b.at(7, 3, 2) += 4;
  b.at(19, 9, 0) += 10;
  ImageDiff d = compare_images(a, b);
  EXPECT_EQ(d.max_abs, 10);
  EXPECT_EQ(d.differing_pixels, 3);
  EXPECT_DOUBLE_EQ(d.mean_abs, (5.0 + 3 + 4 + 10) / 600.0);
  double mse = (25.0 + 9 + 16 + 100) / 600.0;
  EXPECT_NEAR(d.psnr, 10 * std::log10(255.0 * 255.0 / mse), 1e-9);
  EXPECT_DOUBLE_EQ(compare_images(b, a).mean_abs, d.mean_abs);  // symmetric

  Image8 diff = difference_image(a, b, 8.0);
  ASSERT_EQ(diff.channels(), 3);
  EXPECT_EQ(diff.at(0, 0, 0), 40);
  EXPECT_EQ(diff.at(7, 3, 1), 24);
  EXPECT_EQ(diff.at(7, 3, 2), 32);
  EXPECT_EQ(diff.at(19, 9, 0), 80);
  EXPECT_EQ(diff.at(5, 5, 0), 0);
  EXPECT_EQ(difference_image(a, b, 100.0).at(19, 9, 0), 255);  // saturates
}

TEST(Metrics, AlphaDifferenceShowsInEveryChannel) {
  Image8 a(2, 1, 4, 100), b = a;
  b.at(1, 0, 3) = 90;
  Image8 d = difference_image(a, b, 2.0);
  ASSERT_EQ(d.channels(), 3);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(d.at(1, 0, c), 20);
    EXPECT_EQ(d.at(0, 0, c), 0);
  }
  Image8 g(3, 3, 1, 0), g2 = g;
  g2.at(1, 1) = 1;
  EXPECT_EQ(difference_image(g, g2).channels(), 1);
}

TEST(Metrics, FloatImagesAndShapeErrors) {
  ImageF a(4, 4, 1, 0.5f), b = a;
  b.at(2, 2) = 0.75f;
  ImageDiff d = compare_images(a, b);
  EXPECT_DOUBLE_EQ(d.max_abs, 0.25);
  EXPECT_NEAR(d.psnr, 10 * std::log10(1.0 / (0.0625 / 16)), 1e-9);
  b.at(0, 0) = std::numeric_limits<float>::infinity();
  a.at(0, 0) = std::numeric_limits<float>::infinity();
  EXPECT_EQ(compare_images(a, b).differing_pixels, 1);  // inf == inf
  b.at(1, 1) = std::nanf("");
  EXPECT_TRUE(std::isinf(compare_images(a, b).max_abs));
  EXPECT_THROW(compare_images(Image8(3, 3, 3), Image8(3, 4, 3)), Error);
  EXPECT_THROW(compare_images(Image8(3, 3, 3), Image8(3, 3, 4)), Error);
  EXPECT_THROW(difference_image(Image8(3, 3, 3), Image8(4, 3, 3)), Error);
}

TEST(ConvertChannels, AllPairs) {
  Image8 rgba(1, 1, 4);
  rgba.at(0, 0, 0) = 30;
  rgba.at(0, 0, 1) = 60;
  rgba.at(0, 0, 2) = 91;
  rgba.at(0, 0, 3) = 7;
  Image8 g = convert_channels(rgba, 1);
  EXPECT_EQ(g.at(0, 0), 60);  // round(181 / 3)
  Image8 ga = convert_channels(rgba, 2);
  EXPECT_EQ(ga.at(0, 0, 1), 7);
  Image8 rgb = convert_channels(g, 3);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(rgb.at(0, 0, c), 60);
  EXPECT_EQ(convert_channels(rgb, 4).at(0, 0, 3), 255);
  EXPECT_EQ(convert_channels(rgba, 4), rgba);
  EXPECT_FLOAT_EQ(convert_channels(ImageF(1, 1, 1, 0.25f), 4).at(0, 0, 3), 1.0f);
  EXPECT_THROW(convert_channels(rgba, 5), Error);
}

TEST(Framebuffer, PlanesAndClears) {
  Framebuffer fb(5, 3);
  EXPECT_EQ(fb.width(), 5);
  EXPECT_EQ(fb.height(), 3);
  EXPECT_EQ(fb.color_channels(), 4);
  EXPECT_EQ(fb.depth().width(), 5);
  EXPECT_EQ(fb.stencil().height(), 3);
  for (float v : fb.depth().values()) EXPECT_EQ(v, 1.0f);
  for (uint8_t v : fb.stencil().values()) EXPECT_EQ(v, 0);
  fb.clear_color(0.1f, 0.2f, 0.3f, 0.4f);
  fb.depth_at(4, 2) = 0.25f;
  fb.stencil_at(0, 0) = 9;
  EXPECT_FLOAT_EQ(fb.color_at(4, 2)[3], 0.4f);
  EXPECT_FLOAT_EQ(fb.color_at(0, 0)[1], 0.2f);
  fb.clear_depth();
  EXPECT_EQ(fb.depth_at(4, 2), 1.0f);
  fb.clear_stencil(3);
  EXPECT_EQ(fb.stencil_at(0, 0), 3);
  Framebuffer rgb(2, 2, 3);
  rgb.clear_color(1, 0.5f, 0.25f);
  EXPECT_FLOAT_EQ(rgb.color_at(1, 1)[2], 0.25f);
  EXPECT_EQ(rgb.color().size(), 12u);
  EXPECT_THROW(Framebuffer(2, 2, 2), Error);
  EXPECT_THROW(Framebuffer(0, 2), Error);
}
