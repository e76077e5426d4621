// Readers and writers: PPM/PGM and PFM round trips and byte layouts (row order), other
// formats through stb_image_write -> our decoder, and malformed files -> cgpipe::Error.
#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/image/io.hpp"

#ifdef CGPIPE_HAVE_LIBPNG
#include <png.h>
#endif

using namespace cgpipe;

namespace {

std::span<const uint8_t> bytes_of(const std::string& s) { return {reinterpret_cast<const uint8_t*>(s.data()), s.size()}; }
std::string str(const std::vector<uint8_t>& v) { return std::string(v.begin(), v.end()); }

Image8 random8(int w, int h, int c, uint32_t seed) {
  std::mt19937 rng(seed);
  Image8 img(w, h, c);
  for (auto& v : img.values()) v = uint8_t(rng());
  return img;
}

ImageF randomf(int w, int h, int c, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1e6f, 1e6f);
  ImageF img(w, h, c);
  for (auto& v : img.values()) v = u(rng);
  return img;
}

// A 3x2 image whose every value tells where it is: value = 10·row + column (+100 per channel).
Image8 asymmetric8(int c) {
  Image8 img(3, 2, c);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int k = 0; k < c; ++k) img.at(x, y, k) = uint8_t(10 * y + x + 100 * k);
  return img;
}

std::string out_dir() {
  const char* env = std::getenv("CGPIPE_TEST_OUT");
  std::string d = std::string(env ? env : "/tmp") + "/image_io";
  std::filesystem::create_directories(d);
  return d;
}

void stb_append(void* ctx, void* data, int size) {
  auto* v = static_cast<std::vector<uint8_t>*>(ctx);
  v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
}

// stb_image_write wants the top row first.
std::vector<uint8_t> top_first(const Image8& img) {
  std::vector<uint8_t> v;
  for (int r = img.height() - 1; r >= 0; --r) v.insert(v.end(), img.row(r), img.row(r) + img.width() * img.channels());
  return v;
}

}  // namespace

TEST(Ppm, RoundTripAndLayout) {
  for (int c : {1, 3}) {
    for (auto [w, h] : {std::pair{1, 1}, {7, 3}, {64, 65}, {3, 200}}) {
      Image8 img = random8(w, h, c, uint32_t(w * 1000 + h + c));
      std::vector<uint8_t> b = encode_ppm(img);
      EXPECT_EQ(decode_image8(b), img);
      ImageF f = decode_imagef(b);
      ASSERT_EQ(f.width(), w);
      for (size_t i = 0; i < f.size(); ++i) ASSERT_EQ(f.data()[i], float(img.data()[i]) / 255.0f);
    }
    Image8 a = asymmetric8(c);
    std::string s = str(encode_ppm(a));
    std::string header = c == 1 ? "P5\n3 2\n255\n" : "P6\n3 2\n255\n";
    ASSERT_EQ(s.substr(0, header.size()), header);
    // The file's first pixel is the image's top-left (row 1), the last its bottom-right.
    EXPECT_EQ(uint8_t(s[header.size()]), 10);
    EXPECT_EQ(uint8_t(s[s.size() - size_t(c)]), 2);
  }
  EXPECT_THROW(encode_ppm(Image8(2, 2, 4)), Error);
  EXPECT_THROW(encode_ppm(Image8(2, 2, 2)), Error);
}

