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
};

Image8 to_8bit(const ImageF& img, const QuantizeOptions& opt = {});
ImageF to_float(const Image8& img);  // byte / 255

float srgb_encode(float linear);  // IEC 61966-2-1
float srgb_decode(float encoded);

}  // namespace cgpipe
