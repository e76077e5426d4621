// Image<T>: a 2D array of pixels with any channel count, 8-bit or float. Row 0 is the
// BOTTOM row (OpenGL window coordinates, SPEC.md section 1); the file writers and readers
// flip, so files keep the top row first and texture v = 0 is row 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "cgpipe/core/default_init.hpp"

namespace cgpipe {

// Largest image accepted anywhere (absurd sizes are an error, not an allocation).
inline constexpr int kMaxImageDim = 65536;
inline constexpr int64_t kMaxImagePixels = int64_t(1) << 28;  // 16384 x 16384

// Throws cgpipe::Error when w x h x channels is not a sane image size.
void check_image_size(int64_t width, int64_t height, int64_t channels);

template <typename T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels, T fill = T{}) { reset(width, height, channels, fill); }

  // An image whose values are indeterminate (nothing is written, not even zeros): only for
  // buffers the caller overwrites completely before reading them, such as a framebuffer that
  // each tile clears right before it rasterizes. Reading a value first is a bug.
  static Image uninitialized(int width, int height, int channels) {
    Image img;
    img.reset_uninitialized(width, height, channels);
    return img;
  }

  void reset(int width, int height, int channels, T fill = T{}) {
    check_image_size(width, height, channels);
    w_ = width;
    h_ = height;
    c_ = channels;
    data_.assign(size_t(width) * size_t(height) * size_t(channels), fill);
  }
  // As uninitialized(): the new size with indeterminate values (the storage is kept when it
  // is large enough, so a buffer reset every frame is allocated once).
  void reset_uninitialized(int width, int height, int channels) {
    check_image_size(width, height, channels);
    w_ = width;
    h_ = height;
    c_ = channels;
    data_.clear();
    data_.resize(size_t(width) * size_t(height) * size_t(channels));
  }

  int width() const { return w_; }
  int height() const { return h_; }
  int channels() const { return c_; }
  bool empty() const { return data_.empty(); }
  bool contains(int64_t x, int64_t y) const { return x >= 0 && y >= 0 && x < w_ && y < h_; }

  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  size_t size() const { return data_.size(); }
  std::span<T> values() { return data_; }
  std::span<const T> values() const { return data_; }

  // Row y (0 = bottom), channels interleaved.
  T* row(int y) { return data_.data() + size_t(y) * size_t(w_) * size_t(c_); }
  const T* row(int y) const { return data_.data() + size_t(y) * size_t(w_) * size_t(c_); }
  T* pixel(int x, int y) { return row(y) + size_t(x) * size_t(c_); }
  const T* pixel(int x, int y) const { return row(y) + size_t(x) * size_t(c_); }
  T& at(int x, int y, int c = 0) { return pixel(x, y)[c]; }
  const T& at(int x, int y, int c = 0) const { return pixel(x, y)[c]; }

  void fill(T v) { std::fill(data_.begin(), data_.end(), v); }

  bool operator==(const Image& o) const {
    return w_ == o.w_ && h_ == o.h_ && c_ == o.c_ && data_ == o.data_;
  }

 private:
  int w_ = 0, h_ = 0, c_ = 0;
  std::vector<T, DefaultInitAllocator<T>> data_;
};

using Image8 = Image<uint8_t>;
using ImageF = Image<float>;

// The same pixels with another channel count (1 gray, 2 gray+alpha, 3 RGB, 4 RGBA): gray is
// replicated to RGB, RGB becomes gray as the mean of r, g, b (rounded), a missing alpha is
// opaque (255 or 1) and a dropped alpha is discarded.
Image8 convert_channels(const Image8& img, int channels);
ImageF convert_channels(const ImageF& img, int channels);

}  // namespace cgpipe
