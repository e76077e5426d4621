// Supersampling: sample offsets, separable filter weights and the coverage accumulator.
#include "cgpipe/raster2d/supersample.hpp"

#include <algorithm>
#include <cmath>

#include "cgpipe/core/check.hpp"

namespace cgpipe::raster2d {

bool valid_subsample_count(int n) {
  if (n < 1 || n > 256) return false;
  int s = int(std::lround(std::sqrt(double(n))));
  return s * s == n;
}

std::vector<Vec2d> subsample_offsets(int n) {
  CGPIPE_CHECK(valid_subsample_count(n));
  const int s = int(std::lround(std::sqrt(double(n))));
  std::vector<Vec2d> o(static_cast<size_t>(n));
  for (int j = 0; j < s; ++j)
    for (int i = 0; i < s; ++i)
      o[size_t(i + s * j)] = {(i + (s - 1 - j + 0.5) / s) / s - 0.5, (j + (i + 0.5) / s) / s - 0.5};
  return o;
}

namespace {
double filter_1d(AaFilter f, double t) {
  switch (f) {
    case AaFilter::Box: return std::fabs(t) <= 0.5 ? 1.0 : 0.0;
    case AaFilter::Tent: return std::max(0.0, 1.0 - std::fabs(t));
    case AaFilter::Gaussian: return std::exp(-t * t / (2 * 0.25));
  }
  return 0;
}
}  // namespace

CoverageAccumulator::CoverageAccumulator(int width, int height, int subsamples, AaFilter filter)
    : w_(width), h_(height), n_(subsamples), filter_(filter), offsets_(subsample_offsets(subsamples)),
      acc_(size_t(width) * size_t(height), 0.0f), x0_(width), y0_(height), x1_(-1), y1_(-1) {
  weights_.resize(size_t(n_) * 6);
  double total = 0;
  for (int k = 0; k < n_; ++k) {
    double sx = 0, sy = 0;
    for (int e = -1; e <= 1; ++e) {
      // Sample k of the pixel at p + e contributes to p with weight w(o_k + e) (p_s − p = e + o_k).
      double wx = filter == AaFilter::Box ? (e == 0 ? 1.0 : 0.0) : filter_1d(filter, offsets_[size_t(k)].x + e);
      double wy = filter == AaFilter::Box ? (e == 0 ? 1.0 : 0.0) : filter_1d(filter, offsets_[size_t(k)].y + e);
      weights_[size_t(k) * 6 + size_t(e + 1)] = float(wx);
      weights_[size_t(k) * 6 + 3 + size_t(e + 1)] = float(wy);
      sx += wx;
      sy += wy;
    }
    total += sx * sy;
  }
  norm_ = float(1.0 / total);
}

void CoverageAccumulator::add_span(int k, int y, int xb, int xe) {
  CGPIPE_DCHECK(k >= 0 && k < n_ && y >= 0 && y < h_ && xb >= 0 && xe <= w_ && xb < xe);
  const float* wt = &weights_[size_t(k) * 6];
  const int r = filter_ == AaFilter::Box ? 0 : 1;
  // The sample at pixel q contributes to pixels p = q − e.
  for (int ey = -r; ey <= r; ++ey) {
    const int py = y - ey;
    if (py < 0 || py >= h_) continue;
    float* row = acc_.data() + size_t(py) * size_t(w_);
    for (int ex = -r; ex <= r; ++ex) {
      const float wgt = wt[ex + 1] * wt[3 + ey + 1];
      if (wgt == 0) continue;
      const int a = std::max(xb - ex, 0), b = std::min(xe - ex, w_);
      for (int x = a; x < b; ++x) row[x] += wgt;
    }
  }
  x0_ = std::min<int64_t>(x0_, std::max(xb - r, 0));
  x1_ = std::max<int64_t>(x1_, std::min(xe - 1 + r, w_ - 1));
  y0_ = std::min<int64_t>(y0_, std::max(y - r, 0));
  y1_ = std::max<int64_t>(y1_, std::min(y + r, h_ - 1));
}

void CoverageAccumulator::resolve(FunctionRef<void(int, int, float)> fn) {
  for (int64_t y = y0_; y <= y1_; ++y) {
    float* row = acc_.data() + size_t(y) * size_t(w_);
    for (int64_t x = x0_; x <= x1_; ++x) {
      if (row[x] > 0) fn(int(x), int(y), std::min(1.0f, row[x] * norm_));
      row[x] = 0;
    }
  }
  x0_ = w_, y0_ = h_, x1_ = -1, y1_ = -1;
}

}  // namespace cgpipe::raster2d
