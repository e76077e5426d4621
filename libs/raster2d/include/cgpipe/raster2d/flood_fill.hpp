// Iterative flood (seed) fill of 4- or 8-connected regions of one exact color, by spans with
// an explicit stack — no recursion, so an 8K image cannot overflow the call stack.
// Foley, van Dam et al., "Computer Graphics: Principles and Practice", 19.5.2; Heckbert,
// "A seed fill algorithm", Graphics Gems I, 1990.
#pragma once

#include <cstdint>
#include <span>

#include "cgpipe/image/image.hpp"
#include "cgpipe/raster2d/raster.hpp"

namespace cgpipe::raster2d {

struct FloodFillOptions {
  int connectivity = 4;  // 4 or 8
  // The fill never leaves these pixels (intersected with the image); empty = whole image.
  Bounds bounds{};
};

// Replaces the connected region of pixels whose color equals the seed pixel's exactly (all
// channels) with `color` (img.channels() values). A seed outside the image or bounds, or a
// seed already of the fill color, changes nothing. Returns the number of pixels changed.
int64_t flood_fill(ImageF& img, int64_t seed_x, int64_t seed_y, std::span<const float> color,
                   const FloodFillOptions& opt = {});

}  // namespace cgpipe::raster2d
