// Pixel-by-pixel agreement between a cgpipe image and an OpenGL read-back, and the
// pass/fail thresholds of each case (README.md lists the numbers reached).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cgpipe/image/image.hpp"

namespace cgpipe::osmesa {

// Differences in 8-bit units: each channel quantised as cgpipe's "linear" output encoding
// does (round(clamp(c, 0, 1) · 255)); a pixel's difference is its largest channel difference.
struct Agreement {
  int64_t pixels = 0;
  int max_diff = 0;            // largest pixel difference
  double mean_diff = 0;        // mean over pixels and channels
  double frac_gt1 = 0;         // fraction of pixels differing by more than 1
  double frac_gt8 = 0;         // ... by more than 8
  int64_t differing = 0;       // pixels differing at all
  double max_float_diff = 0;   // largest |difference| before quantisation (unclamped floats clamped to [0, 1])
};

// cg: width x height x 3 linear floats, row 0 = bottom; gl: width x height RGBA floats, row 0 = bottom.
Agreement compare_images(const ImageF& cg, const std::vector<float>& gl);

// A case's limits: the run fails when any is exceeded.
struct Limits {
  int max_diff = 0;
  double frac_gt1 = 0;
  double frac_gt8 = 0;
  int64_t differing = -1;  // -1: not limited
};

// Prints one line "case: numbers [limits] ok|FAIL" and returns whether it passed.
bool report(const std::string& name, const Agreement& a, const Limits& lim);

// When the environment variable CGPIPE_TEST_OUT names a directory, writes <name>_cgpipe.png,
// <name>_gl.png and <name>_diff.png (|difference| x 16) there, for looking at.
void dump_images(const std::string& name, const ImageF& cg, const std::vector<float>& gl);

}  // namespace cgpipe::osmesa
