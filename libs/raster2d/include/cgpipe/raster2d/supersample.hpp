// Supersampling antialiasing: N subsamples per pixel, resolved by unweighted area sampling
// (box) or by a weighted filter (tent, Gaussian) over the subsamples of the pixel and its
// neighbours. Foley, van Dam et al., "Computer Graphics: Principles and Practice", 3.17
// (unweighted and weighted area sampling) and 14.10 (supersampling, filtering).
//
// How a shape is sampled. N = s² subsamples (s = 1..16). Subsample (i, j), i, j = 0..s−1,
// of pixel (x, y) lies at (x, y) + o(i, j) with
//     o(i, j) = ((i + (s − 1 − j + 0.5)/s)/s − 0.5,  (j + (i + 0.5)/s)/s − 0.5),
// one sample in each cell of the s×s grid, shifted within its cell so that the N samples of a
// pixel also have N distinct x and N distinct y values (the "N-rooks" arrangement; N = 4 is
// the rotated grid (±1/8, ±3/8)): a pixel cut by one axis-aligned edge gets its exact area
// within 1/(2N), not 1/(2s); a pixel holding a corner within 1/s. A subsample is inside a
// shape when the shape's inside test holds at its position (polygons: the scanline fill's
// rules; the drawing turns lines and outlines into areas). Sample k = i + s·j of every pixel
// is produced at once by filling the shape translated by −o(i, j) at pixel centers, so a
// shape is scan converted N times by the ordinary span rasterizers.
//
// How samples are resolved into a coverage c in [0, 1] per pixel:
//   box:       c = (inside samples of the pixel) / N.
//   tent:      c = Σ w(p_s − p) / Σ w(p_s − p) over all subsamples of the 3×3 pixel block
//              around p (numerator: inside ones), w(d) = max(0, 1 − |dx|)·max(0, 1 − |dy|).
//   gaussian:  the same with w(d) = exp(−|d|² / (2σ²)), σ = 0.5 pixel, truncated to the 3×3
//              block (|dx|, |dy| < 1.5).
// A fully covered neighbourhood gives c = 1 for every filter.
#pragma once

#include <cstdint>
#include <vector>

#include "cgpipe/core/transform2d.hpp"
#include "cgpipe/raster2d/raster.hpp"

namespace cgpipe::raster2d {

enum class AaFilter { Box, Tent, Gaussian };

// The N offsets o(i, j) above, sample k = i + s·j. N must be a square in 1..256.
std::vector<Vec2d> subsample_offsets(int n);
// True when n is a valid subsample count.
bool valid_subsample_count(int n);

// Per-pixel coverage of one shape, accumulated sample by sample and resolved on request.
// Holds a width x height float buffer; only the touched rectangle is visited and cleared.
class CoverageAccumulator {
 public:
  CoverageAccumulator(int width, int height, int subsamples, AaFilter filter);

  int subsamples() const { return n_; }
  const std::vector<Vec2d>& offsets() const { return offsets_; }
  // Subsample k of the pixels x_begin <= x < x_end of row y is inside the shape.
  void add_span(int k, int y, int x_begin, int x_end);
  // Calls fn(x, y, coverage) for every pixel with coverage > 0, then clears the buffer.
  void resolve(FunctionRef<void(int x, int y, float coverage)> fn);

 private:
  int w_, h_, n_;
  AaFilter filter_;
  std::vector<Vec2d> offsets_;
  std::vector<float> weights_;  // per sample: 3 x-weights then 3 y-weights (dx, dy = −1, 0, 1)
  float norm_ = 1;
  std::vector<float> acc_;
  int64_t x0_, y0_, x1_, y1_;  // touched rectangle (inclusive)
};

}  // namespace cgpipe::raster2d
