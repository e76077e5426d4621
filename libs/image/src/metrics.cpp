#include "cgpipe/image/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cgpipe/core/error.hpp"

namespace cgpipe {
namespace {

template <typename T>
void check_same_shape(const Image<T>& a, const Image<T>& b) {
  if (a.width() != b.width() || a.height() != b.height())
    fail("image sizes differ: {}x{} and {}x{}", a.width(), a.height(), b.width(), b.height());
  if (a.channels() != b.channels())
    fail("image channel counts differ: {} and {}", a.channels(), b.channels());
}

template <typename T>
ImageDiff compare(const Image<T>& a, const Image<T>& b, double peak) {
  check_same_shape(a, b);
  ImageDiff d;
  d.pixels = int64_t(a.width()) * a.height();
  if (a.empty()) {
    d.psnr = std::numeric_limits<double>::infinity();
    return d;
  }
  const int nc = a.channels();
  const T* pa = a.data();
  const T* pb = b.data();
  double sum = 0, sum_sq = 0;
  for (int64_t p = 0; p < d.pixels; ++p) {
    bool differs = false;
    for (int c = 0; c < nc; ++c, ++pa, ++pb) {
      double x = double(*pa), y = double(*pb);
      if (x == y || (std::isnan(x) && std::isnan(y))) continue;
      double e = std::fabs(x - y);  // inf or NaN when one side is not finite
      if (std::isnan(e)) e = std::numeric_limits<double>::infinity();
      differs = true;
      d.max_abs = std::max(d.max_abs, e);
      sum += e;
      sum_sq += e * e;
    }
    d.differing_pixels += differs ? 1 : 0;
  }
  const double n = double(d.pixels) * nc;
  d.mean_abs = sum / n;
  const double mse = sum_sq / n;
  d.psnr = mse == 0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(peak * peak / mse);
  return d;
}

}  // namespace

ImageDiff compare_images(const Image8& a, const Image8& b) { return compare(a, b, 255.0); }
ImageDiff compare_images(const ImageF& a, const ImageF& b) { return compare(a, b, 1.0); }

Image8 difference_image(const Image8& a, const Image8& b, double amplify) {
  check_same_shape(a, b);
  if (a.empty()) return {};
  const int nc = a.channels();
  const bool color = nc >= 3, alpha = nc == 2 || nc == 4;
  const int oc = color ? 3 : 1;
  Image8 out(a.width(), a.height(), oc);
  auto amp = [&](int d) { return uint8_t(std::min(255.0, std::round(amplify * d))); };
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const uint8_t* pa = a.pixel(x, y);
      const uint8_t* pb = b.pixel(x, y);
      uint8_t* o = out.pixel(x, y);
      uint8_t da = alpha ? amp(std::abs(int(pa[nc - 1]) - int(pb[nc - 1]))) : 0;
      for (int c = 0; c < oc; ++c) o[c] = std::max(amp(std::abs(int(pa[c]) - int(pb[c]))), da);
    }
  return out;
}

}  // namespace cgpipe