TEST(Ppm, CommentsMaxvalAndSixteenBit) {
  std::string s = std::string("P5 # a comment\n# another\n2 1 # w h\n3\n") + std::string("\x00\x03", 2);
  Image8 img = decode_image8(bytes_of(s));
  EXPECT_EQ(img.at(0, 0), 0);
  EXPECT_EQ(img.at(1, 0), 255);
  std::string wide = std::string("P5\n2 1\n1000\n") + std::string("\x01\xF4\x03\xE8", 4);  // 500, 1000
  ImageF f = decode_imagef(bytes_of(wide));
  EXPECT_FLOAT_EQ(f.at(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(f.at(1, 0), 1.0f);
  EXPECT_EQ(decode_image8(bytes_of(wide)).at(0, 0), 128);  // round(127.5)
}

TEST(Pfm, RoundTripBothChannelCountsAndLayout) {
  for (int c : {1, 3}) {
    ImageF img = randomf(13, 7, c, uint32_t(c));
    img.at(2, 3, 0) = std::numeric_limits<float>::infinity();  // depth AOVs store +inf
    std::vector<uint8_t> b = encode_pfm(img);
    EXPECT_EQ(decode_imagef(b), img);
    // Bottom row first: the first stored float is image row 0.
    std::string s = str(b);
    std::string header = std::string(c == 1 ? "Pf" : "PF") + "\n13 7\n-1.0\n";
    ASSERT_EQ(s.substr(0, header.size()), header);
    float first;
    std::memcpy(&first, s.data() + header.size(), 4);
    EXPECT_EQ(first, img.at(0, 0, 0));
  }
  EXPECT_THROW(encode_pfm(ImageF(2, 2, 4)), Error);
}

TEST(Pfm, BigEndianFile) {
  // Hand-built big-endian gray PFM, 2x2, bottom row first: 1, 2 / 3, -0.5.
  std::string s = "Pf\n2 2\n1.0\n";
  for (float v : {1.0f, 2.0f, 3.0f, -0.5f}) {
    uint32_t u = std::bit_cast<uint32_t>(v);
    for (int k = 3; k >= 0; --k) s.push_back(char((u >> (8 * k)) & 0xFF));
  }
  ImageF img = decode_imagef(bytes_of(s));
  ASSERT_EQ(img.width(), 2);
  EXPECT_EQ(img.at(0, 0), 1.0f);
  EXPECT_EQ(img.at(1, 0), 2.0f);
  EXPECT_EQ(img.at(0, 1), 3.0f);
  EXPECT_EQ(img.at(1, 1), -0.5f);
  Image8 q = decode_image8(bytes_of(s));
  EXPECT_EQ(q.at(0, 1), 255);
  EXPECT_EQ(q.at(1, 1), 0);
}

TEST(Files, WriteReadAtomicByExtension) {
  std::string d = out_dir();
  Image8 rgb = random8(31, 17, 3, 5);
  write_image(d + "/a.png", rgb);
  write_image(d + "/a.ppm", rgb);
  EXPECT_EQ(read_image8(d + "/a.png"), rgb);
  EXPECT_EQ(read_image8(d + "/a.ppm"), rgb);
  Image8 gray = random8(5, 9, 1, 6);
  write_image(d + "/g.pgm", gray);
  EXPECT_EQ(read_image8(d + "/g.pgm"), gray);
  ImageF f = randomf(4, 4, 3, 7);
  write_pfm(d + "/f.pfm", f);
  EXPECT_EQ(read_imagef(d + "/f.pfm"), f);
  EXPECT_THROW(write_image(d + "/a.bmp", rgb), Error);
  try {
    read_image8(d + "/missing.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), d + "/missing.png");
  }
}

TEST(Stb, OtherFormatsDecode) {
  Image8 img = random8(19, 11, 3, 9);
  std::vector<uint8_t> top = top_first(img);
  std::vector<uint8_t> bmp, tga, jpg;
  ASSERT_TRUE(stbi_write_bmp_to_func(stb_append, &bmp, 19, 11, 3, top.data()));
  ASSERT_TRUE(stbi_write_tga_to_func(stb_append, &tga, 19, 11, 3, top.data()));
  EXPECT_EQ(decode_image8(bmp), img);
  EXPECT_EQ(decode_image8(tga), img);
  // JPEG is lossy: a flat image survives within a few levels, and orientation is kept.
  Image8 flat(16, 16, 3, 0);
  for (int y = 8; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      for (int k = 0; k < 3; ++k) flat.at(x, y, k) = 200;  // top half bright
  std::vector<uint8_t> ftop = top_first(flat);
  ASSERT_TRUE(stbi_write_jpg_to_func(stb_append, &jpg, 16, 16, 3, ftop.data(), 95));
  Image8 j = decode_image8(jpg);
  EXPECT_NEAR(j.at(4, 12, 0), 200, 6);
  EXPECT_NEAR(j.at(4, 3, 0), 0, 6);
  // Radiance HDR: floats as stored (RGBE keeps ~8 bits of mantissa).
  std::vector<float> hdr_top = {0.5f, 1.0f, 4.0f, 0.25f, 0.125f, 16.0f};  // 2x1
  std::vector<uint8_t> hdr;
  ASSERT_TRUE(stbi_write_hdr_to_func(stb_append, &hdr, 2, 1, 3, hdr_top.data()));
  ImageF h = decode_imagef(hdr);
  ASSERT_EQ(h.width(), 2);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(h.data()[i], hdr_top[size_t(i)], hdr_top[size_t(i)] * 0.01);
  Image8 h8 = decode_image8(hdr);
  EXPECT_EQ(h8.at(0, 0, 0), 128);  // round(0.5 · 255), linear as SPEC.md says
  EXPECT_EQ(h8.at(0, 0, 2), 255);
}

TEST(Malformed, EveryBadFileIsAnError) {
  std::string ppm = str(encode_ppm(random8(8, 8, 3, 1)));
  std::string pfm = str(encode_pfm(randomf(8, 8, 3, 2)));
  std::string png = str(encode_png(random8(8, 8, 3, 3)));
  std::vector<std::string> bad = {
      "",
      "P",
      "P6",
      "P6\n",
      "P6\n8",
      "P6\n8 8",
      "P6\n8 8\n255",
      "P6\n8 8\n255\n",              // no pixel data
      ppm.substr(0, ppm.size() - 1),  // one byte short
      "P6\n0 8\n255\nxxx",
      "P6\n-3 8\n255\nxxx",
      "P6\n65537 1\n255\nxxx",
      "P6\n65536 65536\n255\nxxx",  // absurd size: no allocation, an error
      "P6\n8 8\n0\nxxx",
      "P6\n8 8\n65536\nxxx",
      "P6\n8 8\n25x\nxxx",
      "P6\n99999999999999999999 8\n255\n",
      std::string("P5\n1 1\n100\n\xC8", 12),  // sample 200 > maxval 100
      "PF\n8 8\n0\n" + std::string(768, '\0'),  // scale 0
      "PF\n8 8\nnan\n" + std::string(768, '\0'),
      "PF\n8 8\n-1.0\n" + std::string(767, '\0'),
      pfm.substr(0, pfm.size() - 3),
      "PF\n16384 16384\n-1\n",
      png.substr(0, png.size() / 2),
      png.substr(0, 20),
      "GIF89a",
      "not an image at all",
      std::string(64, '\xFF'),
  };
  // A PNG whose IHDR claims 100000 x 100000.
  std::string huge = png;
  huge[16] = 0; huge[17] = 1; huge[18] = char(0x86); huge[19] = char(0xA0);
  huge[20] = 0; huge[21] = 1; huge[22] = char(0x86); huge[23] = char(0xA0);
  bad.push_back(huge);
  // 16000 x 16000 passes the size limit, but 100 bytes cannot hold it: refused before any
  // allocation for the pixels.
  std::string claims = png;
  claims[16] = 0; claims[17] = 0; claims[18] = char(0x3E); claims[19] = char(0x80);
  claims[20] = 0; claims[21] = 0; claims[22] = char(0x3E); claims[23] = char(0x80);
  try {
    decode_image8(bytes_of(claims));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("claims 16000x16000"), std::string::npos) << e.what();
  }
  for (size_t i = 0; i < bad.size(); ++i) {
    EXPECT_THROW(decode_image8(bytes_of(bad[i])), Error) << "case " << i;
    EXPECT_THROW(decode_imagef(bytes_of(bad[i])), Error) << "case " << i;
  }
  // Every truncation of a valid PPM and PFM fails cleanly.
  for (size_t n = 0; n < ppm.size(); n += 7) EXPECT_THROW(decode_image8(bytes_of(ppm.substr(0, n))), Error) << n;
  for (size_t n = 0; n < pfm.size(); n += 11) EXPECT_THROW(decode_imagef(bytes_of(pfm.substr(0, n))), Error) << n;
}

#ifdef CGPIPE_HAVE_LIBPNG
// 16-bit PNG (written by libpng): floats keep 16 bits, 8-bit reads round v / 257.
TEST(Stb, SixteenBitPng) {
  const uint16_t px[4] = {0, 257 * 100, 257 * 100 + 128, 65535};  // 4x1 gray, top row
  png_image im;
  std::memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  im.width = 4;
  im.height = 1;
  im.format = PNG_FORMAT_LINEAR_Y;
  png_alloc_size_t n = 0;
  ASSERT_TRUE(png_image_write_get_memory_size(im, n, 0, px, 0, nullptr));
  std::vector<uint8_t> mem(n);
  ASSERT_TRUE(png_image_write_to_memory(&im, mem.data(), &n, 0, px, 0, nullptr));
  mem.resize(n);
  ImageF f = decode_imagef(mem);
  ASSERT_EQ(f.width(), 4);
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(f.at(i, 0), float(px[i]) / 65535.0f);
  Image8 b = decode_image8(mem);
  EXPECT_EQ(b.at(0, 0), 0);
  EXPECT_EQ(b.at(1, 0), 100);
  EXPECT_EQ(b.at(2, 0), 100);  // 100.498 rounds down
  EXPECT_EQ(b.at(3, 0), 255);
}
#endif
