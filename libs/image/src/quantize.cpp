// Quantization and dithering (see quantize.hpp). Ordered dithering after Bayer (1973);
// error diffusion after Floyd & Steinberg (1976), with the optional serpentine scan of
// Ulichney, "Digital Halftoning" (1987).
#include "cgpipe/image/quantize.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"

namespace cgpipe {
namespace {

bool is_alpha(int channel, int channels) {
  return (channels == 2 && channel == 1) || (channels == 4 && channel == 3);
}

// std::lround for 0 <= x < 2^52, without the library call: x - trunc(x) is exact there, and
// a fraction of exactly 0.5 rounds away from zero as lround does. (floor(x + 0.5) is not
// the same: 0.49999999999999994 + 0.5 rounds to 1.)
inline int round_non_negative(double x) {
  const int r = int(x);
  return x - double(r) >= 0.5 ? r + 1 : r;
}

}  // namespace

float srgb_encode(float linear) {
  if (!(linear > 0.0f)) return 0.0f;
  if (linear >= 1.0f) return 1.0f;
  return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

float srgb_decode(float encoded) {
  if (!(encoded > 0.0f)) return 0.0f;
  if (encoded >= 1.0f) return 1.0f;
  return encoded <= 0.04045f ? encoded / 12.92f : std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

int bayer_index(int x, int y, int n) {
  CGPIPE_CHECK(n == 2 || n == 4 || n == 8);
  static constexpr int kBase[2][2] = {{0, 2}, {3, 1}};  // [y][x] of M_2
  // Unrolled recursion: the finest bit of (x, y) picks the M_2 entry with the largest
  // multiplier (4^(k-1)), the coarsest bit the entry added last (M_2n = 4M_n + M_2 blocks).
  int m = 0;
  int xi = x & (n - 1), yi = y & (n - 1);
  int mult = n * n / 4;
  for (int bit = 1; bit < n; bit <<= 1) {
    m += mult * kBase[(yi & bit) ? 1 : 0][(xi & bit) ? 1 : 0];
    mult /= 4;
  }
  return m;
}

Image8 to_8bit(const ImageF& img, const QuantizeOptions& opt) {
  if (opt.levels < 2 || opt.levels > 256) fail("quantization levels {} out of range (2 to 256)", opt.levels);
  if (opt.dither == Dither::Ordered && opt.bayer_size != 4 && opt.bayer_size != 8)
    fail("Bayer matrix size {} is not 4 or 8", opt.bayer_size);
  Image8 out;
  if (img.empty()) return out;
  const int w = img.width(), h = img.height(), nc = img.channels();
  out.reset(w, h, nc);
  const int top = opt.levels - 1;
  const double to_byte = 255.0 / top;
  auto encoded = [&](float v, int c) -> float {
    if (!(v > 0.0f)) return 0.0f;  // also NaN
    v = std::min(v, 1.0f);
    return (opt.encoding == Encoding::Srgb && !is_alpha(c, nc)) ? srgb_encode(v) : v;
  };
  auto store = [&](int q) { return uint8_t(round_non_negative(q * to_byte)); };

  if (opt.dither == Dither::None) {
    // Each value on its own: rows in parallel. (encoded(...) is in [0, 1], so the products
    // are non-negative and small.)
    parallel_for(h, 16, [&](int64_t y0, int64_t y1) {
      for (int y = int(y0); y < int(y1); ++y) {
        const float* s = img.row(y);
        uint8_t* d = out.row(y);
        for (int x = 0; x < w; ++x, s += nc, d += nc)
          for (int c = 0; c < nc; ++c) d[c] = store(round_non_negative(double(encoded(s[c], c)) * top));
      }
    });
  } else if (opt.dither == Dither::Ordered) {
    const int n = opt.bayer_size;
    const double inv = 1.0 / double(n * n);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double t = (bayer_index(x, y, n) + 0.5) * inv;
        for (int c = 0; c < nc; ++c) {
          int q = int(std::floor(double(encoded(img.at(x, y, c), c)) * top + t));
          out.at(x, y, c) = store(std::clamp(q, 0, top));
        }
      }
  } else {
    // Error rows in level units, padded by one pixel on each side.
    std::vector<double> cur(size_t(w + 2) * nc, 0.0), next(size_t(w + 2) * nc, 0.0);
    for (int r = 0; r < h; ++r) {
      const int y = h - 1 - r;
      const bool reverse = opt.serpentine && (r & 1);
      const int dir = reverse ? -1 : 1;
      std::fill(next.begin(), next.end(), 0.0);
      for (int k = 0; k < w; ++k) {
        const int x = reverse ? w - 1 - k : k;
        for (int c = 0; c < nc; ++c) {
          double v = double(encoded(img.at(x, y, c), c)) * top + cur[size_t(x + 1) * nc + c];
          int q = std::clamp(int(std::lround(v)), 0, top);
          out.at(x, y, c) = store(q);
          double e = v - q;
          cur[size_t(x + 1 + dir) * nc + c] += e * (7.0 / 16.0);
          next[size_t(x + 1 - dir) * nc + c] += e * (3.0 / 16.0);
          next[size_t(x + 1) * nc + c] += e * (5.0 / 16.0);
          next[size_t(x + 1 + dir) * nc + c] += e * (1.0 / 16.0);
        }
      }
      std::swap(cur, next);
    }
  }
  return out;
}

ImageF to_float(const Image8& img) {
  ImageF out;
  if (img.empty()) return out;
  out.reset(img.width(), img.height(), img.channels());
  const uint8_t* s = img.data();
  float* d = out.data();
  for (size_t i = 0; i < img.size(); ++i) d[i] = float(s[i]) / 255.0f;
  return out;
}

}  // namespace cgpipe
