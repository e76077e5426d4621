// The PNG encoder against two independent decoders (stb_image and libpng), plus a chunk/CRC/
// zlib check of the file structure by hand and a check of the DEFLATE block walker against
// libdeflate's decompressor.
#include <gtest/gtest.h>
#include <libdeflate.h>
#include <stb_image.h>

#include <cstring>
#include <random>

#ifdef CGPIPE_HAVE_LIBPNG
#include <png.h>
#endif

#include "../src/deflate_blocks.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/image/io.hpp"

using namespace cgpipe;

namespace {

// Noise, flat areas and gradients: exercises stored, fixed and dynamic deflate blocks.
Image8 make_test_image(int w, int h, int c, uint32_t seed) {
  std::mt19937 rng(seed);
  Image8 img(w, h, c);
  int kind_seed = int(rng() % 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) {
        int kind = (x / 37 + y / 23 + kind_seed) % 3;
        uint8_t v = kind == 0 ? uint8_t(rng()) : kind == 1 ? uint8_t(40 * k + 7) : uint8_t(x * 3 + y * 5 + k * 50);
        img.at(x, y, k) = v;
      }
  return img;
}

Image8 decode_with_stb(const std::vector<uint8_t>& png) {
  int w, h, c;
  uint8_t* px = stbi_load_from_memory(png.data(), int(png.size()), &w, &h, &c, 0);
  EXPECT_NE(px, nullptr) << (stbi_failure_reason() ? stbi_failure_reason() : "");
  Image8 img;
  if (!px) return img;
  img.reset(w, h, c);
  const size_t row = size_t(w) * size_t(c);
  for (int r = 0; r < h; ++r) std::memcpy(img.row(h - 1 - r), px + size_t(r) * row, row);
  stbi_image_free(px);
  return img;
}

#ifdef CGPIPE_HAVE_LIBPNG
Image8 decode_with_libpng(const std::vector<uint8_t>& png) {
  png_image im;
  std::memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  Image8 img;
  if (!png_image_begin_read_from_memory(&im, png.data(), png.size())) {
    ADD_FAILURE() << "libpng: " << im.message;
    return img;
  }
  int c = PNG_IMAGE_PIXEL_CHANNELS(im.format);
  img.reset(int(im.width), int(im.height), c);
  // Default (positive) row stride: the file's top row first in memory.
  std::vector<uint8_t> buf(PNG_IMAGE_SIZE(im));
  if (!png_image_finish_read(&im, nullptr, buf.data(), 0, nullptr)) {
    ADD_FAILURE() << "libpng: " << im.message;
    png_image_free(&im);
    return {};
  }
  const size_t row = size_t(im.width) * size_t(c);
  for (int r = 0; r < img.height(); ++r) std::memcpy(img.row(img.height() - 1 - r), buf.data() + size_t(r) * row, row);
  png_image_free(&im);
  return img;
}
#endif

uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

// Walks the chunks, checks every CRC, and inflates the joined IDAT data with libdeflate
// (which checks the zlib header and the Adler-32); returns the raw filtered size.
size_t check_structure(const std::vector<uint8_t>& png, int w, int h, int c) {
  static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  EXPECT_EQ(std::memcmp(png.data(), sig, 8), 0);
  size_t at = 8;
  std::vector<uint8_t> z;
  bool ihdr = false, iend = false;
  while (at + 12 <= png.size()) {
    uint32_t n = be32(&png[at]);
    EXPECT_LE(at + 12 + n, png.size());
    if (at + 12 + n > png.size()) return 0;
    std::string type(reinterpret_cast<const char*>(&png[at + 4]), 4);
    EXPECT_EQ(be32(&png[at + 8 + n]), libdeflate_crc32(0, &png[at + 4], n + 4)) << type;
    if (type == "IHDR") {
      ihdr = true;
      EXPECT_EQ(be32(&png[at + 8]), uint32_t(w));
      EXPECT_EQ(be32(&png[at + 12]), uint32_t(h));
      static const int kType[5] = {0, 0, 4, 2, 6};
      EXPECT_EQ(png[at + 16], 8);
      EXPECT_EQ(png[at + 17], kType[c]);
    } else if (type == "IDAT") {
      z.insert(z.end(), png.begin() + long(at) + 8, png.begin() + long(at) + 8 + n);
    } else if (type == "IEND") {
      iend = true;
    }
    at += 12 + n;
  }
  EXPECT_EQ(at, png.size());
  EXPECT_TRUE(ihdr && iend);
  EXPECT_EQ((z[0] * 256 + z[1]) % 31, 0);
  size_t raw_n = size_t(h) * (size_t(w) * size_t(c) + 1);
  std::vector<uint8_t> raw(raw_n + 1);
  libdeflate_decompressor* d = libdeflate_alloc_decompressor();
  size_t got = 0;
  auto r = libdeflate_zlib_decompress(d, z.data(), z.size(), raw.data(), raw.size(), &got);
  libdeflate_free_decompressor(d);
  EXPECT_EQ(r, LIBDEFLATE_SUCCESS);
  EXPECT_EQ(got, raw_n);
  for (size_t row = 0; row < size_t(h); ++row) EXPECT_LE(raw[row * (raw_n / size_t(h))], 4) << "filter type";
  return got;
}

}  // namespace

