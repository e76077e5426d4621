// The golden-image helper itself (tests/support/golden.hpp) in a scratch directory, and
// two real goldens of this module: dithered gradients.
#include <gtest/gtest.h>

#include <filesystem>

#include "golden.hpp"
#include "cgpipe/image/quantize.hpp"

using namespace cgpipe;

namespace {
std::string scratch(const std::string& sub) {
  const char* env = std::getenv("CGPIPE_TEST_OUT");
  std::string d = std::string(env ? env : "/tmp") + "/image_golden_selftest/" + sub;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

Image8 gradient(int w, int h) {
  Image8 img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      img.at(x, y, 0) = uint8_t(x * 255 / (w - 1));
      img.at(x, y, 1) = uint8_t(y * 255 / (h - 1));
      img.at(x, y, 2) = 128;
    }
  return img;
}

ImageF float_gradient(int w, int h) {
  ImageF img(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y) = (float(x) + 0.5f) / float(w);
  return img;
}
}  // namespace

TEST(Golden, BlessThenPassThenFailWithImages) {
  std::string dir = scratch("ref"), out = scratch("out");
  Image8 img = gradient(32, 16);
  EXPECT_NE(check_golden(img, "sub/g", dir, out, false), "");  // no reference yet
  EXPECT_TRUE(std::filesystem::exists(out + "/golden/sub/g.actual.png"));
  EXPECT_EQ(check_golden(img, "sub/g", dir, out, true), "");
  EXPECT_TRUE(std::filesystem::exists(dir + "/sub/g.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/sub/g.json"));
  EXPECT_EQ(check_golden(img, "sub/g", dir, out, false), "");

  Image8 off = img;
  off.at(3, 4, 1) += 2;
  std::string msg = check_golden(off, "sub/g", dir, out, false);  // exact by default
  EXPECT_NE(msg.find("max_abs 2"), std::string::npos) << msg;
  EXPECT_EQ(read_image8(out + "/golden/sub/g.actual.png"), off);
  EXPECT_EQ(read_image8(out + "/golden/sub/g.diff.png").at(3, 4, 1), 16);

  write_file_atomic(dir + "/sub/g.json", std::string(R"({"metric": "max_abs", "tolerance": 2})"));
  EXPECT_EQ(check_golden(off, "sub/g", dir, out, false), "");
  write_file_atomic(dir + "/sub/g.json", std::string(R"({"metric": "mean_abs", "tolerance": 0.0015})"));
  EXPECT_EQ(check_golden(off, "sub/g", dir, out, false), "");  // 2 / 1536 = 0.0013
  write_file_atomic(dir + "/sub/g.json", std::string(R"({"metric": "psnr", "tolerance": 80})"));
  EXPECT_NE(check_golden(off, "sub/g", dir, out, false), "");  // psnr 74 dB
  write_file_atomic(dir + "/sub/g.json", std::string(R"({"metric": "psnr", "tolerance": 60})"));
  EXPECT_EQ(check_golden(off, "sub/g", dir, out, false), "");
  write_file_atomic(dir + "/sub/g.json", std::string(R"({"metric": "rms", "tolerance": 1})"));
  EXPECT_NE(check_golden(off, "sub/g", dir, out, false).find("rms"), std::string::npos);
  write_file_atomic(dir + "/sub/g.json", std::string(R"({"metric": "max_abs", "tolerance": 0, "x": 1})"));
  EXPECT_NE(check_golden(off, "sub/g", dir, out, false).find("x"), std::string::npos);
  std::filesystem::remove(dir + "/sub/g.json");
  EXPECT_NE(check_golden(gradient(31, 16), "sub/g", dir, out, false).find("31x16"), std::string::npos);
}

TEST(Golden, DitheredGradients) {
  ImageF g = float_gradient(256, 48);
  expect_golden(to_8bit(g, {.dither = Dither::FloydSteinberg, .levels = 2}), "image/floyd_steinberg_gradient");
  expect_golden(to_8bit(g, {.dither = Dither::Ordered, .levels = 2, .bayer_size = 8}), "image/bayer8_gradient");
  expect_golden(to_8bit(g, {.dither = Dither::Ordered, .levels = 4, .bayer_size = 4}), "image/bayer4_4levels_gradient");
}
