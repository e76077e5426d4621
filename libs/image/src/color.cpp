// The transform pairs of Foley/van Dam section 13.3 (RGB_To_HSV, HSV_To_RGB, RGB_To_HLS,
// HLS_To_RGB with its Value helper), in doubles.
#include "cgpipe/image/color.hpp"

#include <algorithm>
#include <cmath>

namespace cgpipe {
namespace {

double wrap_hue(double h) {
  h = std::fmod(h, 360.0);
  if (h < 0) h += 360.0;
  return h >= 360.0 ? 0.0 : h;
}

// The hexcone hue shared by HSV and HSL, for max > min.
double hue(const Rgb& c, double max, double delta) {
  double h;
  if (c.r == max)
    h = (c.g - c.b) / delta;  // between yellow and magenta
  else if (c.g == max)
    h = 2.0 + (c.b - c.r) / delta;  // between cyan and yellow
  else
    h = 4.0 + (c.r - c.g) / delta;  // between magenta and cyan
  h *= 60.0;
  return wrap_hue(h);
}

// Foley's Value(n1, n2, hue) of HLS_To_RGB.
double hls_value(double n1, double n2, double h) {
  h = wrap_hue(h);
  if (h < 60.0) return n1 + (n2 - n1) * h / 60.0;
  if (h < 180.0) return n2;
  if (h < 240.0) return n1 + (n2 - n1) * (240.0 - h) / 60.0;
  return n1;
}

}  // namespace

Hsv rgb_to_hsv(const Rgb& c) {
  double max = std::max({c.r, c.g, c.b});
  double min = std::min({c.r, c.g, c.b});
  Hsv out;
  out.v = max;
  out.s = max != 0.0 ? (max - min) / max : 0.0;
  out.h = out.s == 0.0 ? 0.0 : hue(c, max, max - min);
  return out;
}

Rgb hsv_to_rgb(const Hsv& c) {
  if (c.s == 0.0) return {c.v, c.v, c.v};
  double h = wrap_hue(c.h) / 60.0;
  int i = std::min(int(std::floor(h)), 5);
  double f = h - i;
  double p = c.v * (1.0 - c.s);
  double q = c.v * (1.0 - c.s * f);
  double t = c.v * (1.0 - c.s * (1.0 - f));
  switch (i) {
    case 0: return {c.v, t, p};
    case 1: return {q, c.v, p};
    case 2: return {p, c.v, t};
    case 3: return {p, q, c.v};
    case 4: return {t, p, c.v};
    default: return {c.v, p, q};
  }
}

Hsl rgb_to_hsl(const Rgb& c) {
  double max = std::max({c.r, c.g, c.b});
  double min = std::min({c.r, c.g, c.b});
  Hsl out;
  out.l = (max + min) / 2.0;
  if (max == min) return out;  // achromatic: s = 0, h = 0
  double delta = max - min;
  out.s = out.l <= 0.5 ? delta / (max + min) : delta / (2.0 - max - min);
  out.h = hue(c, max, delta);
  return out;
}

Rgb hsl_to_rgb(const Hsl& c) {
  if (c.s == 0.0) return {c.l, c.l, c.l};
  double m2 = c.l <= 0.5 ? c.l * (1.0 + c.s) : c.l + c.s - c.l * c.s;
  double m1 = 2.0 * c.l - m2;
  return {hls_value(m1, m2, c.h + 120.0), hls_value(m1, m2, c.h), hls_value(m1, m2, c.h - 120.0)};
}

}  // namespace cgpipe