TEST(Png, RoundTripAllChannelsLevelsFiltersOddSizes) {
  const int sizes[][2] = {{1, 1}, {1, 9}, {9, 1}, {3, 5}, {17, 13}, {63, 31}, {250, 7}};
  const PngFilter filters[] = {PngFilter::Adaptive, PngFilter::None, PngFilter::Sub,
                               PngFilter::Up,       PngFilter::Average, PngFilter::Paeth};
  uint32_t seed = 1;
  int cases = 0;
  for (auto& s : sizes)
    for (int c = 1; c <= 4; ++c)
      for (int level = 0; level <= 12; ++level)
        for (PngFilter f : filters) {
          if (level % 4 != 1 && f != PngFilter::Adaptive && s[0] > 20) continue;  // keep it quick
          Image8 img = make_test_image(s[0], s[1], c, seed++);
          std::vector<uint8_t> png = encode_png(img, {.level = level, .filter = f});
          ASSERT_EQ(decode_with_stb(png), img) << s[0] << "x" << s[1] << " c" << c << " level " << level;
#ifdef CGPIPE_HAVE_LIBPNG
          ASSERT_EQ(decode_with_libpng(png), img) << s[0] << "x" << s[1] << " c" << c << " level " << level;
#endif
          ++cases;
        }
  EXPECT_GT(cases, 500);
}

// Images big enough for several independently compressed bands (512 KiB each), with noise
// so that some bands contain stored blocks, at every level.
TEST(Png, MultiBandRoundTrip) {
  const int sizes[][3] = {{701, 300, 4}, {1001, 641, 3}, {333, 1900, 1}, {4097, 67, 2}};
  uint32_t seed = 100;
  for (auto& s : sizes)
    for (int level : {0, 1, 2, 6, 9, 12}) {
      Image8 img = make_test_image(s[0], s[1], s[2], seed++);
      std::vector<uint8_t> png = encode_png(img, {.level = level});
      check_structure(png, s[0], s[1], s[2]);
      ASSERT_EQ(decode_with_stb(png), img) << s[0] << "x" << s[1] << " level " << level;
#ifdef CGPIPE_HAVE_LIBPNG
      ASSERT_EQ(decode_with_libpng(png), img) << s[0] << "x" << s[1] << " level " << level;
#endif
    }
}

TEST(Png, StructureChunksCrcAdler) {
  for (int c = 1; c <= 4; ++c) {
    Image8 img = make_test_image(129, 77, c, 7u + unsigned(c));
    check_structure(encode_png(img), 129, 77, c);
  }
}

