// Color quantization of linear float images to 8 bits (SPEC.md section 1: round(clamp(c)·255),
// or sRGB encoding on request), with optional ordered (Bayer) or Floyd–Steinberg error-diffusion
// dithering. Floyd & Steinberg, "An adaptive algorithm for spatial greyscale", 1976; Bayer 1973.
#pragma once

#include "cgpipe/image/image.hpp"

namespace cgpipe {

enum class Encoding { Linear, Srgb };
enum class Dither { None, Ordered, FloydSteinberg };

struct QuantizeOptions {
  Encoding encoding = Encoding::Linear;
  Dither dither = Dither::None;
  int levels = 256;  // output levels per channel (2..256); 256 = plain 8-bit
  int bayer_size = 4;       // ordered dithering: 4x4 or 8x8 Bayer matrix
  bool serpentine = true;   // Floyd–Steinberg: alternate the scan direction per row
};

// Each channel value v (alpha, the 2nd/4th channel, is never sRGB-encoded) is clamped to
// [0, 1] (NaN as 0), encoded, mapped to level q in 0..levels-1 and stored as
// round(q·255/(levels-1)). Without dithering q = round(v·(levels-1)), so 256 levels give
// SPEC.md's round(clamp(c)·255). Ordered: q = floor(v·(levels-1) + (M(x,y)+0.5)/n²) with
// the n x n Bayer index matrix M. Floyd–Steinberg: rows from the top of the image (the
// file's first row), the quantization error spread 7/16, 3/16, 5/16, 1/16 to the unvisited
// neighbours. Throws cgpipe::Error on levels outside 2..256 or a bayer_size not 4 or 8.
Image8 to_8bit(const ImageF& img, const QuantizeOptions& opt = {});

// The Bayer index matrix entry M(x, y) for n = 2, 4 or 8 (values 0..n²-1), built by the
// recursion M_2n = [4M_n, 4M_n + 2; 4M_n + 3, 4M_n + 1].
int bayer_index(int x, int y, int n);
ImageF to_float(const Image8& img);  // byte / 255

float srgb_encode(float linear);  // IEC 61966-2-1
float srgb_decode(float encoded);

}  // namespace cgpipe
