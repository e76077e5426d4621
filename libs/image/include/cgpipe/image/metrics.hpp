// Image comparison metrics: maximum and mean absolute difference, PSNR (peak signal-to-noise
// ratio, 10·log10(peak² / MSE), e.g. Gonzalez & Woods, "Digital Image Processing", 8.1.5),
// the count of differing pixels, and an amplified difference image for looking at.
#pragma once

#include <cstdint>

#include "cgpipe/image/image.hpp"

namespace cgpipe {

struct ImageDiff {
  double max_abs = 0;            // largest |a - b| over all channel values
  double mean_abs = 0;           // mean |a - b| over all channel values
  double psnr = 0;               // dB, peak 255 (Image8) or 1 (ImageF); +inf when identical
  int64_t differing_pixels = 0;  // pixels where any channel differs
  int64_t pixels = 0;            // width x height
};

// Both images must have the same width, height and channel count, else cgpipe::Error.
// Image8 differences are in 8-bit units; ImageF in value units (NaN = NaN counts as equal).
ImageDiff compare_images(const Image8& a, const Image8& b);
ImageDiff compare_images(const ImageF& a, const ImageF& b);

// min(255, amplify·|a - b|) per pixel: RGB for color inputs, gray for gray ones; an alpha
// difference is added to every channel (the larger of the two is kept).
Image8 difference_image(const Image8& a, const Image8& b, double amplify = 8.0);

}  // namespace cgpipe