TEST(Png, TopRowIsStoredFirst) {
  Image8 img(2, 3, 3, 0);
  img.at(0, 2, 0) = 255;  // top-left pixel red
  img.at(1, 0, 2) = 255;  // bottom-right pixel blue
  std::vector<uint8_t> png = encode_png(img);
  int w, h, c;
  uint8_t* px = stbi_load_from_memory(png.data(), int(png.size()), &w, &h, &c, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(px[0], 255);             // file row 0, pixel 0: red
  EXPECT_EQ(px[(2 * 2 + 1) * 3 + 2], 255);  // file row 2, pixel 1: blue
  EXPECT_EQ(px[2], 0);
  stbi_image_free(px);
}

TEST(Png, SameBytesAfterDecodeAndReencode) {
  Image8 img = make_test_image(300, 200, 3, 3);
  std::vector<uint8_t> a = encode_png(img);
  EXPECT_EQ(a, encode_png(decode_image8(a)));
}

TEST(Png, BadOptionsAndEmptyImageThrow) {
  Image8 img(4, 4, 3);
  EXPECT_THROW(encode_png(img, {.level = 13}), Error);
  EXPECT_THROW(encode_png(img, {.level = -1}), Error);
  EXPECT_THROW(encode_png(Image8()), Error);
}

// The block walker against libdeflate's decompressor: the stream ends where the
// decompressor stopped reading, and the final block is where we think it is (clearing its
// BFINAL bit and appending a final empty block still decodes to the same data).
TEST(DeflateLayout, AgreesWithLibdeflate) {
  std::mt19937 rng(42);
  libdeflate_decompressor* d = libdeflate_alloc_decompressor();
  for (int trial = 0; trial < 200; ++trial) {
    size_t n = size_t(rng() % 200000);
    std::vector<uint8_t> data(n);
    int mode = trial % 4;
    for (size_t i = 0; i < n; ++i)
      data[i] = mode == 0 ? uint8_t(rng()) : mode == 1 ? uint8_t(i / 1000) : mode == 2 ? uint8_t(rng() % 4) : uint8_t((i * i) >> 7);
    int level = int(rng() % 13);
    libdeflate_compressor* comp = libdeflate_alloc_compressor(level);
    std::vector<uint8_t> out(libdeflate_deflate_compress_bound(comp, n) + 8);
    size_t m = libdeflate_deflate_compress(comp, data.data(), n, out.data(), out.size());
    libdeflate_free_compressor(comp);
    ASSERT_GT(m, 0u);
    out.resize(m);
    detail::DeflateLayout lay = detail::deflate_layout(out);
    std::vector<uint8_t> back(n + 1);
    size_t in_used = 0, out_got = 0;
    ASSERT_EQ(libdeflate_deflate_decompress_ex(d, out.data(), m, back.data(), back.size(), &in_used, &out_got),
              LIBDEFLATE_SUCCESS);
    EXPECT_EQ((lay.end_bit + 7) / 8, in_used) << "trial " << trial;
    EXPECT_EQ(out[lay.final_block_bit / 8] >> (lay.final_block_bit % 8) & 1, 1);
    // Chain a fixed-Huffman final empty block (bits 1, 01, then EOB 0000000) after it.
    std::vector<uint8_t> chained = out;
    chained[lay.final_block_bit / 8] &= uint8_t(~(1u << (lay.final_block_bit % 8)));
    chained.resize((lay.end_bit + 10 + 7) / 8 + 1, 0);
    if (lay.end_bit % 8) chained[lay.end_bit / 8] &= uint8_t((1u << (lay.end_bit % 8)) - 1);
    for (size_t i = (lay.end_bit + 7) / 8; i < chained.size(); ++i) chained[i] = 0;
    uint64_t p = lay.end_bit;
    chained[p / 8] |= uint8_t(1u << (p % 8));        // BFINAL = 1
    chained[(p + 1) / 8] |= uint8_t(1u << ((p + 1) % 8));  // BTYPE = 01 (LSB first)
    ASSERT_EQ(libdeflate_deflate_decompress_ex(d, chained.data(), chained.size(), back.data(), back.size(),
                                               &in_used, &out_got),
              LIBDEFLATE_SUCCESS) << "trial " << trial;
    ASSERT_EQ(out_got, n);
    EXPECT_TRUE(std::equal(data.begin(), data.end(), back.begin()));
  }
  libdeflate_free_decompressor(d);
}
