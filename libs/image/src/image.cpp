#include "cgpipe/image/image.hpp"

#include <type_traits>

#include "cgpipe/core/error.hpp"

namespace cgpipe {

void check_image_size(int64_t width, int64_t height, int64_t channels) {
  if (width <= 0 || height <= 0 || width > kMaxImageDim || height > kMaxImageDim)
    fail("image size {}x{} is out of range (1 to {} per side)", width, height, kMaxImageDim);
  if (width * height > kMaxImagePixels)
    fail("image size {}x{} has too many pixels (limit {})", width, height, kMaxImagePixels);
  if (channels < 1 || channels > 4) fail("image channel count {} is out of range (1 to 4)", channels);
}

}  // namespace cgpipe

namespace cgpipe {
namespace {

template <typename T>
Image<T> convert_channels_impl(const Image<T>& img, int channels, T opaque) {
  if (channels < 1 || channels > 4) fail("image channel count {} is out of range (1 to 4)", channels);
  if (img.channels() == channels || img.empty()) return img;
  Image<T> out(img.width(), img.height(), channels);
  const int ic = img.channels();
  const bool in_alpha = ic == 2 || ic == 4, out_alpha = channels == 2 || channels == 4;
  const bool in_color = ic >= 3, out_color = channels >= 3;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const T* s = img.pixel(x, y);
      T* d = out.pixel(x, y);
      if (out_color) {
        for (int c = 0; c < 3; ++c) d[c] = in_color ? s[c] : s[0];
      } else if (in_color) {
        if constexpr (std::is_integral_v<T>)
          d[0] = T((unsigned(s[0]) + s[1] + s[2] + 1) / 3);
        else
          d[0] = (s[0] + s[1] + s[2]) / T(3);
      } else {
        d[0] = s[0];
      }
      if (out_alpha) d[channels - 1] = in_alpha ? s[ic - 1] : opaque;
    }
  return out;
}

}  // namespace

Image8 convert_channels(const Image8& img, int channels) { return convert_channels_impl<uint8_t>(img, channels, 255); }
ImageF convert_channels(const ImageF& img, int channels) { return convert_channels_impl<float>(img, channels, 1.0f); }

}  // namespace cgpipe
