// Image<T> storage: uninitialized allocation (Image::uninitialized, reset_uninitialized) has
// the size, layout and checks of the filling constructor, and keeps its storage when reset to
// a size that fits; values written are read back as in an image built by the filling constructor.
#include <gtest/gtest.h>

#include <cstdint>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/image.hpp"

namespace cgpipe {
namespace {

TEST(ImageStorage, UninitializedHasTheShapeOfAFilledImage) {
  for (int c = 1; c <= 4; ++c) {
    ImageF u = ImageF::uninitialized(37, 19, c);
    const ImageF filled(37, 19, c, 0.75f);
    EXPECT_EQ(u.width(), 37);
    EXPECT_EQ(u.height(), 19);
    EXPECT_EQ(u.channels(), c);
    EXPECT_EQ(u.size(), filled.size());
    EXPECT_EQ(u.pixel(5, 7) - u.data(), filled.pixel(5, 7) - filled.data());
    u.fill(0.75f);
    EXPECT_TRUE(u == filled);
  }
}

TEST(ImageStorage, UninitializedValuesCanBeWrittenAndReadBack) {
  Image8 u = Image8::uninitialized(11, 6, 3);
  Image8 ref(11, 6, 3);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 11; ++x)
      for (int c = 0; c < 3; ++c) {
        const auto v = uint8_t((x * 7 + y * 13 + c * 29) & 0xff);
        u.at(x, y, c) = v;
        ref.at(x, y, c) = v;
      }
  EXPECT_TRUE(u == ref);
  const Image8 copy = u;  // copies keep the values
  EXPECT_TRUE(copy == ref);
}

TEST(ImageStorage, ResetUninitializedKeepsStorageThatFits) {
  ImageF img(64, 32, 3, 1.0f);
  const float* before = img.data();
  img.reset_uninitialized(32, 32, 3);  // smaller: the same allocation
  EXPECT_EQ(img.data(), before);
  EXPECT_EQ(img.size(), size_t(32) * 32 * 3);
  img.reset_uninitialized(64, 32, 3);  // back to the capacity: still the same
  EXPECT_EQ(img.data(), before);
  EXPECT_EQ(img.width(), 64);
  img.reset(64, 32, 3, 2.0f);  // a filling reset after it writes every value
  for (float v : img.values()) ASSERT_EQ(v, 2.0f);
}

TEST(ImageStorage, UninitializedRejectsAbsurdSizes) {
  EXPECT_THROW(ImageF::uninitialized(0, 10, 3), Error);
  EXPECT_THROW(ImageF::uninitialized(10, -1, 3), Error);
  EXPECT_THROW(ImageF::uninitialized(10, 10, 5), Error);
  EXPECT_THROW(ImageF::uninitialized(kMaxImageDim, kMaxImageDim, 1), Error);  // too many pixels: no allocation
  ImageF img;
  EXPECT_THROW(img.reset_uninitialized(kMaxImageDim + 1, 1, 1), Error);
  EXPECT_TRUE(img.empty());
}

}  // namespace
}  // namespace cgpipe
